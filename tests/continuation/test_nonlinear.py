"""Solves at fixed ``eps`` (:mod:`skfsi.continuation.nonlinear`) on problems with known
answers."""

import numpy as np
from toys import PITCHFORK_Y1, Pitchfork

from skfsi.continuation.nonlinear import (
    CHORD_ITER,
    CHORD_RATE,
    SolveStop,
    chord,
    chord_hopeless,
    newton,
)
from skfsi.linalg import factorize


def test_a_chord_solve_on_a_nearby_state_s_factors_reaches_the_closed_form():
    """Independent route (a closed form): on the pitchfork's branch at ``eps = 0.5`` (``y_1 +
    y_1^3 = 0.5``), iterations on the Jacobian at ``y_1 = 0.35`` converge linearly, at the
    rate ``1 - J0 / J`` of a scalar chord, to the root."""
    P, y0 = Pitchfork(), np.array([0.0, 0.35])
    lu = factorize(P.jacobian(y0, 0.5))
    res = chord(P, y0, 0.5, lu, 1e-12)
    assert res.converged and 3 < res.iterations < CHORD_ITER
    assert abs(res.y[1] - PITCHFORK_Y1) < 1e-10
    r = np.array(res.residuals)
    rate = 1 - (1 + 3 * 0.35**2) / (1 + 3 * PITCHFORK_Y1**2)
    assert abs(r[-1] / r[-2] - rate) < 0.02


def test_a_chord_solve_gives_up_when_factorising_is_cheaper():
    """Consistency check: a solve whose rate would need more than :data:`CHORD_ITER`
    iterations to reach the tolerance gives up after two (a factorisation costs less); one
    that does not reduce the residual by :data:`CHORD_RATE` after the first; any after
    :data:`CHORD_ITER`."""
    assert not chord_hopeless([1.0], 1e-9)
    assert chord_hopeless([1.0, 0.95], 1e-9) and 0.95 > CHORD_RATE
    assert chord_hopeless([1e-3, 7e-4, 4.9e-4], 1e-9)        # 37 more at 0.7
    assert not chord_hopeless([1e-3, 5e-4, 2.5e-4], 1e-9)    # 18 more at 0.5
    assert not chord_hopeless([1e-3, 1e-4, 1e-5], 1e-9)      # 4 more at 0.1
    assert chord_hopeless([1.0] + [0.5**k for k in range(1, CHORD_ITER + 1)], 1e-30)


def test_a_first_step_longer_than_asked_ends_the_solve():
    """Consistency check: on the pitchfork from ``y_1 = 0`` the first Newton step is
    ``0.5`` (``J = 1``, ``R = -0.5``): with ``max_move`` below it the solve ends before
    taking it, saying why; above it, it converges to the closed form."""
    P, y0 = Pitchfork(), np.array([0.0, 0.0])
    short = newton(P, y0, 0.5, max_move=0.49)
    assert short.reason == SolveStop.FAR and short.iterations == 0 and not short.converged
    assert (short.y == y0).all()
    full = newton(P, y0, 0.5, max_move=0.51)
    assert full.converged and abs(full.y[1] - PITCHFORK_Y1) < 1e-9
