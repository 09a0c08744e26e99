"""A march in ``eps``: natural-parameter steps from a converged state past every target,
pseudo-arclength where they fail."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from skfsi.continuation.arclength import follow
from skfsi.continuation.nonlinear import NewtonOptions, NewtonResult, SolveStop
from skfsi.continuation.options import MarchOptions
from skfsi.continuation.path import Path, lagrange
from skfsi.continuation.records import (
    COMPLETED,
    ContinuationResult,
    ContinuationStep,
    Failure,
    FailureKind,
    StopKind,
)

__all__ = ["JUMP_MARGIN", "march"]

#: A natural step's Newton solve ends after its first step if that is longer than this
#: times the correction the march accepts (``MarchOptions.max_correction`` times the
#: predictor's step), where the arclength phase takes over after refusals: the converged
#: state would almost always be refused too (on the ALE at ``alpha = 0.6`` the first step
#: is within 15 % of the whole correction). Not in a march without the arclength phase,
#: whose reach the refusals set: at ``alpha = 0.8`` with flow one such step converged within
#: the bound, and without it natural Newton stopped at 0.335 instead of 0.382.
JUMP_MARGIN = 1.5


def march(problem, targets, start, options: MarchOptions = MarchOptions(), monitor=None,
          progress=None) -> ContinuationResult:
    """March in ``eps`` from the converged state ``start = (eps, y)`` past every target.

    The path does not depend on the targets: natural-parameter steps from the start, secant
    predictor (the first from :meth:`Problem.first_guess`), the step grown by ``grow`` when
    the solve needs at most ``easy`` iterations and one factorisation (and the attempt before
    it did not fail), halved on a failure or when the converged
    state lies further than ``max_correction`` times the predictor's step from the
    prediction (a sharply curved branch, where a large step could land on another branch),
    or when the sign of ``det J`` (:attr:`NewtonResult.det_sign`) differs from the last
    state's (the step crossed a fold or a branch point). A target passed by a path step is
    solved on its own from the interpolant of the step (through the last three states; a
    side solve that does not change the path) and reported; one whose solve fails is named
    in ``stop_reason``. After ``patience`` failures in a row, or when the step would fall
    below ``step_min``, the march switches to pseudo-arclength
    (:func:`skfsi.continuation.arclength.follow`; Newton only, unless ``options.arclength``
    is ``None``), which follows the branch around its turning points; otherwise it stops
    when the step falls below ``step_min``, and its path steps are plain Newton (no reused
    factors, whose chord steps can converge elsewhere and be refused: how far such a march
    gets is the method's). ``max_iterations`` caps the inner iterations of
    the path steps (the march then stops with ``kind = 'budget'``).

    Parameters
    ----------
    problem
        A :class:`~skfsi.continuation.protocol.Problem`.
    targets
        The ``eps`` at which converged states are reported (increasing after sorting).
    start
        A converged state ``(eps, y)``.
    options
        :class:`~skfsi.continuation.options.MarchOptions`.
    monitor
        A :class:`~skfsi.continuation.monitor.Monitor`: a scalar followed on the primary
        branch (``out.monitored``) and where it first rises through each of its levels
        (``out.crossings``), or ``None``.
    progress
        A callable (e.g. ``print``) given a line per attempt, or ``None``.
    """
    o, solver = options, options.solver
    newton = isinstance(solver, NewtonOptions)
    # without the arclength phase the refusals set the reach: its steps by plain Newton
    stepper = replace(solver, reuse=0.0) if newton and o.arclength is None else solver
    path = Path(problem, targets, start, solver, monitor, progress)
    problem, out, targets = path.problem, path.out, path.targets
    prev, older = start, None
    step = o.step0
    fails = sign = 0                        # sign: of det J on the path (0: not known)
    retry = False                           # the last attempt failed: do not grow
    while not path.done:
        if o.max_iterations is not None and out.iterations >= o.max_iterations:
            out.stop_reason = (f"iteration budget of {o.max_iterations} {solver.name} "
                               f"iterations used at eps = {prev[0]:.5g}")
            out.kind = StopKind.BUDGET
            break
        eps = prev[0] + step
        if older is not None:
            s = (eps - prev[0]) / (prev[0] - older[0])
            guess = prev[1] + s * (prev[1] - older[1])
        else:
            guess = problem.first_guess(prev[1], prev[0], eps)
        bound = (None if older is None else o.max_correction * np.linalg.norm(guess - prev[1]))
        early = newton and bound and o.arclength is not None
        res = stepper.solve(problem, guess, eps, sign=newton, factors=path.factors,
                            **({"max_move": JUMP_MARGIN * bound} if early else {}))
        out.iterations += res.iterations
        if progress is not None:
            note = problem.describe(res.y)
            path.say(f"eps = {eps:.5g}: {res.reason} in {res.iterations} iterations "
                     f"(|R| {res.residuals[0]:.1e} -> {res.residuals[-1]:.1e}, "
                     f"{res.seconds:.2f} s" + (f", {note})" if note else ")"))
        jump = ((bound is not None and np.linalg.norm(res.y - guess) > bound)
                or res.reason == SolveStop.FAR)
        crossed = res.det_sign * sign < 0
        refusal = (FailureKind.SIGN_CHANGE if res.converged and crossed else FailureKind.JUMP
                   if jump else FailureKind.INVERTED
                   if res.reason == SolveStop.INVERTED else FailureKind.SOLVER)
        if (res.converged and crossed) or jump:
            res = NewtonResult(res.y, False, res.iterations, res.residuals,
                               "det J changed sign within the step (a fold or a branch "
                               "point)" if res.converged and crossed else
                               "corrector far from the predictor", res.seconds)
        if res.converged:
            fails, sign = 0, res.det_sign or sign
            points = [q for q in (older, prev, (eps, res.y)) if q is not None]
            path.watch.step(prev[0], eps, res.y, lambda t, p=points: path.solved_at(
                t, lagrange(p, t)))
            path.report(points[-1], res, lambda t, p=points: lagrange(p, t))
            older, prev = prev, (eps, res.y)
            if res.iterations <= o.easy and res.factorizations <= 1 and not retry:
                step = min(step * o.grow, o.step_max)
            retry = False
            out.eps_max_reached = eps
            out.last = ContinuationStep(eps, res.y, res.iterations, res.seconds)
            if not path.done and path.watch.stop():
                break
            continue
        out.failures.append(Failure(eps, refusal, res.reason))
        step /= 2
        fails, retry = fails + 1, True
        switch = o.arclength is not None and newton and older is not None
        if step >= o.step_min and not (switch and fails >= o.patience):
            continue
        out.stop_reason = (f"step below {o.step_min:g} after {solver.name} failure "
                           if step < o.step_min else f"{fails} {solver.name} failures in a row "
                           ) + f"({res.reason}) at eps = {eps:.5g}"
        if switch:
            path.factors.clear()
            follow(path, prev, max(step, 4 * o.step_min), o.arclength)
        break
    else:
        out.stop_reason, out.kind = COMPLETED, StopKind.COMPLETED
    return path.finish()
