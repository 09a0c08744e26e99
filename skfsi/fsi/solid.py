"""The particle alone: Newton for the finite-strain solid under a fixed load, on the ALE
system's kernels (an independent code for the manufactured-solution and small-strain
tests)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem import Basis, ElementTriP1, asm

from skfsi.fem.spaces import INTORDER, vector_p2
from skfsi.fsi.interface import axial_unit
from skfsi.fsi.laws import solid_flux, solid_flux_derivative, solid_state
from skfsi.fsi.system import _Pair, _tangent, _Terms, _vec_dofs
from skfsi.mesh.tube import AXIS_SOLID, SOLID, TubeMesh

__all__ = ["solve_solid"]


def solve_solid(tube: TubeMesh, eps: float, load: np.ndarray, bulk: float | None = None,
                tol: float = 1e-10, max_iter: int = 20):
    """Newton for the solid alone under a fixed load vector (``int B . w R + int T . w R``
    on the solid's P2 dofs), translation pinned by zero mean axial displacement.

    The finite-strain counterpart of :func:`skfsi.levels.elasticity.solid_operator` (used by the
    manufactured-solution test of the compressible option). Returns ``(d, p_s, lam,
    iterations)``.
    """
    from skfsi.linalg import factorize

    so = tube.elements(SOLID)
    bdS = Basis(tube.mesh, vector_p2(), elements=so, intorder=INTORDER)
    bpS = bdS.with_element(ElementTriP1())
    body = asm(axial_unit, bdS)
    fixed = _vec_dofs(bdS, tube, (AXIS_SOLID,), "r")
    d_free = np.setdiff1d(np.unique(bdS.element_dofs), fixed)
    p_all = np.unique(bpS.element_dofs)
    n2 = bdS.N
    d, p, lam = np.zeros(n2), np.zeros(bpS.N), 0.0
    RS = np.asarray(bdS.global_coordinates()[1])
    tdS, tpS = _Terms(bdS), _Terms(bpS)
    pairs = [_Pair(tdS, tdS), _Pair(tpS, tdS), _Pair(tdS, tpS), _Pair(tpS, tpS)]
    for it in range(max_iter + 1):
        dS = bdS.interpolate(d)
        st = solid_state(np.asarray(dS.grad), np.asarray(dS[1]), np.asarray(bpS.interpolate(p)),
                         RS, eps, bulk)
        fl = solid_flux(st)
        Rd = tdS.linear(fl) + lam * body - load
        Rp = tpS.linear(fl)
        R = np.concatenate([Rd[d_free], Rp[p_all], [body @ d]])
        if np.linalg.norm(R) <= tol:
            return d, p, lam, it
        if it == max_iter:
            break
        z2, z = np.zeros_like(st["F2"]), np.zeros_like(st["Ftt"])
        s_d = _tangent(lambda g, v, st=st, z=z: solid_flux_derivative(st, g, v, z), z2, z)
        s_p = solid_flux_derivative(st, z2, z, np.ones_like(z))
        Jdd = pairs[0].bilinear(s_d)[d_free][:, d_free]
        Jdp = pairs[1].bilinear([s_p])[d_free][:, p_all]
        Jpd = pairs[2].bilinear(s_d)[p_all][:, d_free]
        Jpp = pairs[3].bilinear([s_p])[p_all][:, p_all]
        b = sp.csr_matrix(body[d_free][:, None])
        A = sp.bmat([[Jdd, Jdp, b], [Jpd, Jpp, None], [b.T, None, None]], format="csc")
        step = factorize(A)(R)
        d[d_free] -= step[: len(d_free)]
        p[p_all] -= step[len(d_free): len(d_free) + len(p_all)]
        lam -= step[-1]
    raise ValueError(f"solid Newton did not converge in {max_iter} iterations")
