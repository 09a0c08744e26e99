"""The running state of one march: the problem, its targets, the record being built, and the
report of the targets a path step passes (each solved on its own from an interpolant of the
step, a side solve that does not change the path)."""

from __future__ import annotations

import time

import numpy as np

from skfsi.continuation.bordered import chord_solve
from skfsi.continuation.monitor import Watch
from skfsi.continuation.nonlinear import NewtonResult, SolveStop, chord
from skfsi.continuation.records import ContinuationResult, ContinuationStep, Failure, FailureKind
from skfsi.linalg import factorizations

__all__ = ["Counted", "Path", "hermite", "lagrange"]


def lagrange(points, t):
    """The polynomial through the states ``points = [(eps_i, y_i), ...]`` at ``eps = t``."""
    out = 0.0
    for i, (ei, yi) in enumerate(points):
        w = np.prod([(t - ej) / (ei - ej) for j, (ej, _) in enumerate(points) if j != i])
        out = out + w * yi
    return out


def hermite(a, b, t):
    """The cubic through ``a = (eps_a, y_a, dy/deps)`` and ``b`` (same) at ``eps = t``."""
    (e0, y0, m0), (e1, y1, m1) = a, b
    h, s = e1 - e0, (t - e0) / (e1 - e0)
    return ((1 + 2 * s) * (1 - s) ** 2 * y0 + s * (1 - s) ** 2 * h * m0
            + s**2 * (3 - 2 * s) * y1 - s**2 * (1 - s) * h * m1)


class Counted:
    """``problem`` with its residual and Jacobian evaluations counted (``residuals``,
    ``jacobians``); every other attribute is the problem's."""

    def __init__(self, problem):
        self.inner, self.residuals, self.jacobians = problem, 0, 0

    def residual(self, y, eps):
        self.residuals += 1
        return self.inner.residual(y, eps)

    def jacobian(self, y, eps):
        self.jacobians += 1
        return self.inner.jacobian(y, eps)

    def __getattr__(self, name):
        return getattr(self.inner, name)


class Path:
    """One march's state: ``problem``, the sorted ``targets`` and ``k``, the first not yet
    reported, the inner ``solver`` of its side solves, the record ``out``
    (:class:`~skfsi.continuation.records.ContinuationResult`), its monitor's ``watch`` and
    ``progress`` (a callable given a line per attempt, or ``None``), and ``factors``, a list
    holding the factors of the last path step's Jacobian while they may serve its side
    solves (the inner solver's ``factors``)."""

    def __init__(self, problem, targets, start, solver, monitor=None, progress=None):
        self.problem, self.solver, self.progress = Counted(problem), solver, progress
        self.factors, self._factorizations = [], factorizations()
        self.targets = sorted(float(t) for t in targets)
        self.k = 0
        self.out = ContinuationResult()
        self.watch = Watch(monitor, self.out, *start)

    @property
    def done(self) -> bool:
        """Whether every target has been reported."""
        return self.k >= len(self.targets)

    def say(self, line: str) -> None:
        if self.progress is not None:
            self.progress(line)

    def solved_at(self, eps, guess):
        """``(eps, y)`` of a side solve at ``eps`` from ``guess`` (:meth:`side_solve`), or
        ``None`` if it fails."""
        res = self.side_solve(guess, eps)
        return (eps, res.y) if res.converged else None

    def side_solve(self, guess, eps) -> NewtonResult:
        """A solve at ``eps`` from ``guess`` that is not a path step: on the factors of
        :attr:`factors`, if it holds any, by :func:`~skfsi.continuation.nonlinear.chord`
        (none built), else or if that fails by the inner solver (whose last factors it then
        holds)."""
        if self.factors:
            res = chord(self.problem, guess, eps, self.factors[0], self.solver.tol)
            if res.converged:
                return res
        return self.solver.solve(self.problem, guess, eps, factors=self.factors)

    def report(self, b, res, guess, folds_before=0, factors=None) -> None:
        """Report the targets from ``k`` on that the path step ending at ``b = (eps, y)``
        (its solve ``res``) passed, each solved from ``guess(eps)`` (an interpolant of the
        step): on the bordered factors in the list ``factors`` (:func:`chord_solve`; the
        arclength phase's, kept for its next step) if it holds them, else (or if that
        fails) by the inner solver; in the natural phase by :meth:`side_solve`; in the
        arclength phase the list is emptied first (two factorisations alive at once would
        raise the peak memory) and the solve's own factors go when it ends."""
        targets, out = self.targets, self.out
        while self.k < len(targets) and targets[self.k] <= b[0] + 1e-12:
            t = targets[self.k]
            side = None
            if np.isclose(t, b[0], rtol=0, atol=1e-12):
                side = res
            elif factors:
                t0 = time.perf_counter()
                ok, y_t, _, it_t, merits = chord_solve(self.problem, guess(t), t, factors[0],
                                                       np.zeros(len(b[1])), 1.0, t,
                                                       self.solver.tol)
                if ok:
                    side = NewtonResult(y_t, True, it_t, merits, SolveStop.CONVERGED,
                                        time.perf_counter() - t0)
            if side is None and factors is not None:
                factors.clear()
                side = self.solver.solve(self.problem, guess(t), t, factors=[])
            elif side is None:
                side = self.side_solve(guess(t), t)
            if side.converged:
                out.steps.append(ContinuationStep(t, side.y, side.iterations, side.seconds,
                                                  folds_before))
            else:
                out.failures.append(Failure(t, FailureKind.TARGET, f"target: {side.reason}"))
            self.k += 1

    def finish(self) -> ContinuationResult:
        """The record of the finished march: the targets it passed without a converged
        state named, its :class:`~skfsi.continuation.records.StopKind` set, what it cost
        counted."""
        out = self.out
        self.factors.clear()
        out.factorizations = factorizations() - self._factorizations
        out.jacobians, out.residuals = self.problem.jacobians, self.problem.residuals
        solved = {st.eps for st in out.steps}
        out.missed = [fl.eps for fl in out.failures
                      if fl.kind == FailureKind.TARGET and fl.eps not in solved]
        if out.missed:
            passed_all = out.completed
            out.kind = "" if passed_all else out.kind          # a target missed: not completed
            out.stop_reason = ("the path passed every target" if passed_all
                               else out.stop_reason) + (
                "; no converged state at the target(s) eps = "
                + ", ".join(f"{e:.5g}" for e in out.missed) + " that it passed")
        out.classify()
        return out
