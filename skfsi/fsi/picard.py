"""Partitioned (Picard) solution of the ALE problem, the second method next to Newton.

One Picard iteration, in the reduced unknowns of :class:`skfsi.fsi.system.AleSystem`:

1. fluid: ``v, p_f, V`` on the current geometry (the fluid equations are linear in them
   for a fixed mesh: one solve);
2. solid: ``d`` in the solid, ``p_s``, ``lam`` loaded by that fluid (Newton on the solid
   block), then relaxation of the new solid displacement with Aitken's factor;
3. mesh: the fluid-interior displacement from the mesh-motion equation (linear).

It stops when the full residual is below ``tol``; its result has the fields of
:class:`skfsi.continuation.engine.NewtonResult` (``iterations`` counts Picard iterations).
"""

from __future__ import annotations

import time

import numpy as np

from skfsi.continuation.engine import NewtonResult, SolveStop, continuation, min_jacobian, valid_map
from skfsi.linalg import factorize

__all__ = ["blocks", "picard", "picard_continuation"]


def blocks(system) -> dict:
    """Reduced index sets of the fluid, solid and mesh blocks."""
    idx = system.index
    nd, nv, npf, ns = (len(idx[k]) for k in ("d_free", "v_free", "pf_free", "ps"))
    is_solid = np.isin(idx["d_free"], np.unique(system.bdS.element_dofs))
    n = nd + nv + npf + ns + 2
    fluid = np.concatenate([nd + np.arange(nv + npf), [n - 2]])
    solid = np.concatenate([np.nonzero(is_solid)[0], nd + nv + npf + np.arange(ns), [n - 1]])
    return {"fluid": fluid, "solid": solid, "mesh": np.nonzero(~is_solid)[0]}


def _block_solve(system, y, eps, f, rows):
    R = system.reduced_residual(y, eps, f)
    J = system.reduced_jacobian(y, eps)
    return factorize(J[rows][:, rows])(R[rows])


def picard(system, y0, eps: float, f: float, tol: float = 1e-9, max_iter: int = 60,
           solid_iterations: int = 4, omega0: float = 0.5) -> NewtonResult:
    """Block Gauss-Seidel with Aitken relaxation of the solid displacement."""
    t0 = time.perf_counter()
    b = blocks(system)
    y = y0.copy()
    residuals = [float(np.linalg.norm(system.reduced_residual(y, eps, f)))]
    omega, r_prev = omega0, None
    reason = SolveStop.MAX_ITERATIONS
    it = 0
    try:
        while it < max_iter:
            it += 1
            y[b["fluid"]] -= _block_solve(system, y, eps, f, b["fluid"])
            s_old = y[b["solid"]].copy()
            for _ in range(solid_iterations):
                step = _block_solve(system, y, eps, f, b["solid"])
                y[b["solid"]] -= step
                if np.abs(step).max() < 1e-12:
                    break
            r = y[b["solid"]] - s_old
            if r_prev is not None:
                dr = r - r_prev
                omega = float(np.clip(-omega * (r_prev @ dr) / (dr @ dr), 0.05, 1.0))
            y[b["solid"]] = s_old + omega * r
            r_prev = r
            y[b["mesh"]] -= _block_solve(system, y, eps, f, b["mesh"])
            norm = float(np.linalg.norm(system.reduced_residual(y, eps, f)))
            residuals.append(norm)
            if not np.isfinite(norm):
                reason = SolveStop.NOT_FINITE
                break
            if not valid_map(system, y):
                reason = SolveStop.INVERTED
                break
            if norm <= tol:
                reason = SolveStop.CONVERGED
                break
            if norm > 1e4 * residuals[0]:
                reason = SolveStop.DIVERGED
                break
    except ValueError:
        reason = SolveStop.SINGULAR_BLOCK
    return NewtonResult(y, reason == SolveStop.CONVERGED, it, residuals, reason,
                        min_jacobian(system, y), time.perf_counter() - t0)


def picard_continuation(system, f, targets, y_start, eps_start, progress=None, **kw):
    """:func:`skfsi.continuation.engine.continuation` with :func:`picard` as the inner solver
    (its step grows when Picard needs few iterations)."""
    return continuation(system, f, targets, y_start, eps_start, progress=progress,
                        solver=picard, easy=15, newton_kw={}, **kw)
