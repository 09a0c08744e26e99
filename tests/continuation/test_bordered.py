"""Solves of the bordered system (:mod:`skfsi.continuation.bordered`)."""

import numpy as np
from toys import Parabola

from skfsi.continuation import bordered as bd
from skfsi.continuation import newton
from skfsi.continuation.nonlinear import CHORD_ITER
from skfsi.fsi.options import AleMesh


def test_a_side_solve_on_a_nearby_states_factors_is_newtons_and_leaves_them_alone():
    """Consistency check of :func:`bd.chord_solve` against :func:`skfsi.continuation.newton`
    on the ALE system (alpha = 0.6, h = 0.2): from the state at eps = 0.1 and the factors
    there, the state at eps = 0.12 agrees with Newton's to 1e-9, and the factors are the
    same object at the same stage afterwards (the march that lent them goes on as before)."""
    from skfsi.fsi.problem import AleProblem
    from skfsi.fsi.system import ale_system
    from skfsi.mesh.params import MeshParams
    from skfsi.mesh.tube import build_mesh

    P = AleProblem(ale_system(build_mesh(MeshParams(0.6, h=0.2)), mesh=AleMesh(penalty=0.5)), 0.0)
    y0 = np.zeros(P.system.T.shape[1])
    start = newton(P, y0, 0.1)
    target = newton(P, start.y, 0.12)
    assert start.converged and target.converged
    M = bd.bordered_factors(P, start.y, 0.1, np.zeros(len(y0)), 1.0, 1.0)
    lu, stage = M.lu.lu, M.lu.stage
    ok, y, eps, it, merits = bd.chord_solve(P, start.y, 0.12, M, np.zeros(len(y0)), 1.0, 0.12,
                                            1e-10)
    assert ok and eps == 0.12 and 2 < it < CHORD_ITER
    assert np.abs(y - target.y).max() < 1e-9 * np.abs(target.y).max()
    assert M.lu.lu is lu and M.lu.stage == stage


def test_a_side_solve_on_factors_too_far_away_gives_up():
    """Consistency check: on the parabola, factors at ``y_0 = 0.05`` (near the fold) for a solve
    at ``eps = 0.5`` (``y_0 = 0.71``): the simplified Newton steps overshoot and the merit
    does not fall by :data:`CHORD_RATE`; the solve says so instead of returning a
    state."""
    P = Parabola()
    M = bd.bordered_factors(P, np.array([0.05, 0.05]), 1 - 0.05**2, np.zeros(2), 1.0, 1.0)
    ok, *_ = bd.chord_solve(P, np.array([0.6, 0.6]), 0.5, M, np.zeros(2), 1.0, 0.5, 1e-10)
    assert not ok
