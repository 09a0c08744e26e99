"""Nonlinear solvers for the ALE problem: Newton with failure detection, and continuation."""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from enum import StrEnum
from typing import NamedTuple

import numpy as np
from skfem import Functional

from skfsi.fem.axisym import deformation, det2, radius
from skfsi.linalg import BorderedSolve, factorize

__all__ = ["BranchPoint", "ContinuationResult", "ContinuationStep", "Failure", "FailureKind",
           "FoldReport", "NewtonResult", "SolveStop", "StopKind", "TurningPoint",
           "arclength_march", "branch_tangent", "continuation", "fold_report", "min_jacobian",
           "newton", "valid_map", "volume_check"]


class SolveStop(StrEnum):
    """Why one nonlinear solve (Newton or Picard) ended: ``NewtonResult.reason``."""

    CONVERGED = "converged"
    DIVERGED = "diverged"
    NOT_FINITE = "not finite"
    NO_DESCENT = "no descent"             #: no damped step lowered the residual
    INVERTED = "inverted element"         #: every damped step inverted an element
    SINGULAR = "singular Jacobian"
    SINGULAR_BLOCK = "singular block"     #: Picard: a block solve failed
    MAX_ITERATIONS = "max iterations"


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
        A :class:`SolveStop`.
    min_J
        Smallest ``J_a = det F2 F_tt`` over the mesh at the last iterate.
    seconds
        Wall time of the solve.
    det_sign
        Sign of ``det J`` from the last factorisation (at the iterate before the last;
        0 if not asked for, none was made or the solver has no Jacobian).
    """

    y: np.ndarray
    converged: bool
    iterations: int
    residuals: list
    reason: SolveStop
    min_J: float
    seconds: float
    det_sign: int = 0


def min_jacobian(system, y) -> float:
    """Smallest ``J_a = det(F2) (1 + d_r / R)`` at the quadrature points of all elements."""
    d = system.split(system.full(y))[0]
    out = np.inf
    for b in (system.bdF, system.bdS):
        F2, Ftt = deformation(b.interpolate(d), b.global_coordinates()[1])
        out = min(out, float((det2(F2) * Ftt).min()))
    return out


def valid_map(system, y) -> bool:
    """Whether the mesh map of the state ``y`` inverts no element anywhere
    (:meth:`skfsi.fsi.system.AleSystem.map_margin`; the quadrature points of
    :func:`min_jacobian` alone miss an inversion at a vertex of a curved element)."""
    return system.map_margin(y) > 0


def newton(system, y0: np.ndarray, eps: float, f: float, tol: float = 1e-9,
           max_iter: int = 15, divergence: float = 1e4, max_halvings: int = 6,
           sign: bool = False) -> NewtonResult:
    """Damped Newton on the reduced ALE system with the exact Jacobian.

    Each full step is halved (up to ``max_halvings`` times) until it keeps every element
    valid (:func:`valid_map`) and does not increase the residual. Stops on ``||R|| <= tol``
    (converged), a residual ``divergence`` times the first one, a non-finite residual, no
    acceptable step (``'inverted element'`` or ``'no descent'``), or ``max_iter`` steps.
    ``sign``: also return the sign of ``det J`` (``det_sign``, from the last factors: the
    continuation's path steps ask). Never raises for a failed solve: the caller reads
    ``reason``.
    """
    t0 = time.perf_counter()
    y = y0.copy()
    R = system.reduced_residual(y, eps, f)
    residuals = [float(np.linalg.norm(R))]
    reason = SolveStop.MAX_ITERATIONS
    it = 0
    lu = None
    while True:
        norm = residuals[-1]
        if not np.isfinite(norm):
            reason = SolveStop.NOT_FINITE
            break
        if norm <= tol:
            reason = SolveStop.CONVERGED
            break
        if norm > divergence * residuals[0]:
            reason = SolveStop.DIVERGED
            break
        if it == max_iter:
            break
        try:
            lu = None                     # the previous factors go before the next are built
            lu = factorize(system.reduced_jacobian(y, eps), symmetric=True)
            step = lu(R)
        except ValueError:
            reason = SolveStop.SINGULAR
            break
        it += 1
        t = 1.0
        for _ in range(max_halvings + 1):
            trial = y - t * step
            if valid_map(system, trial):
                R_trial = system.reduced_residual(trial, eps, f)
                n_trial = float(np.linalg.norm(R_trial))
                if np.isfinite(n_trial) and n_trial < norm:
                    break
                reason = SolveStop.NO_DESCENT
            else:
                reason = SolveStop.INVERTED
            t /= 2
        else:
            break
        y, R = trial, R_trial
        residuals.append(n_trial)
        reason = SolveStop.MAX_ITERATIONS
    return NewtonResult(y, reason == SolveStop.CONVERGED, it, residuals, reason,
                        min_jacobian(system, y), time.perf_counter() - t0,
                        lu.det_sign() if sign and lu is not None else 0)


#: ``stop_reason`` of a march that reached every target.
COMPLETED = "reached the last target"


class StopKind(StrEnum):
    """Why a march ended (``ContinuationResult.kind``): every target reached, the branch
    turned back at a fold, an element inverted, the inner solver failed at the smallest step,
    the iteration budget was spent, ``det J`` changed sign without a fold at every arclength
    step down to the smallest with the tangent turning (a branch point the march could not
    pass on its branch). Members are strings (``StopKind.FOLD == 'fold'``)."""

    COMPLETED = "completed"
    FOLD = "fold"
    INVERTED = "inverted element"
    SOLVER_FAILURE = "solver failure"
    BUDGET = "budget"
    BRANCH_POINT = "branch point"


class FailureKind(StrEnum):
    """What refused one step of a march (:class:`Failure`)."""

    TARGET = "target"                   #: the solve at a target the path had passed
    SOLVER = "solver"                   #: the inner solver did not converge
    INVERTED = "inverted element"       #: it failed only by inverting an element
    SIGN_CHANGE = "sign change"         #: ``det J`` changed sign without a fold in the step
    JUMP = "jump"                       #: the corrector landed far from the predictor


class Failure(NamedTuple):
    """One refused step: where (``eps``), its :class:`FailureKind` and the reason in words."""

    eps: float
    kind: FailureKind
    reason: str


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
    two consecutive arclength states. ``eps`` and ``y``: the state where ``deps/ds = 0``
    (located by :func:`_locate_fold`), ``mode`` the unit branch tangent's ``y`` part there
    (the singular mode up to normalisation); ``det_sign_changed``: whether ``det J``
    changed sign too (a simple fold), ``direction``: ``-1`` if the branch turned back,
    ``+1`` forward again."""

    eps: float
    y: np.ndarray
    mode: np.ndarray
    det_sign_changed: bool
    direction: int


#: Smallest cosine, in the arclength norm, between the unit tangents at the two ends of a
#: step across which ``det J`` changed sign and ``deps/ds`` did not, for the step to pass a
#: branch point on the branch it follows (about 18 degrees); a larger turn refuses it.
BRANCH_COSINE = 0.95
#: Longest step that may pass a branch point: a longer one across which ``det J`` changed
#: sign without a fold is refused and halved. On a branch of a problem without symmetry
#: ``det J`` changes sign only at folds; a long step that sees a sign change without one has
#: jumped across a sharp fold onto a nearby branch. Measured on the compressible particle
#: (``alpha = 0.6``, ``nu = 0.4``): at ``h = 0.12`` a step of 3.8e-3 jumped across the fold
#: at 0.3172554 (``deps/ds`` from 0.59 to -0.47 over 2e-4), which halving located; at
#: ``h = 0.08`` the first steps 0.005 and 0.02 ended at 0.30878 and 0.30973 without the cap,
#: 0.30878 and 0.30876 with it (docs/compressible.md).
BRANCH_DS = 1e-3


@dataclass(frozen=True)
class BranchPoint:
    """A simple branch point passed by the arclength phase: ``det J`` changed sign between
    the states at ``eps_before`` and ``eps_after`` while ``deps/ds`` kept its sign, and the
    unit tangents there agree to ``tangent_cosine`` (at least :data:`BRANCH_COSINE`), so
    the step stayed on the branch it followed. Another branch crosses it in between; the
    states beyond have one more (or one fewer) unstable direction, and are still the
    branch from ``eps = 0``."""

    eps_before: float
    eps_after: float
    tangent_cosine: float


@dataclass
class ContinuationResult:
    """Converged states at the targets in increasing ``eps``, the folds passed and why the
    march ended."""

    steps: list = field(default_factory=list)
    eps_max_reached: float = 0.0
    stop_reason: str = ""
    failures: list = field(default_factory=list)   #: :class:`Failure`, path order
    last: ContinuationStep | None = None   #: the last converged state of the path
    folds: list = field(default_factory=list)
    branch_points: list = field(default_factory=list)   #: :class:`BranchPoint`, path order
    iterations: int = 0                     #: inner iterations spent on the path
    kind: str = ""                          #: a :class:`StopKind` ("" while running)
    #: ``(eps, monitor(y))`` at every converged path state (with a ``monitor``), the
    #: states :func:`_sampled` solved between two steps included
    monitored: list = field(default_factory=list)
    #: the ``eps`` where the monitor first reached each of its ``levels`` on the path
    crossings: dict = field(default_factory=dict)
    #: the targets the path passed without a converged state there (path order)
    missed: list = field(default_factory=list)

    @property
    def completed(self) -> bool:
        """Whether every target converged."""
        return self.kind == StopKind.COMPLETED


#: The :class:`StopKind` values.
STOP_KINDS = tuple(k.value for k in StopKind)


def _kind(out: ContinuationResult) -> StopKind:
    """The :class:`StopKind` of a finished march."""
    if out.kind == StopKind.COMPLETED:
        return StopKind.COMPLETED
    if any(tp.direction < 0 for tp in out.folds):
        return StopKind.FOLD
    if out.kind:
        return StopKind(out.kind)
    last = out.failures[-1].kind if out.failures else None
    return StopKind.INVERTED if last == FailureKind.INVERTED else StopKind.SOLVER_FAILURE


def continuation(system, f: float, targets, y_start: np.ndarray, eps_start: float,
                 step0: float = 0.02, step_min: float = 1e-3, step_max: float = 0.1,
                 grow: float = 1.5, easy: int = 3, progress=None, newton_kw=None,
                 solver=None, arclength: bool = True, max_folds: int = 4,
                 max_arc_steps: int = 80, max_correction: float = 0.3,
                 max_iterations: int | None = None, patience: int = 2, monitor=None,
                 levels: dict | None = None) -> ContinuationResult:
    """March in ``eps`` from a converged state past every target (increasing).

    The path does not depend on the targets: natural-parameter steps from ``eps_start``,
    secant predictor (the first from ``y_start`` with its displacement scaled in proportion
    to ``eps``), the step grown by ``grow`` when the solve needs at most ``easy``
    iterations, halved on a failure or when the converged state lies further than
    ``max_correction`` times the predictor's step from the prediction (a sharply curved
    branch, where a large step could land on another branch), or when the sign of
    ``det J`` (:attr:`NewtonResult.det_sign`) differs from the last state's (the step
    crossed a fold or a branch point). A target passed by a path step is solved on its own
    from the interpolant of the step (:func:`_lagrange` through the last three states; a
    side solve that does not change the path) and reported; one whose solve fails is named
    in ``stop_reason``. After ``patience`` failures in a row, or when the step would fall
    below ``step_min``, the march switches to pseudo-arclength (:func:`arclength_march`;
    Newton only: ``arclength=True`` and no ``solver``), which follows the branch around its
    turning points; otherwise it stops when the step falls below ``step_min``. ``solver``
    replaces :func:`newton` (same signature and result), e.g. :func:`skfsi.fsi.picard.picard`;
    ``progress`` (e.g. ``print``) gets a line per attempt. ``max_iterations`` caps the
    inner iterations of the path steps (a budget; the march then stops with
    ``kind = 'budget'``). ``out.kind`` classifies the end (:data:`STOP_KINDS`).
    ``monitor`` (a scalar of the state, ``y -> float``) is evaluated at every path state of
    the primary branch (up to the first fold; ``out.monitored``); where it first rises
    through one of ``levels`` (``{name: level}``) the crossing is located on the path
    (:func:`_locate_level`) and its ``eps`` stored in ``out.crossings[name]``.
    """
    newton_kw = {"max_iter": 8} if newton_kw is None else newton_kw
    solve = newton if solver is None else solver
    method = solve.__name__.capitalize()   # "Newton", "Picard": named in the stop reason
    targets = sorted(float(t) for t in targets)
    out = ContinuationResult()
    prev = (eps_start, y_start)
    older = None
    step = step0
    k = fails = sign = 0                    # sign: of det J on the path (0: not known)
    watch = _Watch(monitor, levels, out, eps_start, y_start)

    def report(k, b, res, guess, folds_before=0, factors=None):
        """Report the targets from ``k`` on that the path step ending at ``b`` passed, each
        solved from ``guess(eps)`` (an interpolant of the step): on the step's ``factors``
        (:func:`_chord_solve`) if given, else (or if that fails) by ``solve``."""
        while k < len(targets) and targets[k] <= b[0] + 1e-12:
            t = targets[k]
            side = None
            if np.isclose(t, b[0], rtol=0, atol=1e-12):
                side = res
            elif factors is not None:
                t0 = time.perf_counter()
                ok, y_t, _, it_t, merits = _chord_solve(system, f, guess(t), t, factors,
                                                        np.zeros(len(b[1])), 1.0, t,
                                                        newton_kw.get("tol", 1e-9))
                if ok:
                    side = NewtonResult(y_t, True, it_t, merits, "converged",
                                        min_jacobian(system, y_t), time.perf_counter() - t0)
            if side is None:
                side = solve(system, guess(t), t, f, **newton_kw)
            if side.converged:
                out.steps.append(ContinuationStep(t, side.y, side.iterations, side.seconds,
                                                  folds_before))
            else:
                out.failures.append(Failure(t, FailureKind.TARGET, f"target: {side.reason}"))
            k += 1
        return k

    while k < len(targets):
        if max_iterations is not None and out.iterations >= max_iterations:
            out.stop_reason = (f"iteration budget of {max_iterations} {method} iterations "
                               f"used at eps = {prev[0]:.5g}")
            out.kind = StopKind.BUDGET
            break
        eps = prev[0] + step
        if older is not None:
            s = (eps - prev[0]) / (prev[0] - older[0])
            guess = prev[1] + s * (prev[1] - older[1])
        else:
            guess = _scaled_displacement(system, prev[1], eps / prev[0])
        res = solve(system, guess, eps, f, **newton_kw, **({} if solver else {"sign": True}))
        out.iterations += res.iterations
        if progress is not None:
            progress(f"eps = {eps:.5g}: {res.reason} in {res.iterations} iterations "
                     f"(|R| {res.residuals[0]:.1e} -> {res.residuals[-1]:.1e}, "
                     f"{res.seconds:.2f} s, min J_a = {res.min_J:.3f})")
        jump = (older is not None and np.linalg.norm(res.y - guess)
                > max_correction * np.linalg.norm(guess - prev[1]))
        crossed = res.det_sign * sign < 0
        refusal = (FailureKind.SIGN_CHANGE if res.converged and crossed else FailureKind.JUMP
                   if res.converged and jump else FailureKind.INVERTED
                   if res.reason == SolveStop.INVERTED else FailureKind.SOLVER)
        if res.converged and (jump or crossed):
            res = NewtonResult(res.y, False, res.iterations, res.residuals,
                               "det J changed sign within the step (a fold or a branch "
                               "point)" if crossed else "corrector far from the predictor",
                               res.min_J, res.seconds)
        if res.converged:
            fails, sign = 0, res.det_sign or sign
            points = [q for q in (older, prev, (eps, res.y)) if q is not None]
            watch.step(prev[0], eps, res.y, lambda t, p=points: _solved_at(
                system, f, t, _lagrange(p, t), newton_kw, solve))
            k = report(k, points[-1], res, lambda t, p=points: _lagrange(p, t))
            older, prev = prev, (eps, res.y)
            if res.iterations <= easy:
                step = min(step * grow, step_max)
            out.eps_max_reached = eps
            out.last = ContinuationStep(eps, res.y, res.iterations, res.seconds)
            continue
        out.failures.append(Failure(eps, refusal, res.reason))
        step /= 2
        fails += 1
        switch = arclength and solver is None and older is not None
        if step >= step_min and not (switch and fails >= patience):
            continue
        out.stop_reason = (f"step below {step_min:g} after {method} failure "
                           if step < step_min else f"{fails} {method} failures in a row "
                           ) + f"({res.reason}) at eps = {eps:.5g}"
        if switch:
            arclength_march(system, f, targets, k, prev, out, report,
                            ds0=max(step, 4 * step_min), max_folds=max_folds,
                            max_steps=max_arc_steps, progress=progress, watch=watch)
        break
    else:
        out.stop_reason, out.kind = COMPLETED, StopKind.COMPLETED
    solved = {st.eps for st in out.steps}
    out.missed = [fl.eps for fl in out.failures
                  if fl.kind == FailureKind.TARGET and fl.eps not in solved]
    if out.missed:
        passed_all = out.kind == StopKind.COMPLETED
        out.kind = "" if passed_all else out.kind          # a target missed: not completed
        out.stop_reason = ("the path passed every target" if passed_all
                           else out.stop_reason) + (
            "; no converged state at the target(s) eps = "
            + ", ".join(f"{e:.5g}" for e in out.missed) + " that it passed")
    out.kind = _kind(out)
    return out


#: Relative accuracy in the monitored value at which :func:`_locate_level` stops, and its
#: largest number of solves.
LEVEL_TOL, LEVEL_SOLVES = 1e-6, 8

#: Largest change of the monitor between the path states :class:`_Watch` compares when a
#: level is within reach of a step (within the step's change of the monitor plus this of its
#: ends), and the most side solves a step may take to get there (:func:`_sampled`). At
#: alpha = 0.6, h = 0.12 the largest surface ratio rises, falls back and rises again next to
#: the discrete end (3.19 at eps = 0.450, 3.16 at 0.455, 3.42 at 0.461, 3.29 at 0.464):
#: compared at the steps' ends only, the first crossing of 3.4 was 0.45913 with a first step
#: of 0.02 and 0.46574 with 0.005.
MONITOR_STEP, MONITOR_SOLVES = 0.05, 20


def _solved_at(system, f, eps, guess, newton_kw, solve=None):
    """``(eps, y)`` of a side solve at ``eps`` from ``guess``, or ``None`` if it fails."""
    res = (solve or newton)(system, guess, eps, f, **newton_kw)
    return (eps, res.y) if res.converged else None


def _locate_level(solve_at, a, b, ga, gb, level, monitor):
    """Where ``monitor`` reaches ``level`` between the path parameters ``a`` (value ``ga <
    level``) and ``b`` (``gb >= level``): regula falsi (Illinois) on ``g(x) - level`` with
    ``solve_at(x) -> (eps, y)`` (the state on the path at parameter ``x``, ``None`` if its
    solve fails), to :data:`LEVEL_TOL`. Returns the crossing's ``eps``, or ``None`` if a
    solve failed or the solves ran out."""
    side = 0
    for _ in range(LEVEL_SOLVES):
        x = (a * (gb - level) - b * (ga - level)) / (gb - ga)
        state = solve_at(x)
        if state is None:
            return None
        e, y = state
        g = monitor(y)
        if abs(g - level) <= LEVEL_TOL * abs(level):
            return e
        if g < level:
            a, ga = x, g
            gb = (gb - level) / 2 + level if side < 0 else gb
            side = -1
        else:
            b, gb = x, g
            ga = (ga - level) / 2 + level if side > 0 else ga
            side = 1
    return None


class _Watch:
    """The monitor of a march (:func:`continuation`): its value at each path state and the
    first crossing of each level, located by :func:`_locate_level`."""

    def __init__(self, monitor, levels, out, eps, y):
        self.monitor, self.levels, self.out = monitor, dict(levels or {}), out
        if monitor is not None:
            self.last = float(monitor(y))
            out.monitored.append((float(eps), self.last))

    def step(self, eps_from, eps_to, y, solve_at, params=None):
        """A path step from ``eps_from`` to the converged ``(eps_to, y)``; ``solve_at(x)``
        gives the state at the path parameter ``x`` (``params = (x_from, x_to)``; default:
        ``eps`` itself)."""
        if self.monitor is None:
            return
        g = float(self.monitor(y))
        a, b = params or (eps_from, eps_to)
        open_levels = [lv for name, lv in self.levels.items() if name not in self.out.crossings]
        reach = abs(g - self.last) + MONITOR_STEP
        near = [lv for lv in open_levels
                if min(self.last, g) - reach < lv <= max(self.last, g) + reach]
        ends = [(a, eps_from, self.last), (b, eps_to, g)]
        points = _sampled(solve_at, self.monitor, *ends, near) if near else ends
        for name, level in self.levels.items():
            if name in self.out.crossings:
                continue
            for (x0, e0, g0), (x1, e1, g1) in itertools.pairwise(points):
                if g0 < level <= g1:
                    e = _locate_level(solve_at, x0, x1, g0, g1, level, self.monitor)
                    if e is None:  # a side solve failed: linear in g between the two states
                        e = e0 + (e1 - e0) * (level - g0) / (g1 - g0)
                    self.out.crossings[name] = float(e)
                    break
        self.last = g
        self.out.monitored += [(float(e), gp) for _, e, gp in points[1:]]


def _sampled(solve_at, monitor, start, end, levels):
    """The path between ``start`` and ``end`` (each ``(x, eps, monitor)``, ``x`` the path
    parameter) sampled at side solves, in path order: an interval is halved until the
    monitor changes by at most :data:`MONITOR_STEP` across it and its parent's midpoint was
    within :data:`MONITOR_STEP` of the mean of the parent's ends (a crest inside a step
    whose ends are close is seen), until an interval crosses each of ``levels`` upwards or
    :data:`MONITOR_SOLVES` solves are spent (an interval whose midpoint's solve fails is
    kept whole). Returns the points in path order."""
    points, smooth, solves, k, found = [start, end], [False], 0, 0, set()
    while k < len(points) - 1 and solves < MONITOR_SOLVES and len(found) < len(levels):
        (x0, _, g0), (x1, _, g1) = points[k], points[k + 1]
        if not (smooth[k] and abs(g1 - g0) <= MONITOR_STEP):
            solves += 1
            state = solve_at((x0 + x1) / 2)
            if state is not None:
                gm = float(monitor(state[1]))
                points.insert(k + 1, ((x0 + x1) / 2, state[0], gm))
                smooth[k:k + 1] = [abs(gm - (g0 + g1) / 2) <= MONITOR_STEP] * 2
                continue
        found.update(lv for lv in levels if g0 < lv <= g1)
        k += 1
    return points


def _dR_deps(system, y, eps, f, r1=None):
    """Exact ``dR/deps`` (:func:`branch_tangent`): with ``R(e) = A + B / e + e C``,
    ``u = B / eps`` and ``v = eps C`` follow from ``R`` at ``eps``, ``2 eps``, ``eps / 2``:
    ``R(eps) - R(2 eps) = u / 2 - v``, ``R(eps / 2) - R(eps) = u - v / 2``; then
    ``dR/deps = (v - u) / eps``. ``r1``: ``R(y, eps)`` if the caller has it."""
    R = system.reduced_residual
    r1 = R(y, eps, f) if r1 is None else r1
    r2, r3 = (R(y, e, f) for e in (2 * eps, eps / 2))
    v = (r3 - 3 * r1 + 2 * r2) / 1.5
    u = 2 * (r1 - r2) + 2 * v
    return (v - u) / eps


def _bordered(system, y, eps, f, ty, te, zeta, R=None) -> BorderedSolve:
    """The factorised matrix ``[[J, dR/deps], [zeta t_y^T, t_eps]]`` of the arclength
    Newton step at ``(y, eps)`` (``R``: the residual there, if known)."""
    return BorderedSolve(system.reduced_jacobian(y, eps), _dR_deps(system, y, eps, f, R),
                         zeta * ty, te)


def _damped(system, f, y, eps, dz, constraint, merit):
    """The update ``dz`` of ``(y, eps)`` halved, up to six times, until every element stays
    valid and the merit ``|(R, N)|`` (``N = constraint(y, eps)``) falls below ``merit``.
    Returns ``((y, eps, R, N, merit) there, False)``, or ``(None, inverted)`` if no halving
    did (``inverted``: none kept the elements valid)."""
    inverted = True
    for _ in range(7):
        y_t, eps_t = y + dz[:-1], eps + dz[-1]
        if valid_map(system, y_t):
            inverted = False
            R_t = system.reduced_residual(y_t, eps_t, f)
            N_t = constraint(y_t, eps_t)
            m_t = float(np.hypot(np.linalg.norm(R_t), N_t))
            if m_t < merit:
                return (y_t, eps_t, R_t, N_t, m_t), False
        dz = dz / 2
    return None, inverted


def _corrector(system, f, start, tangent, zeta, ds, chord, tol, max_iter, contraction):
    """Newton on ``R(y, eps) = 0``, ``zeta t_y . (y - y_k) + t_eps (eps - eps_k) = ds`` from
    the predictor ``start + ds t`` (``chord``: a list that may hold factors for a first
    chord iteration; they are taken out of it, so that they go when used), damped so that
    the merit ``|(R, N)|`` falls, abandoned when Deuflhard's contraction ``theta = |J^-1
    (R, N)(z_new)| / |dz|`` (the simplified Newton correction on the same factors against
    the step) exceeds ``contraction`` in a Newton iteration (Newton's rate at a singular
    point is 1/2; a chord iteration, on another state's factors, is not judged). Returns
    ``(converged, y, eps, iterations, merits, inverted, factors)``
    (``inverted``: the last iteration failed only by inverting an element; ``factors``:
    ``None`` unless converged, else the :func:`_bordered` matrix of the last iteration that
    built one, at the state one update before the returned one, or, if none did (the
    predictor or the chord iteration converged), at the returned state)."""
    (eps_k, y_k), (ty, te) = start, tangent
    y, eps = y_k + ds * ty, eps_k + ds * te

    def constraint(y, eps):
        return zeta * (ty @ (y - y_k)) + te * (eps - eps_k) - ds

    converged, it, norms, inverted, last = False, 0, [], False, None
    while it <= max_iter:
        R = system.reduced_residual(y, eps, f)
        N = constraint(y, eps)
        norms.append(float(np.hypot(np.linalg.norm(R), N)))
        if np.linalg.norm(R) <= tol and abs(N) <= tol:
            converged = True
            break
        if it == max_iter or not np.all(np.isfinite(R)):
            break
        try:
            chord_step = bool(chord)
            if chord_step:
                M = chord.pop().rebordered(zeta * ty, te)
            else:
                last = None               # the previous factors go before the next are built
                M = last = _bordered(system, y, eps, f, ty, te, zeta, R)
            dz = M(-np.concatenate([R, [N]]))
        except ValueError:
            last = None
            break
        it += 1
        full = np.linalg.norm(dz)
        accepted, inverted = _damped(system, f, y, eps, dz, constraint, norms[-1])
        if accepted is None:
            M = None
            break
        y, eps, R_t, N_t, merit = accepted
        if merit > tol and not chord_step:    # a chord step's factors are a guess
            # Deuflhard's contraction: the simplified Newton correction on the same factors
            # against the undamped step, a ratio in the unknowns (affine invariant); the
            # residual's ratio mixes rows of unlike scale and refused converging steps
            theta = np.linalg.norm(M(-np.concatenate([R_t, [N_t]]))) / full
            if theta > contraction:
                norms.append(merit)
                M = None
                break
        M = None
    if not converged:
        last = None
    elif last is None:
        try:
            last = _bordered(system, y, eps, f, ty, te, zeta, R)
        except ValueError:
            converged = False
    return converged, y, eps, it, norms, inverted, last


#: Largest number of iterations of :func:`_chord_solve`, and the factor by which each must
#: reduce the merit (else it gives up: the factors are too far from the state's). A level
#: crossing's solve on the factors at the end of its step (alpha = 0.6, h = 0.12) reduced
#: the merit by 0.51, 0.38, 0.30, 0.24, 0.20 in its first five iterations.
CHORD_ITER, CHORD_RATE = 25, 0.9


def _chord_solve(system, f, y, eps, M, c, d, value, tol):
    """Simplified Newton on ``R(y, eps) = 0``, ``c . y + d eps = value`` from ``(y, eps)``,
    every iteration on the factors of :class:`~skfsi.linalg.BorderedSolve` ``M`` (a nearby
    state's, rebordered with ``(c, d)``; unchecked solves) and none built, so that a side
    solve of the march (a target, a level crossing) costs no factorisation and leaves the
    march's own factors, and with them its path, as they were. ``c = 0``, ``d = 1``: the
    solve at fixed ``eps = value``. Damped as the corrector is (:func:`_damped`); abandoned
    when an iteration does not reduce the merit by :data:`CHORD_RATE` or after
    :data:`CHORD_ITER`. Returns ``(converged, y, eps, iterations, merits)``."""
    B = M.rebordered(c, d)

    def constraint(y, eps):
        return c @ y + d * eps - value

    R, N = system.reduced_residual(y, eps, f), constraint(y, eps)
    merits = [float(np.hypot(np.linalg.norm(R), N))]
    for it in range(CHORD_ITER + 1):
        if np.linalg.norm(R) <= tol and abs(N) <= tol:
            return True, y, eps, it, merits
        if (it == CHORD_ITER or not np.isfinite(merits[-1])
                or (it and merits[-1] > CHORD_RATE * merits[-2])):
            break
        accepted, _ = _damped(system, f, y, eps, B.raw(-np.concatenate([R, [N]])),
                              constraint, merits[-1])
        if accepted is None:
            break
        y, eps, R, N, merit = accepted
        merits.append(merit)
    return False, y, eps, it, merits


#: Relative size of ``deps/ds`` (against its value at the step's start) at which
#: :func:`_locate_fold` stops, and its largest number of corrector solves: the fold's
#: ``eps`` is then off by about ``(tol t_eps)^2 / (2 |d2eps/ds2|)``: 1e-9 at the sharp ALE
#: folds (alpha = 0.6), up to 1e-6 at the flattest of the map's (two marches whose steps'
#: tangents differed gave folds that far apart).
FOLD_TOL, FOLD_SOLVES = 1e-4, 6


def _locate_fold(system, f, start, tangent, zeta, ds, slope, end, tol, max_iter):
    """The turning point inside an arclength step from ``start`` (``s = 0``, ``deps/ds =
    t_eps``) to ``end = (eps, y, t)`` (``s = ds``, ``deps/ds = slope``, of the other sign):
    the root of ``g(s) = deps/ds`` by regula falsi (Illinois) on corrector solves from
    ``start`` along the same tangent, to :data:`FOLD_TOL`. Located this way the fold does
    not depend on where the march's steps happened to fall (interpolating ``eps`` between
    the two states did, by up to 1e-3). Returns ``(eps, y, mode, s)`` of the last converged
    state (``mode``: the unit branch tangent's ``y`` part there); if a solve fails, the
    better of the two ends."""
    ty, te = tangent
    a, ga, b, gb = 0.0, te, ds, slope
    best = (end[0], end[1], end[2][:-1], ds) if abs(slope) < abs(te) else (*start, ty, 0.0)
    side = 0
    for _ in range(FOLD_SOLVES):
        s = (a * gb - b * ga) / (gb - ga)
        ok, y, eps, *_, M = _corrector(system, f, start, tangent, zeta, s, [], tol,
                                       max_iter, 0.5)
        if not ok:
            break
        try:
            t = M(np.r_[np.zeros(len(y)), 1.0])
        except ValueError:
            break
        M = None                        # its factors go before the next solve's are built
        best = (eps, y, _unit_tangent(t, zeta)[:-1], s)
        g = t[-1]
        if abs(g) <= FOLD_TOL * abs(te):
            break
        if np.sign(g) == np.sign(ga):
            a, ga = s, g
            gb = gb / 2 if side < 0 else gb
            side = -1
        else:
            b, gb = s, g
            ga = ga / 2 if side > 0 else ga
            side = 1
    return best


def _unit_tangent(t: np.ndarray, zeta: float) -> np.ndarray:
    """``t = (t_y, t_eps)`` scaled to unit length in the arclength norm
    ``zeta |t_y|^2 + t_eps^2``."""
    return t / np.sqrt(zeta * (t[:-1] @ t[:-1]) + t[-1] ** 2)


def arclength_march(system, f, targets, k, prev, out: ContinuationResult, report,
                    ds0: float, ds_min: float = 1e-4, ds_max: float = 0.02, grow: float = 1.5,
                    easy: int = 3, max_folds: int = 4, max_steps: int = 80,
                    max_back: float = 0.05, tol: float = 1e-9, max_iter: int = 8,
                    contraction: float = 0.5, progress=None, watch=None) -> None:
    """Pseudo-arclength continuation from the converged state ``prev``, appending to
    ``out`` (``report`` reports the targets from index ``k`` that a step passes).

    Unknowns ``(y, eps)``; each step solves ``R(y, eps) = 0`` together with
    ``zeta t_y . (y - y_k) + t_eps (eps - eps_k) = ds`` by Newton on the bordered matrix
    :func:`_bordered` (exact ``dR/deps``), ``(t_y, t_eps)`` the unit tangent in the norm
    ``zeta |y|^2 + eps^2`` with ``zeta = 1 / |dy/deps|^2`` at the start (so that ``ds`` is
    about ``sqrt(2) deps`` there). The next tangent solves the bordered system with the
    right-hand side ``(0, 1)``, which keeps the orientation, on the factors of the
    corrector's last Newton iteration (one update before the converged state, whose
    residual that update took below ``tol``; as :func:`newton`'s ``det_sign``): a step
    costs one factorisation fewer. The first corrector iteration of the next step is a
    chord step on those factors (:meth:`BorderedSolve.rebordered`).
    A corrector whose contraction (:func:`_corrector`) exceeds ``contraction`` in an
    iteration is abandoned (Newton's rate at a singular point is 1/2), and ``ds`` is
    halved, and not grown on the next step. A sign change of ``t_eps`` is a turning point
    (:class:`TurningPoint`, with whether ``det J`` changed sign too). A sign change of
    ``det J`` without one is a branch point crossed: passed (:class:`BranchPoint`) if the
    step is no longer than :data:`BRANCH_DS` and the unit tangent turned by less than
    :data:`BRANCH_COSINE` allows over it (the corrector stayed on its branch; a jump to the
    crossing branch turns it, a long step may jump across a sharp fold), else the step is
    refused and halved, and the march stops (``kind = 'branch point'``) if that persists to
    ``ds_min``.
    Targets beyond every ``eps`` reported so far are reported when a forward step passes
    them (with the number of folds passed), each solved on the step's factors
    (:func:`_chord_solve`; level crossings too), so that no second factorisation is built
    while those are kept for the next step. Stops at the last target, after ``max_folds``
    folds or ``max_steps`` steps, when the branch has turned back and fallen ``max_back``
    (relative) below that fold without turning forward again, or when a step fails at
    ``ds_min``; ``out.stop_reason`` says which. ``watch`` (:class:`_Watch`) follows the
    march's monitor, its crossings located by corrector solves along the step's tangent.
    """
    eps_k, y_k = prev
    lu = factorize(system.reduced_jacobian(y_k, eps_k), symmetric=True)
    ty, sign_k = -lu(_dR_deps(system, y_k, eps_k, f)), lu.det_sign()
    lu = M = None                               # factors live only while they are used
    zeta = 1.0 / max(float(ty @ ty), 1e-30)
    unit = _unit_tangent(np.r_[ty, 1.0], zeta)
    ty, te = unit[:-1], unit[-1]
    ds = min(ds0, ds_max)
    base = out.stop_reason
    chord, retry = [], False
    for _ in range(max_steps):
        t0 = time.perf_counter()
        converged, y, eps, it, norms, inverted, M = _corrector(
            system, f, (eps_k, y_k), (ty, te), zeta, ds, chord, tol, max_iter, contraction)
        chord.clear()
        if progress is not None:
            progress(f"arclength ds = {ds:.2e}: eps = {eps:.5g}, "
                     f"{'converged' if converged else 'failed'} in {it} iterations "
                     f"(|R| {' '.join(f'{n:.1e}' for n in norms)}, "
                     f"min J_a = {min_jacobian(system, y):.3f})")
        crossed = False
        if converged:
            try:
                t_new = M(np.r_[np.zeros(len(y)), 1.0])
                slope = t_new[-1]             # deps/ds along the step's own ds (row: t_k)
                sign = M.lu.det_sign()
                crossed = sign != sign_k and np.sign(t_new[-1]) == np.sign(te)
                if crossed:
                    unit = _unit_tangent(t_new, zeta)
                    cosine = float(zeta * (unit[:-1] @ ty) + unit[-1] * te)
                    if cosine >= BRANCH_COSINE and ds <= BRANCH_DS:
                        out.branch_points.append(BranchPoint(eps_k, eps, cosine))
                        crossed = False
                        if progress is not None:
                            progress(f"  passed a branch point between eps = {eps_k:.6g} "
                                     f"and {eps:.6g} (tangent cosine {cosine:.4f})")
            except ValueError:
                converged, inverted = False, False
        if not converged or crossed:
            M = None                             # a refused step's factors go now
            out.failures.append(
                Failure(eps, FailureKind.SIGN_CHANGE, "arclength: det J changed sign without "
                        "a fold") if crossed else
                Failure(eps, FailureKind.INVERTED if inverted else FailureKind.SOLVER,
                        "arclength corrector" + (": inverted element" if inverted else "")))
            retry = True
            ds /= 2
            if ds < ds_min:
                out.stop_reason = f"{base}; " + (
                    f"det J changes sign without a fold after eps = {eps_k:.5g} at every step "
                    f"down to {ds_min:g}: a branch point, beyond which the branch from "
                    f"eps = 0 is not known" if crossed else
                    f"arclength step below {ds_min:g} at eps = {eps_k:.5g}"
                ) + f" ({len(out.folds)} folds passed)"
                out.kind = StopKind.BRANCH_POINT if crossed else ""
                return
            continue
        chord.append(M)
        M = None
        if progress is not None:
            progress(f"  sign det J = {sign:+d}, deps/ds = {t_new[-1]:+.3e}")
        t_new = _unit_tangent(t_new, zeta)
        primary = not out.folds           # this step starts on the primary branch
        watched = (eps, y, ds)             # ... which it follows to its end or to the fold
        if np.sign(t_new[-1]) != np.sign(te):
            chord.clear()                        # its factors go before the fold's solves
            e_f, y_f, m_f, s_f = _locate_fold(system, f, (eps_k, y_k), (ty, te), zeta, ds,
                                              slope, (eps, y, t_new), tol, max_iter)
            out.folds.append(TurningPoint(e_f, y_f, m_f, bool(sign != sign_k),
                                          int(np.sign(t_new[-1]))))
            watched = (e_f, y_f, s_f)
            if progress is not None:
                progress(f"  fold at eps = {e_f:.7g}")
        if watch is not None and primary:
            def along(s, start=(eps_k, y_k), tangent=(ty, te)):
                ok = False
                if chord:
                    ok, y_s, e_s, *_ = _chord_solve(
                        system, f, start[1] + s * tangent[0], start[0] + s * tangent[1],
                        chord[0], zeta * tangent[0], tangent[1],
                        zeta * (tangent[0] @ start[1]) + tangent[1] * start[0] + s, tol)
                if not ok:             # the step's factors go before the corrector's
                    chord.clear()
                    ok, y_s, e_s, *_ = _corrector(system, f, start, tangent, zeta, s, [],
                                                  tol, max_iter, contraction)
                return (e_s, y_s) if ok else None

            watch.step(eps_k, watched[0], watched[1], along, params=(0.0, watched[2]))
        if eps > out.eps_max_reached:
            if t_new[-1] > 0 and te > 0:        # not across a fold: interpolation holds
                res = NewtonResult(y, True, it, [], SolveStop.CONVERGED, min_jacobian(system, y),
                                   time.perf_counter() - t0)
                ends = ((eps_k, y_k, ty / te), (eps, y, t_new[:-1] / t_new[-1]))
                k = report(k, (eps, y), res, lambda t, e=ends: _hermite(*e, t),
                           len(out.folds), chord[0] if chord else None)
            out.eps_max_reached = eps
            out.last = ContinuationStep(eps, y, it, time.perf_counter() - t0,
                                        len(out.folds))
        eps_k, y_k, ty, te, sign_k = eps, y, t_new[:-1], t_new[-1], sign
        if k >= len(targets):
            out.stop_reason, out.kind = COMPLETED, StopKind.COMPLETED
            return
        back = [tp.eps for tp in out.folds if tp.direction < 0]
        if back and out.folds[-1].direction < 0 and eps < (1 - max_back) * back[-1]:
            out.stop_reason = (f"{base}; the branch turned back at eps = {back[-1]:.5g} and "
                               f"did not turn forward again down to eps = {eps:.5g}")
            return
        if len(out.folds) >= max_folds:
            out.stop_reason = f"{base}; stopped after {len(out.folds)} folds at eps = {eps:.5g}"
            return
        if it <= easy and not retry:
            ds = min(ds * grow, ds_max)
        retry = False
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
    fold at which the continuation stops (see docs/research.md, "Where the ALE march stops")."""
    def pressures(t):
        _, _, pf, ps, _, _ = system.split(system.T @ t)
        return np.maximum(np.abs(pf), np.abs(ps))

    t0, t1 = (branch_tangent(system, y, e, f) for e, y in (early, late))
    growth = float(pressures(t1).max() / pressures(t0).max())
    k = int(np.argmax(pressures(t1 - t0)))
    z, r = system.bpF.doflocs[:, k]
    return FoldReport(early[0], late[0], growth, float(z), float(r),
                      float(np.degrees(np.arctan2(r, z))))


def _lagrange(points, t):
    """The polynomial through the states ``points = [(eps_i, y_i), ...]`` at ``eps = t``."""
    out = 0.0
    for i, (ei, yi) in enumerate(points):
        w = np.prod([(t - ej) / (ei - ej) for j, (ej, _) in enumerate(points) if j != i])
        out = out + w * yi
    return out


def _hermite(a, b, t):
    """The cubic through ``a = (eps_a, y_a, dy/deps)`` and ``b`` (same) at ``eps = t``."""
    (e0, y0, m0), (e1, y1, m1) = a, b
    h, s = e1 - e0, (t - e0) / (e1 - e0)
    return ((1 + 2 * s) * (1 - s) ** 2 * y0 + s * (1 - s) ** 2 * h * m0
            + s**2 * (3 - 2 * s) * y1 - s**2 * (1 - s) * h * m1)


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
