"""The interface's terms of the ALE system: the first variation of the surface energy of
an interfacial tension, and the continuous interior penalty of the interface's trace
(:mod:`skfsi.fsi.system` states both)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem import Basis, BilinearForm, LinearForm

from skfsi.fem.axisym import radius
from skfsi.fem.spaces import interface_nodes
from skfsi.mesh.tube import (
    TubeMesh,
)

__all__ = ["axial_unit", "interface_penalty", "surface_stretch", "tension_jacobian",
           "tension_residual"]


@LinearForm
def axial_unit(w, wf):
    return w[0] * radius(wf)


def surface_stretch(w, d):
    """Reference tangent ``t0``, current tangent ``x_S = (I + Grad d) t0`` and ``|x_S|``."""
    t0 = np.array([-w.n[1], w.n[0]])
    xs = t0 + np.einsum("ij...,j...->i...", d.grad, t0)
    return t0, xs, np.sqrt(xs[0] ** 2 + xs[1] ** 2)


@LinearForm
def tension_residual(v, w):
    """First variation of ``int r |x_S| dS``: ``int v_r |x_S| + r x_S . (Grad v t0) / |x_S|``."""
    d = w["d"]
    t0, xs, nx = surface_stretch(w, d)
    gv = np.einsum("ij...,j...->i...", v.grad, t0)
    return v[1] * nx + (w.x[1] + d[1]) * (xs[0] * gv[0] + xs[1] * gv[1]) / nx


@BilinearForm
def tension_jacobian(u, v, w):
    d = w["d"]
    t0, xs, nx = surface_stretch(w, d)
    gu = np.einsum("ij...,j...->i...", u.grad, t0)
    gv = np.einsum("ij...,j...->i...", v.grad, t0)
    xu, xv = xs[0] * gu[0] + xs[1] * gu[1], xs[0] * gv[0] + xs[1] * gv[1]
    r = w.x[1] + d[1]
    return (v[1] * xu + u[1] * xv) / nx + r * ((gu[0] * gv[0] + gu[1] * gv[1]) / nx
                                                - xu * xv / nx**3)


def interface_penalty(tube: TubeMesh, basis: Basis) -> sp.csr_matrix:
    """Continuous-interior-penalty matrix ``K`` of the interface on the vector-P2 ``basis``.

    ``d . K d = sum_v R_v (h_v^2 |[d_s]_v|^2 + h_v^4 |[d_ss]_v|^2 / 4)`` over the interface
    vertices ``v`` between two interface facets, ``[g]_v = g(v+) - g(v-)`` the jump between
    the facet after ``v`` (increasing polar angle) and the facet before it, ``d_s`` and
    ``d_ss`` the first and second arclength derivatives of the P2 trace of ``d``, ``h_v``
    the mean chord of the two facets and ``R_v`` the radius of ``v``. A P2 trace whose
    jumps all vanish is one quadratic in arclength along the whole interface: the penalty
    sees every mesh-scale pattern, and is ``O(h^5)`` for a smooth field. The factor 1/4 is
    the largest of those tried (1/4, 1) for which ``V`` at ``eps <= 0.1`` moves by less
    than 1e-7 (``alpha = 0.9``, ``h = 0.08``: 9e-8; 2.2e-7 with weight 1).

    The first jump alone misses one pattern: midside nodes alternating in sign from facet
    to facet with the vertices at rest (a bump on each facet, the sign flipping at each
    vertex) has ``[d_s] = 0`` at every vertex. That pattern is the mode at which the branch
    of the discrete problem folded at ``alpha = 0.6`` before the second jump was added
    (docs/research.md, "What ends the branch?").

    On a facet ``a -> b`` with midside node ``m``, parametrised by ``xi`` in ``[0, 1]``:
    ``x_xi(1) = x_a - 4 x_m + 3 x_b``, ``x_xi(0) = -3 x_a + 4 x_m - x_b``, ``x_xixi = 4 (x_a
    - 2 x_m + x_b)`` (the same for ``d``), ``d_s = d_xi / |x_xi|`` and ``d_ss = d_xixi /
    |x_xi|^2 - d_xi (x_xi . x_xixi) / |x_xi|^4``.
    """
    zd, rd, _ = interface_nodes(basis, tube)        # vertex, midside, vertex, ... front to rear
    x = basis.doflocs[:, zd]
    k = np.arange(2, len(zd) - 2, 2)                # the vertices between two facets
    a, ml, v, mr, b = (x[:, k + i] for i in (-2, -1, 0, 1, 2))
    tl, tr_ = a - 4 * ml + 3 * v, -3 * v + 4 * mr - b   # dx/dxi at v before and after it
    cl, cr = 4 * (a - 2 * ml + v), 4 * (v - 2 * mr + b)
    sl, sr = np.linalg.norm(tl, axis=0), np.linalg.norm(tr_, axis=0)
    gl, gr = (tl * cl).sum(axis=0) / sl**4, (tr_ * cr).sum(axis=0) / sr**4
    h = 0.5 * (np.linalg.norm(v - a, axis=0) + np.linalg.norm(b - v, axis=0))
    # coefficients of (a, ml, v, mr, b) in [d_s] and [d_ss] at v
    first = [-1 / sl, 4 / sl, -3 / sl - 3 / sr, 4 / sr, -1 / sr]
    second = [gl - 4 / sl**2, 8 / sl**2 - 4 * gl, 4 / sr**2 - 4 / sl**2 + 3 * gl + 3 * gr,
              -8 / sr**2 - 4 * gr, 4 / sr**2 + gr]
    coef = (np.hstack([h * np.array(first), h**2 / 2 * np.array(second)])
            * np.tile(np.sqrt(v[1]), 2))
    nodes = k + np.arange(-2, 3)[:, None]
    rows = np.broadcast_to(np.arange(4 * len(k)), (5, 4 * len(k)))
    cols = np.hstack([zd[nodes], zd[nodes], rd[nodes], rd[nodes]])   # z rows, then r rows
    G = sp.csr_matrix((np.tile(coef, 2).ravel(), (rows.ravel(), cols.ravel())),
                      shape=(4 * len(k), basis.N))
    return (G.T @ G).tocsr()
