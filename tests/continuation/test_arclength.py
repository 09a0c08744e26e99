"""Pseudo-arclength continuation (:mod:`skfsi.continuation.arclength`) on problems whose
folds and branch points are known in closed form."""

import weakref

import numpy as np
import pytest
from toys import PITCHFORK_Y1, Bratu, Parabola, Pitchfork

from skfsi.continuation import (
    ArclengthOptions,
    FailureKind,
    MarchOptions,
    StopKind,
    arclength_march,
    bordered,
    march,
    newton,
)
from skfsi.continuation import arclength as arc

PARABOLA_START = (1 - 0.3 ** 2, np.array([0.3, 0.3]))
PITCHFORK_START = (0.5, np.array([0.0, PITCHFORK_Y1]))


@pytest.mark.parametrize("ds0", [0.013, 0.02])
def test_the_fold_is_located_where_deps_ds_vanishes_whatever_the_step(ds0):
    """Independent route (a closed form): the fold is the root of ``deps/ds`` between the two
    states that bracket it, not an interpolation between them: at ``eps = 1`` and ``y = 0`` to
    1e-9 for two first steps that put the states either side of it at different places (linear
    interpolation of ``eps`` between those states is off by about ``ds^2``)."""
    out = arclength_march(Parabola(), [2.0], PARABOLA_START, ds0=ds0)
    assert "turned back at eps = 1" in out.stop_reason and out.kind == StopKind.FOLD
    fold = out.folds[0]
    assert fold.direction == -1 and fold.det_sign_changed
    assert fold.eps == pytest.approx(1.0, abs=1e-9)
    assert np.abs(fold.y).max() < 1e-4
    assert abs(fold.mode[0]) == pytest.approx(abs(fold.mode[1]))


def _bratu_fold(n, step0=0.1):
    P = Bratu(n)
    start = newton(P, np.zeros(n), 0.1)
    options = MarchOptions(step0=step0, step_max=0.5, arclength=ArclengthOptions(ds_max=0.5))
    out = march(P, [5.0], (0.1, start.y), options)
    assert out.kind == StopKind.FOLD and [f.direction for f in out.folds] == [-1]
    return out.folds[0].eps


def test_the_bratu_fold_converges_to_the_continuums_at_second_order():
    """Independent route (the closed form ``eps* = 8 x^2 / cosh(x)^2``, ``x tanh x = 1``, of
    the 1D Bratu problem, 3.5138307191...): the march from ``eps = 0.1`` goes round the fold
    of the central-difference problem on 50, 100 and 200 points; the folds approach ``eps*``
    at the observed order 2 and their Richardson extrapolate is ``eps*`` to 1e-7. The fold
    does not depend on the march's first step (to 1e-9)."""
    ns = (50, 100, 200)
    folds = np.array([_bratu_fold(n) for n in ns])
    h = 1.0 / (np.array(ns) + 1.0)
    err = Bratu.FOLD - folds
    assert np.all(err > 0)
    order = np.log(err[:-1] / err[1:]) / np.log(h[:-1] / h[1:])
    assert order == pytest.approx([2.0, 2.0], abs=0.05)
    ratio = (h[1] / h[2]) ** 2
    assert folds[2] + (folds[2] - folds[1]) / (ratio - 1) == pytest.approx(Bratu.FOLD, abs=1e-7)
    assert _bratu_fold(100, step0=0.05) == pytest.approx(folds[1], abs=1e-9)


def _track_factorisations(monkeypatch):
    """Watch :func:`skfsi.continuation.bordered.bordered_factors`: returns ``(alive, most)``, weak
    references to the factors of every bordered matrix built (shared by its rebordered
    copies) and, in ``most[0]``, the largest number of factorisations alive at once when one
    is built."""
    alive, most = [], [0]
    real = bordered.bordered_factors

    def tracked(*args):
        most[0] = max(most[0], sum(r() is not None for r in alive) + 1)
        M = real(*args)
        alive.append(weakref.ref(M.lu))
        return M

    monkeypatch.setattr(bordered, "bordered_factors", tracked)
    return alive, most


def test_no_two_factorisations_are_alive_while_a_fold_is_located(monkeypatch):
    """Consistency check of the factors' lifetime: whenever a bordered matrix is factorised
    along a march that locates a fold, no other factors are alive: those of the fold's
    previous regula falsi solve were once kept beside the next solve's (on the ALE Jacobian
    at h = 0.04, 100-200 MB)."""
    alive, most = _track_factorisations(monkeypatch)
    out = arclength_march(Parabola(), [2.0], PARABOLA_START, ds0=0.02)
    assert out.folds and out.folds[0].eps == pytest.approx(1.0, abs=1e-9)
    assert len(alive) > 5 and most[0] == 1


def test_a_corrector_that_converges_on_its_predictor_still_gives_the_tangent():
    """Consistency check: with a tolerance the predictor meets (1e-3 against its error of about
    ``ds^2``) no corrector iteration builds factors; the tangent and the fold's solves then
    factorise the converged state itself."""
    out = arclength_march(Parabola(), [2.0], PARABOLA_START, ArclengthOptions(tol=1e-3),
                          ds0=0.005)
    assert "turned back at eps = 1" in out.stop_reason
    assert out.folds[0].eps == pytest.approx(1.0, abs=1e-3)


def test_the_pitchfork_is_passed_on_the_branch_the_march_follows():
    """Independent route (the closed form): across ``eps = 1`` ``det J`` changes sign and
    ``deps/ds`` does not, the tangent hardly turns, and the march passes the branch point
    (its bracket recorded) and stays on ``y_0 = 0``: every state it reports beyond it solves
    ``y_1 + y_1^3 = eps`` with ``y_0 = 0``, none is on the branches ``y_0 = +-sqrt(eps - 1)``
    that leave there."""
    targets = np.linspace(1.05, 1.5, 10)
    out = arclength_march(Pitchfork(), targets, PITCHFORK_START, ds0=0.1)
    assert out.kind == StopKind.COMPLETED and out.completed and not out.folds
    (bp,) = out.branch_points
    assert bp.eps_before < 1 < bp.eps_after and bp.tangent_cosine >= arc.BRANCH_COSINE
    assert bp.eps_after - bp.eps_before <= arc.BRANCH_DS     # passed by a short step only
    assert sum(fl.kind == FailureKind.SIGN_CHANGE for fl in out.failures) >= 3
    assert [s.eps for s in out.steps] == pytest.approx(targets)
    for s in out.steps:
        assert abs(s.y[0]) < 1e-9 and abs(s.y[1] + s.y[1] ** 3 - s.eps) < 1e-8


def test_a_branch_point_stops_the_march_and_a_refused_step_frees_its_factors(monkeypatch):
    """Consistency check: where the tangent turns too much over a step across a branch point
    (here: any turn, :data:`~skfsi.continuation.arclength.BRANCH_COSINE` above 1) every
    arclength step across ``eps = 1`` is refused (``det J`` changes sign, ``deps/ds`` does
    not) down to the smallest step, and the march stops there with ``kind = 'branch
    point'``, its last state on the branch from the start and before the branch point. A
    refused step's factors go before the next step's are built."""
    monkeypatch.setattr(arc, "BRANCH_COSINE", 1.5)
    alive, most = _track_factorisations(monkeypatch)
    out = arclength_march(Pitchfork(), [2.0], PITCHFORK_START, ds0=0.1)
    assert out.kind == StopKind.BRANCH_POINT and not out.folds
    assert "det J changes sign without a fold" in out.stop_reason
    assert 1 - 1e-3 < out.eps_max_reached < 1
    y0, y1 = out.last.y
    assert abs(y0) < 1e-9 and abs(y1 + y1 ** 3 - out.last.eps) < 1e-9
    assert sum(fl.kind == FailureKind.SIGN_CHANGE for fl in out.failures) >= 5
    assert most[0] == 1


def test_a_branch_point_is_not_passed_by_any_step_when_the_cap_is_below_the_smallest(
        monkeypatch):
    """Consistency check: with :data:`~skfsi.continuation.arclength.BRANCH_DS` below the
    smallest step the pitchfork that the march passes otherwise is refused at every step
    down to ``ds_min``: the march stops before it with ``kind = 'branch point'`` (the cap,
    not the tangent's turn, refused it)."""
    monkeypatch.setattr(arc, "BRANCH_DS", 1e-6)
    out = arclength_march(Pitchfork(), [1.5], PITCHFORK_START, ds0=0.1)
    assert out.kind == "branch point" and not out.branch_points
    assert 1 - 1e-3 < out.eps_max_reached < 1


def test_the_last_state_keeps_the_branch_tangent_of_its_step():
    """Independent route (a closed form): on the parabola ``eps = 1 - y_0^2`` the march's
    furthest state, next to the fold, carries ``dy/deps = -1 / (2 y_0)`` in both components
    (from the factors its step left), which the ALE's fold report reads instead of a new
    factorisation."""
    out = arclength_march(Parabola(), [2.0], PARABOLA_START, ds0=0.02)
    last = out.last
    assert last.eps > 0.999 and last.tangent is not None
    np.testing.assert_allclose(last.tangent, -1 / (2 * last.y[0]), rtol=1e-6)


class _Cubic(Parabola):
    """``y_0 + y_0^3 = eps`` (and ``y_1 = y_0``), admissible only below ``y_0 = 0.5``: the
    branch ends, as far as the march can follow it, at ``eps = 0.625``, without a fold."""

    def residual(self, y, eps):
        return np.array([y[0] + y[0] ** 3 - eps, y[1] - y[0]])

    def jacobian(self, y, eps):
        import scipy.sparse as sp

        return sp.csc_matrix([[1 + 3 * y[0] ** 2, 0.0], [-1.0, 1.0]])

    def eps_derivative(self, y, eps, R=None):
        return np.array([-1.0, 0.0])

    def admissible(self, y):
        return bool(y[0] < 0.5)


def test_a_march_that_fails_forward_brackets_the_branch_s_end():
    """Independent route (a closed form): on ``y + y^3 = eps`` with the states past ``y =
    0.5`` inadmissible, the march fails forward down to its smallest step and says where the
    end lies: between its furthest converged state and the shortest failed step's aim,
    which bracket ``eps = 0.625`` within a few of the smallest steps."""
    options = ArclengthOptions()
    out = arclength_march(_Cubic(), [2.0], (0.1, np.array([0.0990, 0.0990])), options,
                          ds0=0.02)
    assert not out.folds and out.eps_max_reached <= 0.625
    assert 0.625 <= out.eps_unreached + 1e-9
    assert out.eps_unreached - out.eps_max_reached <= 4 * options.ds_min
    assert "the branch's end lies between" in out.stop_reason
