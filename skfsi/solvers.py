"""Nonlinear solvers for the ALE problem: Newton with failure detection, and continuation."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from skfem import Functional

from .axisym import deformation, det2, radius
from .linalg import factorize


@dataclass(frozen=True)
class NewtonResult:
    """Outcome of one Newton solve.

    Attributes
    ----------
    y
        Last iterate (the solution when ``converged``).
    converged
        Whether the residual fell below the tolerance.
    iterations
        Jacobian solves performed.
    residuals
        Residual norm before each step.
    reason
        ``'converged'``, ``'diverged'``, ``'not finite'``, ``'inverted element'`` or
        ``'max iterations'``.
    min_J
        Smallest ``J_a = det F2 F_tt`` over the mesh at the last iterate.
    """

    y: np.ndarray
    converged: bool
    iterations: int
    residuals: list
    reason: str
    min_J: float
    seconds: float


def min_jacobian(system, y) -> float:
    """Smallest ``J_a = det(F2) (1 + d_r / R)`` at the quadrature points of all elements."""
    d = system.split(system.full(y))[0]
    df = system.bd.interpolate(d)
    F2, Ftt = deformation(df, system.bd.global_coordinates()[1])
    return float((det2(F2) * Ftt).min())


def newton(system, y0: np.ndarray, eps: float, f: float, tol: float = 1e-9,
           max_iter: int = 15, divergence: float = 1e4, max_halvings: int = 6) -> NewtonResult:
    """Damped Newton on the reduced ALE system with the exact Jacobian.

    Each full step is halved (up to ``max_halvings`` times) until it keeps every element
    valid (``J_a > 0``) and does not increase the residual. Stops on ``||R|| <= tol``
    (converged), a residual ``divergence`` times the first one, a non-finite residual, no
    acceptable step (``'inverted element'`` or ``'no descent'``), or ``max_iter`` steps.
    Never raises for a failed solve: the caller reads ``reason``.
    """
    t0 = time.perf_counter()
    y = y0.copy()
    R = system.reduced_residual(y, eps, f)
    residuals = [float(np.linalg.norm(R))]
    reason = "max iterations"
    it = 0
    while True:
        norm = residuals[-1]
        if not np.isfinite(norm):
            reason = "not finite"
            break
        if norm <= tol:
            reason = "converged"
            break
        if norm > divergence * residuals[0]:
            reason = "diverged"
            break
        if it == max_iter:
            break
        try:
            step = factorize(system.reduced_jacobian(y, eps), symmetric=True)(R)
        except ValueError:
            reason = "singular Jacobian"
            break
        it += 1
        t = 1.0
        for _ in range(max_halvings + 1):
            trial = y - t * step
            if min_jacobian(system, trial) > 0:
                R_trial = system.reduced_residual(trial, eps, f)
                n_trial = float(np.linalg.norm(R_trial))
                if np.isfinite(n_trial) and n_trial < norm:
                    break
                reason = "no descent"
            else:
                reason = "inverted element"
            t /= 2
        else:
            break
        y, R = trial, R_trial
        residuals.append(n_trial)
        reason = "max iterations"
    return NewtonResult(y, reason == "converged", it, residuals, reason,
                        min_jacobian(system, y), time.perf_counter() - t0)


COMPLETED = "reached the last target"


@dataclass
class ContinuationStep:
    """One converged state of a continuation."""

    eps: float
    y: np.ndarray
    iterations: int
    seconds: float


@dataclass
class ContinuationResult:
    """Converged states in increasing ``eps`` and why the march ended."""

    steps: list = field(default_factory=list)
    eps_max_reached: float = 0.0
    stop_reason: str = ""
    failures: list = field(default_factory=list)
    last: ContinuationStep | None = None   #: the converged state at ``eps_max_reached``

    @property
    def completed(self) -> bool:
        """Whether every target converged."""
        return self.stop_reason == COMPLETED


def continuation(system, f: float, targets, y_start: np.ndarray, eps_start: float,
                 step0: float = 0.05, step_min: float = 1e-3, step_max: float = 0.1,
                 grow: float = 1.5, easy: int = 3, progress=None, newton_kw=None,
                 solver=None) -> ContinuationResult:
    """March in ``eps`` through ``targets`` (increasing) from a converged state.

    Secant predictor from the last two converged states (the first from the stiff state
    ``y_start`` at ``eps_start``, with its displacement scaled in proportion to ``eps``).
    ``solver`` replaces :func:`newton` (same signature and result), e.g.
    :func:`skfsi.picard.picard`. The step grows by ``grow`` when Newton needs at most
    ``easy`` iterations and halves on a failure (half the step actually tried, which a
    target may have cut); the march stops when it would fall below ``step_min``. Only
    converged states are recorded; ``progress`` (e.g. ``print``) gets a line per attempt.
    """
    newton_kw = {"max_iter": 8} if newton_kw is None else newton_kw
    solve = newton if solver is None else solver
    method = solve.__name__.capitalize()   # "Newton", "Picard": named in the stop reason
    targets = sorted(float(t) for t in targets)
    out = ContinuationResult()
    prev = (eps_start, y_start)
    older = None
    step = step0
    k = 0
    while k < len(targets):
        target = targets[k]
        eps = min(prev[0] + step, target)
        if older is not None:
            s = (eps - prev[0]) / (prev[0] - older[0])
            guess = prev[1] + s * (prev[1] - older[1])
        else:
            guess = _scaled_displacement(system, prev[1], eps / prev[0])
        res = solve(system, guess, eps, f, **newton_kw)
        if progress is not None:
            progress(f"eps = {eps:.5g}: {res.reason} in {res.iterations} iterations "
                     f"(|R| {res.residuals[0]:.1e} -> {res.residuals[-1]:.1e}, "
                     f"{res.seconds:.2f} s, min J_a = {res.min_J:.3f})")
        if res.converged:
            older, prev = prev, (eps, res.y)
            if np.isclose(eps, target, rtol=0, atol=1e-12):
                out.steps.append(ContinuationStep(eps, res.y, res.iterations, res.seconds))
                k += 1
            if res.iterations <= easy:
                step = min(step * grow, step_max)
            out.eps_max_reached = eps
            out.last = ContinuationStep(eps, res.y, res.iterations, res.seconds)
        else:
            out.failures.append((eps, res.reason))
            step = (eps - prev[0]) / 2   # the step actually tried (a target may have cut it)
            if step < step_min:
                out.stop_reason = (f"step below {step_min:g} after {method} failure "
                                   f"({res.reason}) at eps = {eps:.5g}")
                break
    else:
        out.stop_reason = COMPLETED
    return out


def branch_tangent(system, y: np.ndarray, eps: float, f: float) -> np.ndarray:
    """Tangent ``dy/deps`` of the solution branch at a converged state: ``J t = -dR/deps``.

    The residual is affine in ``1/eps`` (only the elastic stress ``(F - F^-T)/eps`` and the
    interface penalty, also divided by ``eps``, carry it), so
    ``dR/deps = -2 (R(eps) - R(2 eps)) / eps`` exactly.
    """
    dR = -2.0 * (system.reduced_residual(y, eps, f) - system.reduced_residual(y, 2 * eps, f)) / eps
    return -factorize(system.reduced_jacobian(y, eps), symmetric=True)(dR)


@dataclass(frozen=True)
class FoldReport:
    """Where the branch turns: growth of the largest pressure entry of ``dy/deps`` between
    two converged states and the place (pressure node, polar angle ``theta`` from the
    front) of its largest change."""

    eps_from: float
    eps_to: float
    growth: float
    z: float
    r: float
    theta_deg: float

    def __str__(self) -> str:
        return (f"the branch turns: max |dp/deps| grows {self.growth:.1f}-fold from eps = "
                f"{self.eps_from:.4g} to {self.eps_to:.4g}, its largest change in the "
                f"pressures at (z, r) = ({self.z:.3f}, {self.r:.3f}), theta = "
                f"{self.theta_deg:.0f} deg")


def fold_report(system, f: float, early: tuple, late: tuple) -> FoldReport:
    """Compare the branch tangents at two converged states ``(eps, y)`` (two factorisations);
    a growth well above 1 with the change concentrated at a few interface nodes marks the
    fold at which the continuation stops (see the README, "Where the ALE march stops")."""
    def pressures(t):
        _, _, pf, ps, _, _ = system.split(system.T @ t)
        return np.maximum(np.abs(pf), np.abs(ps))

    t0, t1 = (branch_tangent(system, y, e, f) for e, y in (early, late))
    growth = float(pressures(t1).max() / pressures(t0).max())
    k = int(np.argmax(pressures(t1 - t0)))
    z, r = system.bpF.doflocs[:, k]
    return FoldReport(early[0], late[0], growth, float(z), float(r),
                      float(np.degrees(np.arctan2(r, z))))


def _scaled_displacement(system, y, factor):
    """``y`` with its displacement block multiplied by ``factor`` (the others unchanged)."""
    x = system.full(y)
    n2 = system.n2
    x[:n2] *= factor
    return _reduce(system, x)


def _reduce(system, x):
    """Reduced vector of a full state (the inverse of ``T y + g`` on its range)."""
    T = system.T.tocsc()
    # every column of T has a unit entry in a row of its own: pick those rows
    rows = T.indices[T.indptr[:-1]]
    return (x - system.g)[rows]


def volume_check(system, y) -> float:
    """Deformed solid volume ``2 pi int det F2 F_tt R dX`` (incompressibility check)."""
    d = system.split(system.full(y))[0]

    @Functional
    def vol(w):
        F2, Ftt = deformation(w["d"], radius(w))
        return 2 * np.pi * det2(F2) * Ftt * radius(w)

    return float(vol.assemble(system.bdS, d=system.bdS.interpolate(d)))
