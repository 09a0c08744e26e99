"""The arclength continuation of :mod:`skfsi.continuation.engine` on a system whose fold
is known."""

import weakref

import numpy as np
import pytest
import scipy.sparse as sp

from skfsi.continuation import engine as solvers
from skfsi.continuation.engine import ContinuationResult, arclength_march


class _Parabola:
    """``R(y, eps) = (y_0^2 + eps - 1, y_1 - y_0)``: the branch ``eps = 1 - y_0^2`` turns
    back at ``eps = 1``, ``y = 0`` (affine in ``eps``, as :func:`solvers._dR_deps` needs)."""

    def reduced_residual(self, y, eps, f):
        return np.array([y[0] ** 2 + eps - 1, y[1] - y[0]])

    def reduced_jacobian(self, y, eps):
        return sp.csc_matrix([[2 * y[0], 0.0], [-1.0, 1.0]])


@pytest.mark.parametrize("ds0", [0.013, 0.02])
def test_the_fold_is_located_where_deps_ds_vanishes_whatever_the_step(monkeypatch, ds0):
    """Independent route (a closed form): the fold is the root of ``deps/ds`` between the two
    states that bracket it, not an interpolation between them: at ``eps = 1`` and ``y = 0`` to
    1e-9 for two first steps that put the states either side of it at different places (linear
    interpolation of ``eps`` between those states is off by about ``ds^2``)."""
    monkeypatch.setattr(solvers, "min_jacobian", lambda system, y: 1.0)
    monkeypatch.setattr(solvers, "valid_map", lambda system, y: True)
    start = (1 - 0.3 ** 2, np.array([0.3, 0.3]))
    out = ContinuationResult()
    arclength_march(_Parabola(), 0.0, [2.0], 0, start, out, lambda k, *a, **kw: k, ds0=ds0)
    assert "turned back at eps = 1" in out.stop_reason
    fold = out.folds[0]
    assert fold.direction == -1 and fold.det_sign_changed
    assert fold.eps == pytest.approx(1.0, abs=1e-9)
    assert np.abs(fold.y).max() < 1e-4
    assert abs(fold.mode[0]) == pytest.approx(abs(fold.mode[1]))


def _track_factorisations(monkeypatch):
    """Watch :func:`solvers._bordered`: returns ``(alive, most)``, weak references to the
    factors of every bordered matrix built (shared by its rebordered copies) and, in
    ``most[0]``, the largest number of factorisations alive at once when one is built."""
    alive, most = [], [0]
    bordered = solvers._bordered

    def tracked(*args):
        most[0] = max(most[0], sum(r() is not None for r in alive) + 1)
        M = bordered(*args)
        alive.append(weakref.ref(M.lu))
        return M

    monkeypatch.setattr(solvers, "_bordered", tracked)
    return alive, most


def test_no_two_factorisations_are_alive_while_a_fold_is_located(monkeypatch):
    """Consistency check of the factors' lifetime: whenever a bordered matrix is
    factorised along a march that locates a fold, no other factors are alive: those of
    the fold's previous regula falsi solve were kept beside the next solve's (on the ALE
    Jacobian at h = 0.04, 100-200 MB)."""
    monkeypatch.setattr(solvers, "min_jacobian", lambda system, y: 1.0)
    monkeypatch.setattr(solvers, "valid_map", lambda system, y: True)
    alive, most = _track_factorisations(monkeypatch)
    out = ContinuationResult()
    arclength_march(_Parabola(), 0.0, [2.0], 0, (1 - 0.3 ** 2, np.array([0.3, 0.3])), out,
                    lambda k, *a, **kw: k, ds0=0.02)
    assert out.folds and out.folds[0].eps == pytest.approx(1.0, abs=1e-9)
    assert len(alive) > 5 and most[0] == 1


def test_a_corrector_that_converges_on_its_predictor_still_gives_the_tangent(monkeypatch):
    """Consistency check: with a tolerance the predictor meets (1e-3 against its error of about
    ``ds^2``) no corrector iteration builds factors; the tangent and the fold's solves then
    factorise the converged state itself (the map once stopped on a fold solve that had none)."""
    monkeypatch.setattr(solvers, "min_jacobian", lambda system, y: 1.0)
    monkeypatch.setattr(solvers, "valid_map", lambda system, y: True)
    start = (1 - 0.3 ** 2, np.array([0.3, 0.3]))
    out = ContinuationResult()
    arclength_march(_Parabola(), 0.0, [2.0], 0, start, out, lambda k, *a, **kw: k,
                    ds0=0.005, tol=1e-3)
    assert "turned back at eps = 1" in out.stop_reason
    assert out.folds[0].eps == pytest.approx(1.0, abs=1e-3)


class _Pitchfork:
    """``R(y, eps) = (y_0 (eps - 1) - y_0^3, y_1 + y_1^3 - eps)``: on the branch ``y_0 = 0``
    from ``eps = 0`` (``y_1`` curved, so that the correctors iterate), ``det J`` changes sign
    with ``eps - 1`` without a fold (a pitchfork: ``y_0 = +-sqrt(eps - 1)`` leave it)."""

    def reduced_residual(self, y, eps, f):
        return np.array([y[0] * (eps - 1) - y[0] ** 3, y[1] + y[1] ** 3 - eps])

    def reduced_jacobian(self, y, eps):
        return sp.csc_matrix([[eps - 1 - 3 * y[0] ** 2, 0.0], [0.0, 1 + 3 * y[1] ** 2]])


def test_the_pitchfork_is_passed_on_the_branch_the_march_follows(monkeypatch):
    """Independent route (the closed form): across ``eps = 1`` ``det J`` changes sign and
    ``deps/ds`` does not, the tangent hardly turns, and the march passes the branch point
    (its bracket recorded) and stays on ``y_0 = 0``: every state it reports beyond it solves
    ``y_1 + y_1^3 = eps`` with ``y_0 = 0``, none is on the branches ``y_0 = +-sqrt(eps - 1)``
    that leave there."""
    monkeypatch.setattr(solvers, "min_jacobian", lambda system, y: 1.0)
    monkeypatch.setattr(solvers, "valid_map", lambda system, y: True)
    reported = []

    def report(k, b, res, guess, folds_before=0, factors=None):
        reported.append(b)
        return k + (b[0] >= 1.5 - 1e-12)

    out = ContinuationResult()
    arclength_march(_Pitchfork(), 0.0, [1.5], 0, (0.5, np.array([0.0, 0.4238537990])), out,
                    report, ds0=0.1)
    assert out.kind == solvers.StopKind.COMPLETED and out.completed and not out.folds
    (bp,) = out.branch_points
    assert bp.eps_before < 1 < bp.eps_after and bp.tangent_cosine >= solvers.BRANCH_COSINE
    assert bp.eps_after - bp.eps_before <= solvers.BRANCH_DS   # passed by a short step only
    assert sum(fl.kind == solvers.FailureKind.SIGN_CHANGE for fl in out.failures) >= 3
    beyond = [(e, y) for e, y in reported if e > 1]
    assert len(beyond) >= 3 and max(e for e, _ in beyond) >= 1.5 - 1e-9
    for e, y in beyond:
        assert abs(y[0]) < 1e-9 and abs(y[1] + y[1] ** 3 - e) < 1e-8


def test_a_branch_point_stops_the_march_and_a_refused_step_frees_its_factors(monkeypatch):
    """Consistency check: where the tangent turns too much over a step across a branch point
    (here: any turn, :data:`~skfsi.continuation.engine.BRANCH_COSINE` above 1) every arclength
    step across ``eps = 1`` is refused (``det J`` changes sign, ``deps/ds`` does not) down to
    the smallest step, and the march stops there with ``kind = 'branch point'``, its last
    state on the branch from ``eps = 0`` and before the branch point. A refused step's
    factors go before the next step's are built: when a bordered matrix is factorised, no
    other factors are alive (a chord step uses its factors without building any)."""
    monkeypatch.setattr(solvers, "BRANCH_COSINE", 1.5)
    monkeypatch.setattr(solvers, "min_jacobian", lambda system, y: 1.0)
    monkeypatch.setattr(solvers, "valid_map", lambda system, y: True)
    alive, most = _track_factorisations(monkeypatch)
    out = ContinuationResult()
    y1 = 0.4238537990                                  # y1 + y1^3 = 0.5
    arclength_march(_Pitchfork(), 0.0, [2.0], 0, (0.5, np.array([0.0, y1])), out,
                    lambda k, *a, **kw: k, ds0=0.1)
    assert out.kind == solvers.StopKind.BRANCH_POINT and not out.folds
    assert "det J changes sign without a fold" in out.stop_reason
    assert 1 - 1e-3 < out.eps_max_reached < 1
    y0, y1 = out.last.y
    assert abs(y0) < 1e-9 and abs(y1 + y1 ** 3 - out.last.eps) < 1e-9
    assert sum(fl.kind == solvers.FailureKind.SIGN_CHANGE for fl in out.failures) >= 5
    assert most[0] == 1


def test_the_natural_march_refuses_a_step_across_the_branch_point(monkeypatch):
    """Independent route (a closed form): natural-parameter steps across the pitchfork converge
    on the branch ``y_0 = 0`` on both sides; each is refused because ``det J`` changed sign
    within it, the step shrinks, and the march hands over to arclength, which passes the
    branch point on its branch (checked against the closed form at the target) and records it."""
    monkeypatch.setattr(solvers, "min_jacobian", lambda system, y: 1.0)
    monkeypatch.setattr(solvers, "valid_map", lambda system, y: True)
    monkeypatch.setattr(solvers, "_scaled_displacement", lambda system, y, factor: y)
    out = solvers.continuation(_Pitchfork(), 0.0, [2.0], np.array([0.0, 0.4238537990]), 0.5,
                               step0=0.2)
    refused = [fl.eps for fl in out.failures if fl.kind == solvers.FailureKind.SIGN_CHANGE]
    assert refused and min(refused) > 1
    assert out.kind == "completed" and len(out.branch_points) == 1
    (step,) = out.steps
    assert step.eps == 2.0 and abs(step.y[0]) < 1e-9
    assert abs(step.y[1] + step.y[1] ** 3 - 2.0) < 1e-9


@pytest.mark.parametrize("step0", [0.02, 0.03])
def test_a_monitored_level_is_located_on_the_path_whatever_the_steps(monkeypatch, step0):
    """Independent route: on the parabola's branch ``y_0 = sqrt(1 - eps)`` the monitor
    ``1 - y_0`` reaches 0.5, 0.9 and 0.995 at ``eps = 1 - (1 - level)^2`` = 0.75, 0.99 and
    0.999975 (the last two in the arclength phase, the last next to the fold), to 1e-6
    whatever the first step. Past the fold (``y_0 < 0``) it exceeds 1, but only the primary
    branch is followed: the level 1.1 is not reported."""
    monkeypatch.setattr(solvers, "min_jacobian", lambda system, y: 1.0)
    monkeypatch.setattr(solvers, "valid_map", lambda system, y: True)
    monkeypatch.setattr(solvers, "_scaled_displacement", lambda system, y, factor: y)
    levels = {"half": 0.5, "most": 0.9, "near": 0.995, "beyond": 1.1}
    y0 = np.sqrt(0.5)
    out = solvers.continuation(_Parabola(), 0.0, [2.0], np.array([y0, y0]), 0.5,
                               step0=step0, monitor=lambda y: 1 - y[0], levels=levels)
    assert out.folds and out.folds[0].eps == pytest.approx(1.0, abs=1e-8)
    assert out.stop_reason.count("turned back") == 1
    assert set(out.crossings) == {"half", "most", "near"}
    for name, eps in out.crossings.items():
        assert eps == pytest.approx(1 - (1 - levels[name]) ** 2, abs=1e-6)
    eps = [e for e, _ in out.monitored]
    assert eps == sorted(eps) and eps[-1] == out.folds[0].eps


def _wavy(y):
    """A monitor that rises along the parabola's branch with a wave on it (``eps = 1 -
    y_0^2`` there): it first reaches 0.8 on a crest, 0.005 below its top, then falls back."""
    eps = 1 - y[0] ** 2
    return eps + 0.08 * np.sin(2 * np.pi * eps / 0.1)


@pytest.mark.parametrize("step0", [0.01, 0.03, 0.06])
def test_a_level_a_wavy_monitor_reaches_first_is_found_whatever_the_steps(monkeypatch, step0):
    """Independent route: the first root of ``_wavy - 0.8`` along the branch, bracketed on
    a grid of 1e-5 in ``eps`` and refined by ``brentq``, is where the march locates the
    crossing, to 1e-6, whatever the first step (the path is sampled where a level is within
    reach of a step, :func:`solvers._sampled`); compared at the steps' ends only, every one
    of these first steps misses the crest and reports the crossing at 0.8."""
    from scipy.optimize import brentq

    monkeypatch.setattr(solvers, "min_jacobian", lambda system, y: 1.0)
    monkeypatch.setattr(solvers, "valid_map", lambda system, y: True)
    monkeypatch.setattr(solvers, "_scaled_displacement", lambda system, y, factor: y)

    def g(e):
        return _wavy(np.array([np.sqrt(1 - e)])) - 0.8

    grid = np.arange(0.5, 0.99, 1e-5)
    k = int(np.argmax(np.array([g(e) for e in grid]) >= 0))
    first = brentq(g, grid[k - 1], grid[k], xtol=1e-12)
    y0 = np.sqrt(0.5)

    def crossing():
        out = solvers.continuation(_Parabola(), 0.0, [0.98], np.array([y0, y0]), 0.5,
                                   step0=step0, monitor=_wavy, levels={"level": 0.8})
        eps = [e for e, _ in out.monitored]
        assert eps == sorted(eps)       # the sampled states are in the monitor's record
        return out.crossings["level"]

    assert first == pytest.approx(0.7217, abs=1e-4)
    assert crossing() == pytest.approx(first, abs=1e-6)
    monkeypatch.setattr(solvers, "_sampled", lambda solve_at, monitor, *ends: ends[:2])
    assert crossing() == pytest.approx(0.8, abs=1e-6)


def test_a_side_solve_on_a_nearby_states_factors_is_newtons_and_leaves_them_alone():
    """Consistency check of :func:`solvers._chord_solve` against :func:`solvers.newton` on
    the ALE system (alpha = 0.6, h = 0.2): from the state at eps = 0.1 and the factors there,
    the state at eps = 0.12 agrees with Newton's to 1e-9, and the factors are the same
    object at the same stage afterwards (the march that lent them goes on as before)."""
    from skfsi.fsi.system import ale_system
    from skfsi.mesh.tube import build_mesh
    from skfsi.params import MeshParams

    S = ale_system(build_mesh(MeshParams(0.6, h=0.2)), penalty=0.5)
    y0 = np.zeros(S.T.shape[1])
    start = solvers.newton(S, y0, 0.1, 0.0)
    target = solvers.newton(S, start.y, 0.12, 0.0)
    assert start.converged and target.converged
    M = solvers._bordered(S, start.y, 0.1, 0.0, np.zeros(len(y0)), 1.0, 1.0)
    lu, stage = M.lu.lu, M.lu.stage
    ok, y, eps, it, merits = solvers._chord_solve(S, 0.0, start.y, 0.12, M, np.zeros(len(y0)),
                                                  1.0, 0.12, 1e-10)
    assert ok and eps == 0.12 and 2 < it < solvers.CHORD_ITER
    assert np.abs(y - target.y).max() < 1e-9 * np.abs(target.y).max()
    assert M.lu.lu is lu and M.lu.stage == stage


def test_a_side_solve_on_factors_too_far_away_gives_up(monkeypatch):
    """Consistency check: on the parabola, factors at ``y_0 = 0.05`` (near the fold) for a solve
    at ``eps = 0.5`` (``y_0 = 0.71``): the simplified Newton steps overshoot and the merit
    does not fall by :data:`solvers.CHORD_RATE`; the solve says so instead of returning a
    state."""
    monkeypatch.setattr(solvers, "valid_map", lambda system, y: True)
    P = _Parabola()
    y_near = np.array([0.05, 0.05])
    M = solvers._bordered(P, y_near, 1 - 0.05**2, 0.0, np.zeros(2), 1.0, 1.0)
    ok, *_ = solvers._chord_solve(P, 0.0, np.array([0.6, 0.6]), 0.5, M, np.zeros(2), 1.0,
                                  0.5, 1e-10)
    assert not ok


def test_a_branch_point_is_not_passed_by_any_step_when_the_cap_is_below_the_smallest(
        monkeypatch):
    """Consistency check: with :data:`~skfsi.continuation.engine.BRANCH_DS` below the smallest step
    the
    pitchfork that the march passes otherwise is refused at every step down to ``ds_min``: the
    march stops before it with ``kind = 'branch point'`` (the cap, not the tangent's turn,
    refused it)."""
    monkeypatch.setattr(solvers, "BRANCH_DS", 1e-6)
    monkeypatch.setattr(solvers, "min_jacobian", lambda system, y: 1.0)
    monkeypatch.setattr(solvers, "valid_map", lambda system, y: True)
    out = ContinuationResult()
    arclength_march(_Pitchfork(), 0.0, [1.5], 0, (0.5, np.array([0.0, 0.4238537990])), out,
                    lambda k, *a, **kw: k, ds0=0.1)
    assert out.kind == "branch point" and not out.branch_points
    assert 1 - 1e-3 < out.eps_max_reached < 1
