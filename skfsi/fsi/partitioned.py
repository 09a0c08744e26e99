"""Partitioned (Picard) solution of the ALE problem, the second method next to Newton.

One Picard iteration, in the reduced unknowns of :class:`skfsi.fsi.system.AleSystem`:

1. fluid: ``v, p_f, V`` on the current geometry (the fluid equations are linear in them
   for a fixed mesh: one solve);
2. solid: ``d`` in the solid, ``p_s``, ``lam`` loaded by that fluid (Newton on the solid
   block), then relaxation of the new solid displacement with Aitken's factor;
3. mesh: the fluid-interior displacement from the mesh-motion equation (linear).

It stops when the full residual is below ``tol``; its result has the fields of
:class:`skfsi.continuation.NewtonResult` (``iterations`` counts Picard iterations).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from skfsi.continuation import MarchOptions, NewtonResult, SolveStop, march
from skfsi.continuation.nonlinear import verdict
from skfsi.linalg import factorize

__all__ = ["PicardOptions", "blocks", "picard", "picard_march"]


@dataclass(frozen=True)
class PicardOptions:
    """The partitioned iteration (:func:`picard`), an inner solver of the march
    (:class:`skfsi.continuation.MarchOptions`).

    Attributes
    ----------
    tol
        Converged when the full residual's norm is at most ``tol``.
    max_iter
        Largest number of Picard iterations.
    divergence
        Diverged when the residual exceeds this times the first one.
    solid_iterations
        Newton iterations on the solid block per Picard iteration.
    omega0
        The first relaxation factor (Aitken's updates it).
    """

    tol: float = 1e-9
    max_iter: int = 60
    divergence: float = 1e4
    solid_iterations: int = 4
    omega0: float = 0.5

    #: The solver's name in stop reasons.
    name: ClassVar[str] = "Picard"

    def solve(self, problem, y0, eps: float, sign: bool = False,
              factors: list | None = None) -> NewtonResult:
        """:func:`picard` with these options (``sign``: Picard has no Jacobian's sign, nor
        ``factors`` to reuse)."""
        return picard(problem, y0, eps, self)


def blocks(system) -> dict:
    """Reduced index sets of the fluid, solid and mesh blocks."""
    idx = system.index
    nd, nv, npf, ns = (len(idx[k]) for k in ("d_free", "v_free", "pf_free", "ps"))
    is_solid = np.isin(idx["d_free"], np.unique(system.bdS.element_dofs))
    n = nd + nv + npf + ns + 2
    fluid = np.concatenate([nd + np.arange(nv + npf), [n - 2]])
    solid = np.concatenate([np.nonzero(is_solid)[0], nd + nv + npf + np.arange(ns), [n - 1]])
    return {"fluid": fluid, "solid": solid, "mesh": np.nonzero(~is_solid)[0]}


def _block_solve(problem, y, eps, rows):
    R = problem.residual(y, eps)
    J = problem.jacobian(y, eps)
    return factorize(J[rows][:, rows])(R[rows])


def picard(problem, y0, eps: float, options: PicardOptions = PicardOptions()) -> NewtonResult:
    """Block Gauss-Seidel with Aitken relaxation of the solid displacement.

    Parameters
    ----------
    problem
        The :class:`skfsi.fsi.problem.AleProblem`.
    y0, eps
        The first iterate and the parameter.
    options
        :class:`PicardOptions`.
    """
    t0 = time.perf_counter()
    b = blocks(problem.system)
    y = y0.copy()
    residuals = [problem.norm(problem.residual(y, eps))]
    omega, r_prev = options.omega0, None
    reason = SolveStop.MAX_ITERATIONS
    it = 0
    try:
        while it < options.max_iter:
            it += 1
            y[b["fluid"]] -= _block_solve(problem, y, eps, b["fluid"])
            s_old = y[b["solid"]].copy()
            for _ in range(options.solid_iterations):
                step = _block_solve(problem, y, eps, b["solid"])
                y[b["solid"]] -= step
                if np.abs(step).max() < 1e-12:
                    break
            r = y[b["solid"]] - s_old
            if r_prev is not None:
                dr = r - r_prev
                omega = float(np.clip(-omega * (r_prev @ dr) / (dr @ dr), 0.05, 1.0))
            y[b["solid"]] = s_old + omega * r
            r_prev = r
            y[b["mesh"]] -= _block_solve(problem, y, eps, b["mesh"])
            residuals.append(problem.norm(problem.residual(y, eps)))
            stop = verdict(residuals, options.tol, options.divergence,
                           bool(np.isfinite(residuals[-1])) and problem.admissible(y))
            if stop is not None:
                reason = stop
                break
    except ValueError:
        reason = SolveStop.SINGULAR_BLOCK
    return NewtonResult(y, reason == SolveStop.CONVERGED, it, residuals, reason,
                        time.perf_counter() - t0)


def picard_march(problem, targets, start, max_iterations: int | None = None, monitor=None,
                 progress=None):
    """:func:`skfsi.continuation.march` with :func:`picard` as the inner solver (its step
    grows when Picard needs at most 15 iterations; no arclength phase).

    Parameters
    ----------
    problem
        The :class:`skfsi.fsi.problem.AleProblem`.
    targets, start
        As :func:`skfsi.continuation.march`.
    max_iterations
        The budget of Picard iterations over the path (``None``: none).
    monitor, progress
        As :func:`skfsi.continuation.march`.
    """
    options = MarchOptions(easy=15, solver=PicardOptions(), arclength=None,
                           max_iterations=max_iterations)
    return march(problem, targets, start, options, monitor, progress)
