"""One nonlinear solve of a :class:`~skfsi.continuation.protocol.Problem` at fixed ``eps``:
damped Newton with failure detection, and the branch tangent."""

from __future__ import annotations

import time
from dataclasses import dataclass
from enum import StrEnum
from typing import ClassVar

import numpy as np

from skfsi.checks import check_field
from skfsi.linalg import factorize

__all__ = ["CHORD_ITER", "CHORD_RATE", "NewtonOptions", "NewtonResult", "SolveStop",
           "branch_tangent", "chord", "chord_hopeless", "newton", "verdict"]

#: Largest number of iterations of a solve on another state's factors (:func:`chord`,
#: :func:`skfsi.continuation.bordered.chord_solve`), and the factor by which each must
#: reduce the residual (else it gives up: the factors are too far from the state's). On the
#: ALE a solve on the factors at the end of its step reduces the residual by 0.5 to 0.2 an
#: iteration; an iteration costs a few hundredths of a factorisation.
CHORD_ITER, CHORD_RATE = 25, 0.9


class SolveStop(StrEnum):
    """Why one nonlinear solve (Newton or Picard) ended: ``NewtonResult.reason``."""

    CONVERGED = "converged"
    DIVERGED = "diverged"
    NOT_FINITE = "not finite"
    NO_DESCENT = "no descent"             #: no damped step lowered the residual
    INVERTED = "inverted element"         #: every damped step left the admissible states
    SINGULAR = "singular Jacobian"
    SINGULAR_BLOCK = "singular block"     #: Picard: a block solve failed
    MAX_ITERATIONS = "max iterations"
    FAR = "first step too far"            #: longer than the caller's ``max_move``


@dataclass(frozen=True)
class NewtonOptions:
    """Damped Newton (:func:`skfsi.continuation.newton`).

    Attributes
    ----------
    tol
        Converged when ``norm(R) <= tol``.
    max_iter
        Largest number of Jacobian solves.
    divergence
        Diverged when the residual exceeds this times the first one.
    max_halvings
        Halvings of a step that inverts the state or raises the residual.
    reuse
        The factors of an earlier iterate's Jacobian are kept while every step on them
        contracts by at least this (``|dy_k+1| <= reuse |dy_k|``, Deuflhard's estimate of
        the rate); a step that does not refactorises at its iterate. 0: a new Jacobian for
        every step (plain Newton).
    """

    tol: float = 1e-9
    max_iter: int = 15
    divergence: float = 1e4
    max_halvings: int = 6
    reuse: float = 0.25

    #: The solver's name in stop reasons.
    name: ClassVar[str] = "Newton"

    def __post_init__(self):
        for name in ("tol", "max_iter", "divergence"):
            check_field(self, name, 0.0, open_low=True)
        check_field(self, "max_halvings", 0.0)
        check_field(self, "reuse", 0.0, 1.0, open_high=True)

    def solve(self, problem, y0, eps: float, sign: bool = False, factors: list | None = None,
              max_move: float | None = None):
        """:func:`newton` with these options."""
        return newton(problem, y0, eps, self, sign=sign, factors=factors, max_move=max_move)


@dataclass(frozen=True)
class NewtonResult:
    """Outcome of one nonlinear solve.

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
    seconds
        Wall time of the solve.
    det_sign
        Sign of ``det J`` from the last factorisation this solve made (0 if not asked for,
        none was made or the solver has no Jacobian).
    factorizations
        Jacobians assembled and factorised.
    """

    y: np.ndarray
    converged: bool
    iterations: int
    residuals: list
    reason: SolveStop
    seconds: float
    det_sign: int = 0
    factorizations: int = 0


def verdict(residuals: list, tol: float, divergence: float,
            admissible: bool = True) -> SolveStop | None:
    """Why a solve stops at its last residual norm: not finite, a state that is not
    admissible, converged (at most ``tol``) or diverged (``divergence`` times the first);
    ``None``: it goes on.

    Parameters
    ----------
    residuals
        The residual norms so far, the first and the last among them.
    tol, divergence
        The tolerance and the divergence factor.
    admissible
        Whether the last state is admissible.
    """
    norm = residuals[-1]
    if not np.isfinite(norm):
        return SolveStop.NOT_FINITE
    if not admissible:
        return SolveStop.INVERTED
    if norm <= tol:
        return SolveStop.CONVERGED
    if norm > divergence * residuals[0]:
        return SolveStop.DIVERGED
    return None


def newton(problem, y0: np.ndarray, eps: float, options: NewtonOptions = NewtonOptions(),
           sign: bool = False, factors: list | None = None,
           max_move: float | None = None) -> NewtonResult:
    """Damped Newton on ``R(y, eps) = 0`` with the problem's Jacobian, its factors reused
    while they contract.

    Each step ``dy = J^-1 R`` is taken on the factors of the Jacobian at an earlier iterate
    (a chord step) as long as it contracts, ``|dy| <= options.reuse |dy_prev|`` with
    ``dy_prev`` the previous full step (its solve unchecked: no refinement, no costlier
    pivoting on a matrix that is not the iterate's); a step that does not is made again on
    the Jacobian at its own iterate (a Newton step). ``sign`` asks for the sign of
    ``det J``, so the first step is a Newton step whatever ``factors`` holds. Each step is
    halved (up to ``options.max_halvings`` times) until the state stays admissible
    (:meth:`Problem.admissible`) and the residual does not increase; a chord step that finds
    none is made again as a Newton step. Stops on ``norm(R) <= tol`` (converged), a
    residual ``divergence`` times the first one, a non-finite residual, no acceptable
    Newton step (``'inverted element'`` or ``'no descent'``), or ``max_iter`` steps. Never
    raises for a failed solve: the caller reads ``reason``.

    Parameters
    ----------
    problem
        A :class:`~skfsi.continuation.protocol.Problem`.
    y0, eps
        The first iterate and the parameter.
    options
        :class:`NewtonOptions`.
    sign
        Return the sign of ``det J`` (``det_sign``) from this solve's last factorisation.
    factors
        A list that may hold the factors of a nearby state's Jacobian (``factorize``'s
        object) to start from; the solve takes them out of it, so that they go when
        replaced, and leaves its last factors in it.
    max_move
        A first step longer than this ends the solve (``'first step too far'``): the caller
        would refuse where it leads (a march's step whose state lands far from its
        prediction), so the iterations to get there are not spent. ``None``: no limit.
    """
    t0 = time.perf_counter()
    y = y0.copy()
    R = problem.residual(y, eps)
    residuals = [problem.norm(R)]
    reason = SolveStop.MAX_ITERATIONS
    it = built = 0
    lu = factors.pop() if factors and not sign else None
    if factors:
        factors.clear()
    fresh, det_sign, previous = False, 0, None   # fresh: the factors are at this iterate's J
    while True:
        norm = residuals[-1]
        stop = verdict(residuals, options.tol, options.divergence)
        if stop is not None:
            reason = stop
            break
        if it == options.max_iter:
            break
        step = None
        if lu is not None and not fresh and options.reuse:
            step = getattr(lu, "raw", lu)(R)    # a chord step: its contraction judges it
            if previous is not None and not np.linalg.norm(step) <= options.reuse * previous:
                step = None
        if step is None:
            try:
                lu = None                 # the previous factors go before the next are built
                lu = factorize(problem.jacobian(y, eps), symmetric=True)
                built += 1
                fresh = True
                det_sign = lu.det_sign() if sign else 0
                step = lu(R)
            except ValueError:
                lu = None
                reason = SolveStop.SINGULAR
                break
        if it == 0 and max_move is not None and np.linalg.norm(step) > max_move:
            reason = SolveStop.FAR
            break
        it += 1
        trial, R_trial, n_trial, failed = _damped(problem, y, eps, step, norm,
                                                  options.max_halvings)
        if failed:
            reason = failed
            if not fresh:                 # a chord step may fail where Newton's does not
                lu = None
                continue
            break
        previous = np.linalg.norm(step)
        fresh = False
        y, R = trial, R_trial
        residuals.append(n_trial)
        reason = SolveStop.MAX_ITERATIONS
    if factors is not None and lu is not None:
        factors.append(lu)
    return NewtonResult(y, reason == SolveStop.CONVERGED, it, residuals, reason,
                        time.perf_counter() - t0, det_sign, built)


def _damped(problem, y, eps, step, norm, max_halvings):
    """``y - t step`` at the first ``t = 1, 1/2, ...`` (at most ``max_halvings`` halvings)
    where the state is admissible and the residual norm falls below ``norm``: ``(state, its
    residual, its norm, None)``, or ``(None, None, None, why)`` if none did (``why``: the
    last halving's ``'inverted element'`` or ``'no descent'``)."""
    t, why = 1.0, None
    for _ in range(max_halvings + 1):
        trial = y - t * step
        if problem.admissible(trial):
            R_trial = problem.residual(trial, eps)
            n_trial = problem.norm(R_trial)
            if np.isfinite(n_trial) and n_trial < norm:
                return trial, R_trial, n_trial, None
            why = SolveStop.NO_DESCENT
        else:
            why = SolveStop.INVERTED
        t /= 2
    return None, None, None, why


def chord_hopeless(merits: list, tol: float) -> bool:
    """Whether a solve on another state's factors, its merits ``merits`` so far (one per
    iterate), should give up: after :data:`CHORD_ITER` iterations, when the last one did
    not reduce the merit by :data:`CHORD_RATE`, or when at the last one's rate ``rho`` the
    ``log(tol / merit) / log(rho)`` iterations still needed would exceed the budget (a
    factorisation then costs less)."""
    it = len(merits) - 1
    if it == 0:
        return False
    rho = merits[-1] / merits[-2]
    if it >= CHORD_ITER or not rho <= CHORD_RATE:
        return True
    return rho > 0 and it + np.log(tol / merits[-1]) / np.log(rho) > CHORD_ITER


def chord(problem, y0: np.ndarray, eps: float, lu, tol: float,
          max_halvings: int = 6) -> NewtonResult:
    """Simplified Newton on ``R(y, eps) = 0`` from ``y0``, every step ``dy = J0^-1 R`` on the
    factors ``lu`` of a nearby state's Jacobian ``J0`` (unchecked solves) and none built, so
    that a side solve of a march (a target, a monitor's sample) costs no factorisation and
    leaves the march's factors, and with them its path, as they were. Each step is halved
    (up to ``max_halvings`` times) until the state stays admissible and the residual falls;
    the solve is abandoned when :func:`chord_hopeless` says so (``converged`` false: the
    caller solves by Newton)."""
    t0 = time.perf_counter()
    solve = getattr(lu, "raw", lu)
    y = y0.copy()
    R = problem.residual(y, eps)
    residuals = [problem.norm(R)]
    reason, it = SolveStop.MAX_ITERATIONS, 0
    while (stop := verdict(residuals, tol, np.inf)) is None:
        if chord_hopeless(residuals, tol):
            break
        trial, R_trial, n_trial, failed = _damped(problem, y, eps, solve(R), residuals[-1],
                                                  max_halvings)
        if failed:
            stop = SolveStop.NO_DESCENT
            break
        it += 1
        y, R = trial, R_trial
        residuals.append(n_trial)
    reason = stop or reason
    return NewtonResult(y, reason == SolveStop.CONVERGED, it, residuals, reason,
                        time.perf_counter() - t0)


def branch_tangent(problem, y: np.ndarray, eps: float) -> np.ndarray:
    """Tangent ``dy/deps`` of the solution branch at a converged state: ``J t = -dR/deps``.

    Parameters
    ----------
    problem
        A :class:`~skfsi.continuation.protocol.Problem`.
    y, eps
        The converged state.
    """
    lu = factorize(problem.jacobian(y, eps), symmetric=True)
    return -lu(problem.eps_derivative(y, eps))
