"""Pseudo-arclength continuation: the branch followed round its turning points, folds
located where ``deps/ds`` vanishes, simple branch points passed on the branch followed."""

from __future__ import annotations

import time

import numpy as np

from skfsi.continuation.bordered import chord_solve, corrector, unit_tangent
from skfsi.continuation.nonlinear import NewtonOptions, NewtonResult, SolveStop
from skfsi.continuation.options import ArclengthOptions
from skfsi.continuation.path import Path, hermite
from skfsi.continuation.records import (
    COMPLETED,
    BranchPoint,
    ContinuationResult,
    ContinuationStep,
    Failure,
    FailureKind,
    StopKind,
    TurningPoint,
)
from skfsi.linalg import factorize

__all__ = ["BRANCH_COSINE", "BRANCH_DS", "FOLD_EPS", "FOLD_SOLVES", "FOLD_TOL", "arclength_march",
           "follow", "locate_fold"]

#: Smallest cosine, in the arclength norm, between the unit tangents at the two ends of a
#: step across which ``det J`` changed sign and ``deps/ds`` did not, for the step to pass a
#: branch point on the branch it follows (about 18 degrees); a larger turn refuses it.
BRANCH_COSINE = 0.95
#: Longest step that may pass a branch point: a longer one across which ``det J`` changed
#: sign without a fold is refused and halved. On a branch of a problem without symmetry
#: ``det J`` changes sign only at folds; a long step that sees a sign change without one has
#: jumped across a sharp fold onto a nearby branch (docs/compressible.md shows one).
BRANCH_DS = 1e-3

#: Relative size of ``deps/ds`` (against its value at the step's start) at which
#: :func:`locate_fold` stops, and its largest number of corrector solves: the fold's ``eps``
#: is then off by about ``(tol t_eps)^2 / (2 |d2eps/ds2|)`` (1e-9 at the sharp ALE folds).
#: It stops too where that estimate, ``g^2 / (2 |dg/ds|)`` at ``g = deps/ds`` (``dg/ds`` by
#: the secant of its last two solves), is below ``FOLD_EPS``.
FOLD_TOL, FOLD_SOLVES, FOLD_EPS = 1e-4, 6, 1e-9


def locate_fold(problem, start, tangent, zeta, ds, slope, end, tol, max_iter):
    """The turning point inside an arclength step from ``start`` (``s = 0``, ``deps/ds = t_eps``) to
    ``end = (eps, y, t)`` (``s = ds``, ``deps/ds = slope``, of the other sign): the root of ``g(s) =
    deps/ds`` by regula falsi (Illinois) on corrector solves from ``start`` along the same tangent,
    to :data:`FOLD_TOL` or :data:`FOLD_EPS`. Located this way the fold does not depend on where the
    march's steps happened to fall (interpolating ``eps`` between the two states does, by about
    ``ds^2``). Each corrector starts on the factors of the previous one, and ``g`` is read on
    factors built at its converged state (``final``: on an earlier iterate's the fold moves by 2e-8
    on the scalar fold of the tests). Returns ``(eps, y, mode, s)`` of the last converged state
    (``mode``: the unit branch tangent's ``y`` part there); if a solve fails, the better of the two
    ends."""
    ty, te = tangent
    a, ga, b, gb = 0.0, te, ds, slope
    best = (end[0], end[1], end[2][:-1], ds) if abs(slope) < abs(te) else (*start, ty, 0.0)
    side, chord, last = 0, [], (b, gb)
    for _ in range(FOLD_SOLVES):
        s = (a * gb - b * ga) / (gb - ga)
        ok, y, eps, *_, M = corrector(problem, start, tangent, zeta, s, chord, tol, max_iter,
                                      0.5, final=True)
        if not ok:
            break
        try:
            t = M(np.r_[np.zeros(len(y)), 1.0])
        except ValueError:
            break
        chord.append(M)                 # the next solve starts on these factors
        M = None
        best = (eps, y, unit_tangent(t, zeta)[:-1], s)
        g, curvature = t[-1], abs((t[-1] - last[1]) / (s - last[0]))
        if abs(g) <= FOLD_TOL * abs(te) or g * g <= 2 * FOLD_EPS * curvature:
            break
        last = (s, g)
        if np.sign(g) == np.sign(ga):
            a, ga = s, g
            gb = gb / 2 if side < 0 else gb
            side = -1
        else:
            b, gb = s, g
            ga = ga / 2 if side > 0 else ga
            side = 1
    return best


def follow(path: Path, prev, ds0: float, options: ArclengthOptions = ArclengthOptions()):
    """The arclength phase of ``path`` from its converged state ``prev = (eps, y)``.

    Unknowns ``(y, eps)``; each step solves ``R(y, eps) = 0`` together with
    ``zeta t_y . (y - y_k) + t_eps (eps - eps_k) = ds`` by Newton on the bordered matrix
    (:func:`skfsi.continuation.bordered.corrector`), ``(t_y, t_eps)`` the unit tangent in
    the norm ``zeta |y|^2 + eps^2`` with ``zeta = 1 / |dy/deps|^2`` at the start (so that
    ``ds`` is about ``sqrt(2) deps`` there). The next tangent solves the bordered system
    with the right-hand side ``(0, 1)``, which keeps the orientation, on the factors of the
    corrector's last Newton iteration (one update before the converged state): a step costs
    one factorisation fewer. The first corrector iteration of the next step is a chord step
    on those factors (:meth:`~skfsi.linalg.BorderedSolve.rebordered`). A corrector whose
    contraction exceeds ``options.contraction`` in an iteration is abandoned, and ``ds`` is
    halved, and not grown on the next step. A sign change of ``t_eps`` is a turning point
    (:class:`~skfsi.continuation.records.TurningPoint`, located by :func:`locate_fold`,
    with whether ``det J`` changed sign too). A sign change of ``det J`` without one is a
    branch point crossed: passed (:class:`~skfsi.continuation.records.BranchPoint`) if the
    step is no longer than :data:`BRANCH_DS` and the unit tangent turned by less than
    :data:`BRANCH_COSINE` allows over it, else the step is refused and halved, and the
    march stops (``kind = 'branch point'``) if that persists to ``ds_min``.

    Targets beyond every ``eps`` reported so far are reported when a forward step passes
    them (with the number of folds passed), each solved on the step's factors (level
    crossings too), so that no second factorisation is built while those are kept for the
    next step. Stops at the last target, after ``max_folds`` folds or ``max_steps`` steps,
    when the branch has turned back and fallen ``max_back`` (relative) below that fold
    without turning forward again, or when a step fails at ``ds_min``; ``stop_reason`` says
    which.
    """
    problem, out, o = path.problem, path.out, options
    tol, max_iter, contraction = o.tol, o.max_iter, o.contraction
    eps_k, y_k = prev
    lu = factorize(problem.jacobian(y_k, eps_k), symmetric=True)
    ty, sign_k = -lu(problem.eps_derivative(y_k, eps_k)), lu.det_sign()
    lu = M = None                               # factors live only while they are used
    zeta = 1.0 / max(float(ty @ ty), 1e-30)
    unit = unit_tangent(np.r_[ty, 1.0], zeta)
    ty, te = unit[:-1], unit[-1]
    ds = min(ds0, o.ds_max)
    base = out.stop_reason
    chord, retry = [], False
    for _ in range(o.max_steps):
        t0 = time.perf_counter()
        converged, y, eps, it, norms, inverted, built, M = corrector(
            problem, (eps_k, y_k), (ty, te), zeta, ds, chord, tol, max_iter, contraction,
            o.reuse)
        chord.clear()
        if path.progress is not None:
            note = problem.describe(y)
            path.say(f"arclength ds = {ds:.2e}: eps = {eps:.5g}, "
                     f"{'converged' if converged else 'failed'} in {it} iterations "
                     f"(|R| {' '.join(f'{n:.1e}' for n in norms)}"
                     + (f", {note})" if note else ")"))
        crossed = False
        if converged:
            try:
                t_new = M(np.r_[np.zeros(len(y)), 1.0])
                slope = t_new[-1]             # deps/ds along the step's own ds (row: t_k)
                sign = M.lu.det_sign()
                crossed = sign != sign_k and np.sign(t_new[-1]) == np.sign(te)
                if crossed:
                    unit = unit_tangent(t_new, zeta)
                    cosine = float(zeta * (unit[:-1] @ ty) + unit[-1] * te)
                    if cosine >= BRANCH_COSINE and ds <= BRANCH_DS:
                        out.branch_points.append(BranchPoint(eps_k, eps, cosine))
                        crossed = False
                        path.say(f"  passed a branch point between eps = {eps_k:.6g} "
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
            if ds < o.ds_min:
                out.stop_reason = f"{base}; " + (
                    f"det J changes sign without a fold after eps = {eps_k:.5g} at every step "
                    f"down to {o.ds_min:g}: a branch point, beyond which the branch from "
                    f"eps = 0 is not known" if crossed else
                    f"arclength step below {o.ds_min:g} at eps = {eps_k:.5g}"
                ) + f" ({len(out.folds)} folds passed)"
                if not crossed and te > 0 and eps_k >= out.eps_max_reached:
                    out.eps_unreached = eps_k + 2 * ds * te
                    out.stop_reason += (
                        f"; the branch's end lies between eps = {eps_k:.6g}, the furthest "
                        f"converged state, and {out.eps_unreached:.6g}, where the shortest "
                        f"step from it failed: the reach is resolved to "
                        f"{out.eps_unreached - eps_k:.1e}")
                out.kind = StopKind.BRANCH_POINT if crossed else ""
                return
            continue
        chord.append(M)
        M = None
        path.say(f"  sign det J = {sign:+d}, deps/ds = {t_new[-1]:+.3e}")
        t_new = unit_tangent(t_new, zeta)
        primary = not out.folds           # this step starts on the primary branch
        watched = (eps, y, ds)             # ... which it follows to its end or to the fold
        if np.sign(t_new[-1]) != np.sign(te):
            chord.clear()                        # its factors go before the fold's solves
            e_f, y_f, m_f, s_f = locate_fold(problem, (eps_k, y_k), (ty, te), zeta, ds,
                                             slope, (eps, y, t_new), tol, max_iter)
            out.folds.append(TurningPoint(e_f, y_f, m_f, bool(sign != sign_k),
                                          int(np.sign(t_new[-1]))))
            watched = (e_f, y_f, s_f)
            path.say(f"  fold at eps = {e_f:.7g}")
        if primary:
            samples = []                # the factors of the last sample's corrector

            # the step as a cubic in its own arclength s: the end's tangent scaled so that
            # the constraint of the step grows at rate one along it too
            ends = ((0.0, np.r_[y_k, eps_k], np.r_[ty, te]),
                    (ds, np.r_[y, eps], t_new / (zeta * (ty @ t_new[:-1]) + te * t_new[-1])))

            def along(s, start=(eps_k, y_k), tangent=(ty, te), samples=samples, ends=ends):
                ok, z = False, hermite(*ends, s)
                if chord:
                    ok, y_s, e_s, *_ = chord_solve(
                        problem, z[:-1], z[-1], chord[0], zeta * tangent[0], tangent[1],
                        zeta * (tangent[0] @ start[1]) + tangent[1] * start[0] + s, tol)
                if not ok:             # the step's factors go before the corrector's
                    chord.clear()
                    ok, y_s, e_s, *_, M_s = corrector(
                        problem, start, tangent, zeta, s, samples, tol, max_iter,
                        contraction, o.reuse, side=True, guess=(z[:-1], z[-1]))
                    if ok and M_s is not None:     # the next sample starts on them
                        samples.append(M_s)
                    M_s = None
                return (e_s, y_s) if ok else None

            path.watch.step(eps_k, watched[0], watched[1], along, params=(0.0, watched[2]))
            if not chord and samples:  # the next step starts on the last sample's factors
                chord.append(samples.pop())
            samples.clear()
        if eps > out.eps_max_reached:
            if t_new[-1] > 0 and te > 0:        # not across a fold: interpolation holds
                res = NewtonResult(y, True, it, [], SolveStop.CONVERGED,
                                   time.perf_counter() - t0)
                ends = ((eps_k, y_k, ty / te), (eps, y, t_new[:-1] / t_new[-1]))
                path.report((eps, y), res, lambda t, e=ends: hermite(*e, t),
                            len(out.folds), chord)
            out.eps_max_reached = eps
            out.last = ContinuationStep(eps, y, it, time.perf_counter() - t0,
                                        len(out.folds),
                                        t_new[:-1] / t_new[-1] if t_new[-1] else None)
        eps_k, y_k, ty, te, sign_k = eps, y, t_new[:-1], t_new[-1], sign
        if path.done:
            out.stop_reason, out.kind = COMPLETED, StopKind.COMPLETED
            return
        if path.watch.stop():
            out.stop_reason = f"{base}; {out.stop_reason}"
            return
        back = [tp.eps for tp in out.folds if tp.direction < 0]
        if back and out.folds[-1].direction < 0 and eps < (1 - o.max_back) * back[-1]:
            out.stop_reason = (f"{base}; the branch turned back at eps = {back[-1]:.5g} and "
                               f"did not turn forward again down to eps = {eps:.5g}")
            return
        if len(out.folds) >= o.max_folds:
            out.stop_reason = f"{base}; stopped after {len(out.folds)} folds at eps = {eps:.5g}"
            return
        if it <= o.easy and built <= 1 and not retry:
            ds = min(ds * o.grow, o.ds_max)
        retry = False
    out.stop_reason = (f"{base}; {o.max_steps} arclength steps used ({len(out.folds)} folds, "
                       f"at eps = {eps_k:.5g})")


def arclength_march(problem, targets, start, options: ArclengthOptions = ArclengthOptions(),
                    ds0: float = 0.02, monitor=None, progress=None) -> ContinuationResult:
    """Pseudo-arclength continuation alone (:func:`follow`) from the converged state
    ``start = (eps, y)`` past every target.

    Parameters
    ----------
    problem
        A :class:`~skfsi.continuation.protocol.Problem`.
    targets
        The ``eps`` at which states are reported.
    start
        A converged state ``(eps, y)``.
    options
        :class:`~skfsi.continuation.options.ArclengthOptions`.
    ds0
        The first step.
    monitor
        A :class:`~skfsi.continuation.monitor.Monitor`, or ``None``.
    progress
        A callable given a line per step, or ``None``.
    """
    path = Path(problem, targets, start, NewtonOptions(options.tol, options.max_iter),
                monitor, progress)
    follow(path, start, ds0, options)
    return path.finish()
