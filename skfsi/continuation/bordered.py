"""Solves of the bordered system of pseudo-arclength continuation: ``R(y, eps) = 0`` with one
linear constraint ``c . y + d eps = value``, by damped Newton (the corrector) or on another
state's factors (a chord solve, which builds none)."""

from __future__ import annotations

import numpy as np

from skfsi.continuation.nonlinear import CHORD_ITER, chord_hopeless
from skfsi.linalg import BorderedSolve

__all__ = ["REUSE", "bordered_factors", "chord_solve", "corrector", "damped", "unit_tangent"]

#: Contraction below which :func:`corrector` takes its next step on the factors it has
#: rather than on new ones (:attr:`skfsi.continuation.NewtonOptions.reuse` the same for
#: Newton). A chord step costs a residual and two triangular solves, about a fortieth of a
#: factorisation of the ALE at ``h = 0.08`` and less on finer meshes, so that steps which
#: gain one binary digit each still pay; Newton's own rate at a singular point, the
#: contraction at which fresh factors abandon the corrector, is the same 1/2.
REUSE = 0.5


def unit_tangent(t: np.ndarray, zeta: float) -> np.ndarray:
    """``t = (t_y, t_eps)`` scaled to unit length in the arclength norm
    ``zeta |t_y|^2 + t_eps^2``."""
    return t / np.sqrt(zeta * (t[:-1] @ t[:-1]) + t[-1] ** 2)


def bordered_factors(problem, y, eps, ty, te, zeta, R=None) -> BorderedSolve:
    """The factorised matrix ``[[J, dR/deps], [zeta t_y^T, t_eps]]`` of the arclength
    Newton step at ``(y, eps)`` (``R``: the residual there, if known)."""
    return BorderedSolve(problem.jacobian(y, eps), problem.eps_derivative(y, eps, R),
                         zeta * ty, te)


def damped(problem, y, eps, dz, constraint, merit):
    """The update ``dz`` of ``(y, eps)`` halved, up to six times, until the state stays
    admissible and the merit ``|(R, N)|`` (``N = constraint(y, eps)``) falls below
    ``merit``. Returns ``((y, eps, R, N, merit) there, False)``, or ``(None, inverted)`` if
    no halving did (``inverted``: none was admissible)."""
    inverted = True
    for _ in range(7):
        y_t, eps_t = y + dz[:-1], eps + dz[-1]
        if problem.admissible(y_t):
            inverted = False
            R_t = problem.residual(y_t, eps_t)
            N_t = constraint(y_t, eps_t)
            m_t = float(np.hypot(problem.norm(R_t), N_t))
            if m_t < merit:
                return (y_t, eps_t, R_t, N_t, m_t), False
        dz = dz / 2
    return None, inverted


def corrector(problem, start, tangent, zeta, ds, chord, tol, max_iter, contraction,
              reuse=REUSE, final=False, side=False, guess=None):
    """Newton on ``R(y, eps) = 0``, ``zeta t_y . (y - y_k) + t_eps (eps - eps_k) = ds`` from
    the predictor ``start + ds t``, its factors reused while they contract.

    ``chord``: a list that may hold the factors of an earlier state for the first step (they
    are taken out of it, so that they go when replaced). Each step is damped so that the
    merit ``|(R, N)|`` falls. After a step, the next one is solved on the same factors: its
    length against the step's, ``theta`` (Deuflhard's contraction, affine invariant), decides.
    On factors built at the step's own iterate (a Newton step) ``theta > contraction``
    abandons the corrector (Newton's rate at a singular point is 1/2); otherwise the next
    step is taken on those factors while ``theta <= reuse`` (a chord step), and on factors
    built at its own iterate when not, or when a chord step's damping fails. A chord step's
    solve is unchecked (``raw``: no refinement, no costlier pivoting on a matrix that is
    not the iterate's), its contraction the check.
    Returns ``(converged, y, eps, iterations, merits, inverted, built, factors)``
    (``inverted``: the last iteration failed only by leaving the admissible states;
    ``built``: the factorisations made; ``factors``: ``None``
    unless converged, else the :func:`bordered_factors` matrix built last, at an iterate
    before the returned one, or, if none was (the steps on the given factors converged) or
    ``final`` asks for it, at the returned state; ``side``, a side solve that needs no
    tangent: the factors it used last, built or given, none built for it)."""
    (eps_k, y_k), (ty, te) = start, tangent
    y, eps = (y_k + ds * ty, eps_k + ds * te) if guess is None else guess

    def constraint(y, eps):
        return zeta * (ty @ (y - y_k)) + te * (eps - eps_k) - ds

    R, N = problem.residual(y, eps), constraint(y, eps)
    converged, it, norms, inverted, last, built = False, 0, [], False, None, 0
    M = chord.pop().rebordered(zeta * ty, te) if chord else None
    chord.clear()
    fresh, dz = False, None             # fresh: M built at this iterate; dz: the step on M
    while True:
        norms.append(float(np.hypot(problem.norm(R), N)))
        if problem.norm(R) <= tol and abs(N) <= tol:
            converged = True
            break
        if it == max_iter or not np.all(np.isfinite(R)):
            break
        rhs = -np.concatenate([R, [N]])
        if dz is None and M is not None:
            dz = M.raw(rhs)               # a chord step: its contraction judges it
        if M is None:
            try:
                last = None               # the previous factors go before the next are built
                M = last = bordered_factors(problem, y, eps, ty, te, zeta, R)
                built += 1
                fresh, dz = True, M(rhs)
            except ValueError:
                last = None
                break
        it += 1
        full = np.linalg.norm(dz)
        accepted, inverted = damped(problem, y, eps, dz, constraint, norms[-1])
        dz = None
        if accepted is None:
            if fresh:
                break
            M = None                      # a chord step failed: a Newton step from here
            continue
        y, eps, R, N, merit = accepted
        if merit > tol and M is not None:
            try:                          # checked where it judges a Newton step
                following = (M if fresh else M.raw)(-np.concatenate([R, [N]]))
            except ValueError:
                following = None
            theta = np.inf if following is None else np.linalg.norm(following) / full
            if fresh and theta > contraction:
                norms.append(merit)
                break
            if theta <= reuse:
                dz = following
            else:
                M = None
        fresh = False
    in_use, M = M, None
    if not converged or final:
        last = None
    if converged and side:
        return converged, y, eps, it, norms, inverted, built, last or in_use
    in_use = None
    if converged and last is None:
        try:
            last = bordered_factors(problem, y, eps, ty, te, zeta, R)
            built += 1
        except ValueError:
            converged = False
    return converged, y, eps, it, norms, inverted, built, last


def chord_solve(problem, y, eps, M, c, d, value, tol):
    """Simplified Newton on ``R(y, eps) = 0``, ``c . y + d eps = value`` from ``(y, eps)``, every
    iteration on the factors of :class:`~skfsi.linalg.BorderedSolve` ``M`` (a nearby state's,
    rebordered with ``(c, d)``; unchecked solves) and none built, so that a side solve of the march
    (a target, a level crossing) costs no factorisation and leaves the march's own factors, and with
    them its path, as they were. ``c = 0``, ``d = 1``: the solve at fixed ``eps = value``. Damped as
    the corrector is (:func:`damped`); abandoned when
    :func:`~skfsi.continuation.nonlinear.chord_hopeless` says so. Returns ``(converged, y, eps,
    iterations, merits)``."""
    B = M.rebordered(c, d)

    def constraint(y, eps):
        return c @ y + d * eps - value

    R, N = problem.residual(y, eps), constraint(y, eps)
    merits = [float(np.hypot(problem.norm(R), N))]
    for it in range(CHORD_ITER + 1):
        if problem.norm(R) <= tol and abs(N) <= tol:
            return True, y, eps, it, merits
        if not np.isfinite(merits[-1]) or chord_hopeless(merits, tol):
            break
        accepted, _ = damped(problem, y, eps, B.raw(-np.concatenate([R, [N]])),
                             constraint, merits[-1])
        if accepted is None:
            break
        y, eps, R, N, merit = accepted
        merits.append(merit)
    return False, y, eps, it, merits
