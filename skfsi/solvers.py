"""Nonlinear solvers for the ALE problem: Newton with failure detection, and continuation."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from skfem import Functional

from .axisym import deformation, det2, radius
from .linalg import BorderedSolve, factorize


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
    """One converged state of a continuation (``folds_before``: turning points passed on the
    way from ``eps = 0``; 0 on the primary branch)."""

    eps: float
    y: np.ndarray
    iterations: int
    seconds: float
    folds_before: int = 0


@dataclass(frozen=True)
class TurningPoint:
    """A fold of the branch found by the arclength phase: ``deps/ds`` changed sign between
    two consecutive arclength states. ``eps`` is interpolated to ``deps/ds = 0``; ``y`` is
    the nearer state, ``mode`` the branch tangent's ``y`` part there (the singular mode up
    to normalisation); ``det_sign_changed``: whether ``det J`` changed sign too (a simple
    fold), ``direction``: ``-1`` if the branch turned back, ``+1`` forward again."""

    eps: float
    y: np.ndarray
    mode: np.ndarray
    det_sign_changed: bool
    direction: int


@dataclass
class ContinuationResult:
    """Converged states at the targets in increasing ``eps``, the folds passed and why the
    march ended."""

    steps: list = field(default_factory=list)
    eps_max_reached: float = 0.0
    stop_reason: str = ""
    failures: list = field(default_factory=list)
    last: ContinuationStep | None = None   #: the last converged state of the path
    folds: list = field(default_factory=list)
    iterations: int = 0                     #: inner iterations spent on the path
    kind: str = ""                          #: one of :data:`STOP_KINDS`

    @property
    def completed(self) -> bool:
        """Whether every target converged."""
        return self.stop_reason == COMPLETED


#: Why a march ended (``ContinuationResult.kind``): every target reached, the branch turned
#: back at a fold, an element inverted, the inner solver failed at the smallest step, the
#: iteration budget was spent.
STOP_KINDS = ("completed", "fold", "inverted element", "solver failure", "budget")


def _kind(out: ContinuationResult) -> str:
    """The :data:`STOP_KINDS` entry of a finished march."""
    if out.stop_reason == COMPLETED:
        return "completed"
    if any(tp.direction < 0 for tp in out.folds):
        return "fold"
    if out.kind:
        return out.kind
    last = out.failures[-1][1] if out.failures else ""
    return "inverted element" if "inverted" in last else "solver failure"


def continuation(system, f: float, targets, y_start: np.ndarray, eps_start: float,
                 step0: float = 0.02, step_min: float = 1e-3, step_max: float = 0.1,
                 grow: float = 1.5, easy: int = 3, progress=None, newton_kw=None,
                 solver=None, arclength: bool = True, max_folds: int = 4,
                 max_arc_steps: int = 80, max_correction: float = 0.3,
                 max_iterations: int | None = None) -> ContinuationResult:
    """March in ``eps`` from a converged state past every target (increasing).

    The path does not depend on the targets: natural-parameter steps from ``eps_start``,
    secant predictor (the first from ``y_start`` with its displacement scaled in proportion
    to ``eps``), the step grown by ``grow`` when the solve needs at most ``easy``
    iterations, halved on a failure or when the converged state lies further than
    ``max_correction`` times the predictor's step from the prediction (a sharply curved
    branch, where a large step could land on another branch). A target passed by a path
    step is solved on its own from the interpolated state (a side solve that does not
    change the path) and reported. When the step would fall below ``step_min`` the march
    switches to pseudo-arclength (:func:`arclength_march`; Newton only: ``arclength=True``
    and no ``solver``), which follows the branch around its turning points; otherwise it
    stops there. ``solver`` replaces :func:`newton` (same signature and result), e.g.
    :func:`skfsi.picard.picard`; ``progress`` (e.g. ``print``) gets a line per attempt.
    ``max_iterations`` caps the inner iterations of the path steps (a budget; the march
    then stops with ``kind = 'budget'``). ``out.kind`` classifies the end
    (:data:`STOP_KINDS`).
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

    def report(k, a, b, res, folds_before=0):
        """Report the targets from ``k`` on that the path step ``a -> b`` passed."""
        while k < len(targets) and targets[k] <= b[0] + 1e-12:
            t = targets[k]
            if np.isclose(t, b[0], rtol=0, atol=1e-12):
                side = res
            else:
                w = (t - a[0]) / (b[0] - a[0])
                side = solve(system, a[1] + w * (b[1] - a[1]), t, f, **newton_kw)
            if side.converged:
                out.steps.append(ContinuationStep(t, side.y, side.iterations, side.seconds,
                                                  folds_before))
            else:
                out.failures.append((t, f"target: {side.reason}"))
            k += 1
        return k

    while k < len(targets):
        if max_iterations is not None and out.iterations >= max_iterations:
            out.stop_reason = (f"iteration budget of {max_iterations} {method} iterations "
                               f"used at eps = {prev[0]:.5g}")
            out.kind = "budget"
            break
        eps = prev[0] + step
        if older is not None:
            s = (eps - prev[0]) / (prev[0] - older[0])
            guess = prev[1] + s * (prev[1] - older[1])
        else:
            guess = _scaled_displacement(system, prev[1], eps / prev[0])
        res = solve(system, guess, eps, f, **newton_kw)
        out.iterations += res.iterations
        if progress is not None:
            progress(f"eps = {eps:.5g}: {res.reason} in {res.iterations} iterations "
                     f"(|R| {res.residuals[0]:.1e} -> {res.residuals[-1]:.1e}, "
                     f"{res.seconds:.2f} s, min J_a = {res.min_J:.3f})")
        jump = (older is not None and np.linalg.norm(res.y - guess)
                > max_correction * np.linalg.norm(guess - prev[1]))
        if res.converged and jump:
            res = NewtonResult(res.y, False, res.iterations, res.residuals,
                               "corrector far from the predictor", res.min_J, res.seconds)
        if res.converged:
            k = report(k, prev, (eps, res.y), res)
            older, prev = prev, (eps, res.y)
            if res.iterations <= easy:
                step = min(step * grow, step_max)
            out.eps_max_reached = eps
            out.last = ContinuationStep(eps, res.y, res.iterations, res.seconds)
            continue
        out.failures.append((eps, res.reason))
        step /= 2
        if step >= step_min:
            continue
        out.stop_reason = (f"step below {step_min:g} after {method} failure "
                           f"({res.reason}) at eps = {eps:.5g}")
        if arclength and solver is None and older is not None:
            arclength_march(system, f, targets, k, prev, out, report, ds0=step_min * 4,
                            max_folds=max_folds, max_steps=max_arc_steps, progress=progress)
        break
    else:
        out.stop_reason = COMPLETED
    out.kind = _kind(out)
    return out


def _dR_deps(system, y, eps, f):
    """Exact ``dR/deps`` (:func:`branch_tangent`): with ``R(e) = A + B / e + e C``,
    ``u = B / eps`` and ``v = eps C`` follow from ``R`` at ``eps``, ``2 eps``, ``eps / 2``:
    ``R(eps) - R(2 eps) = u / 2 - v``, ``R(eps / 2) - R(eps) = u - v / 2``; then
    ``dR/deps = (v - u) / eps``."""
    R = system.reduced_residual
    r1, r2, r3 = (R(y, e, f) for e in (eps, 2 * eps, eps / 2))
    v = (r3 - 3 * r1 + 2 * r2) / 1.5
    u = 2 * (r1 - r2) + 2 * v
    return (v - u) / eps


def _bordered(system, y, eps, f, ty, te, zeta) -> BorderedSolve:
    """The factorised matrix ``[[J, dR/deps], [zeta t_y^T, t_eps]]`` of the arclength
    Newton step at ``(y, eps)``."""
    return BorderedSolve(system.reduced_jacobian(y, eps), _dR_deps(system, y, eps, f),
                         zeta * ty, te)


def arclength_march(system, f, targets, k, prev, out: ContinuationResult, report,
                    ds0: float, ds_min: float = 1e-4, ds_max: float = 0.02, grow: float = 1.5,
                    easy: int = 3, max_folds: int = 4, max_steps: int = 80,
                    max_back: float = 0.05, tol: float = 1e-9,
                    max_iter: int = 8, progress=None) -> None:
    """Pseudo-arclength continuation from the converged state ``prev``, appending to
    ``out`` (``report`` reports the targets from index ``k`` that a step passes).

    Unknowns ``(y, eps)``; each step solves ``R(y, eps) = 0`` together with
    ``zeta t_y . (y - y_k) + t_eps (eps - eps_k) = ds`` by Newton on the bordered matrix
    :func:`_bordered` (exact ``dR/deps``), ``(t_y, t_eps)`` the unit tangent in the norm
    ``zeta |y|^2 + eps^2`` with ``zeta = 1 / |dy/deps|^2`` at the start (so that ``ds`` is
    about ``sqrt(2) deps`` there). The next tangent solves the bordered system with the
    right-hand side ``(0, 1)``, which keeps the orientation. A sign change of ``t_eps``
    is a turning point (:class:`TurningPoint`, with whether ``det J`` changed sign too).
    Targets beyond every ``eps`` reported so far are reported when a forward step passes
    them (with the number of folds passed). Stops at the last target, after ``max_folds``
    folds or ``max_steps`` steps, when the branch has turned back and fallen ``max_back``
    (relative) below that fold without turning forward again, or when a step fails at
    ``ds_min``; ``out.stop_reason`` says which.
    """
    eps_k, y_k = prev
    lu = factorize(system.reduced_jacobian(y_k, eps_k), symmetric=True)
    ty, sign_k = -lu(_dR_deps(system, y_k, eps_k, f)), lu.det_sign()
    lu = M = None                               # factors live only while they are used
    zeta = 1.0 / max(float(ty @ ty), 1e-30)
    norm = np.sqrt(zeta * (ty @ ty) + 1.0)
    ty, te = ty / norm, 1.0 / norm
    ds = ds0
    base = out.stop_reason
    for _ in range(max_steps):
        y, eps = y_k + ds * ty, eps_k + ds * te
        converged, it, norms, inverted = False, 0, [], False
        t0 = time.perf_counter()
        while it <= max_iter:
            R = system.reduced_residual(y, eps, f)
            N = zeta * (ty @ (y - y_k)) + te * (eps - eps_k) - ds
            norms.append(float(np.hypot(np.linalg.norm(R), N)))
            if np.linalg.norm(R) <= tol and abs(N) <= tol:
                converged = True
                break
            if it == max_iter or not np.all(np.isfinite(R)):
                break
            try:
                M = None                  # the previous factors go before the next are built
                M = _bordered(system, y, eps, f, ty, te, zeta)
                dz = M(-np.concatenate([R, [N]]))
            except ValueError:
                break
            it += 1
            inverted = True
            for _ in range(7):                     # damped: the merit |(R, N)| must fall
                y_t, eps_t = y + dz[:-1], eps + dz[-1]
                if min_jacobian(system, y_t) > 0:
                    inverted = False
                    R_t = system.reduced_residual(y_t, eps_t, f)
                    N_t = zeta * (ty @ (y_t - y_k)) + te * (eps_t - eps_k) - ds
                    if np.hypot(np.linalg.norm(R_t), N_t) < norms[-1]:
                        break
                dz = dz / 2
            else:
                break
            y, eps = y_t, eps_t
        if progress is not None:
            progress(f"arclength ds = {ds:.2e}: eps = {eps:.5g}, "
                     f"{'converged' if converged else 'failed'} in {it} iterations "
                     f"(|R| {' '.join(f'{n:.1e}' for n in norms)})")
        if converged:
            try:
                M = None
                M = _bordered(system, y, eps, f, ty, te, zeta)
                t_new = M(np.r_[np.zeros(len(y)), 1.0])
            except ValueError:
                converged, inverted = False, False
        if not converged:
            out.failures.append((eps, "arclength corrector" + (": inverted element"
                                                               if inverted else "")))
            ds /= 2
            if ds < ds_min:
                out.stop_reason = (f"{base}; arclength step below {ds_min:g} at eps = "
                                   f"{eps_k:.5g} ({len(out.folds)} folds passed)")
                return
            continue
        sign = M.lu.det_sign()
        t_new /= np.sqrt(zeta * (t_new[:-1] @ t_new[:-1]) + t_new[-1] ** 2)
        if np.sign(t_new[-1]) != np.sign(te):
            w = te / (te - t_new[-1])
            near = (y, t_new[:-1]) if w > 0.5 else (y_k, ty)
            out.folds.append(TurningPoint(eps_k + w * (eps - eps_k), near[0], near[1],
                                          bool(sign != sign_k), int(np.sign(t_new[-1]))))
        if eps > out.eps_max_reached:
            if t_new[-1] > 0 and te > 0:        # not across a fold: interpolation holds
                res = NewtonResult(y, True, it, [], "converged", min_jacobian(system, y),
                                   time.perf_counter() - t0)
                k = report(k, (eps_k, y_k), (eps, y), res, len(out.folds))
            out.eps_max_reached = eps
            out.last = ContinuationStep(eps, y, it, time.perf_counter() - t0,
                                        len(out.folds))
        eps_k, y_k, ty, te, sign_k = eps, y, t_new[:-1], t_new[-1], sign
        if k >= len(targets):
            out.stop_reason = COMPLETED
            return
        back = [tp.eps for tp in out.folds if tp.direction < 0]
        if back and out.folds[-1].direction < 0 and eps < (1 - max_back) * back[-1]:
            out.stop_reason = (f"{base}; the branch turned back at eps = {back[-1]:.5g} and "
                               f"did not turn forward again down to eps = {eps:.5g}")
            return
        if len(out.folds) >= max_folds:
            out.stop_reason = f"{base}; stopped after {len(out.folds)} folds at eps = {eps:.5g}"
            return
        if it <= easy:
            ds = min(ds * grow, ds_max)
    out.stop_reason = (f"{base}; {max_steps} arclength steps used ({len(out.folds)} folds, "
                       f"at eps = {eps_k:.5g})")


def branch_tangent(system, y: np.ndarray, eps: float, f: float) -> np.ndarray:
    """Tangent ``dy/deps`` of the solution branch at a converged state: ``J t = -dR/deps``.

    The residual is ``A + B / eps + eps C`` in ``eps`` (``B``: the elastic stress
    ``(F - F^-T)``, ``C``: the interface penalty), so three residuals give ``dR/deps``
    exactly (:func:`_dR_deps`).
    """
    return -factorize(system.reduced_jacobian(y, eps), symmetric=True)(_dR_deps(system, y, eps, f))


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
