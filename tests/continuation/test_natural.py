"""Natural-parameter marches (:func:`skfsi.continuation.march`) on problems with known
branches."""

import numpy as np
import pytest
from toys import PITCHFORK_Y1, Parabola, Pitchfork

from skfsi.continuation import FailureKind, MarchOptions, StopKind, march


def test_the_natural_march_refuses_a_step_across_the_branch_point():
    """Independent route (a closed form): natural-parameter steps across the pitchfork converge
    on the branch ``y_0 = 0`` on both sides; each is refused because ``det J`` changed sign
    within it, the step shrinks, and the march hands over to arclength, which passes the
    branch point on its branch (checked against the closed form at the target) and records it."""
    out = march(Pitchfork(), [2.0], (0.5, np.array([0.0, PITCHFORK_Y1])),
                MarchOptions(step0=0.2))
    refused = [fl.eps for fl in out.failures if fl.kind == FailureKind.SIGN_CHANGE]
    assert refused and min(refused) > 1
    assert out.kind == "completed" and len(out.branch_points) == 1
    (step,) = out.steps
    assert step.eps == 2.0 and abs(step.y[0]) < 1e-9
    assert abs(step.y[1] + step.y[1] ** 3 - 2.0) < 1e-9


def test_without_the_arclength_phase_the_march_stops_before_the_fold():
    """Consistency check: the parabola's branch (``y_0 = sqrt(1 - eps)``) with no arclength
    phase: the natural steps fail next to the fold, the march stops below ``eps = 1`` with
    the solver's failure, and the targets it reached are on the branch."""
    y0 = np.sqrt(0.5)
    out = march(Parabola(), [0.6, 0.9, 2.0], (0.5, np.array([y0, y0])),
                MarchOptions(arclength=None))
    assert out.kind == StopKind.SOLVER_FAILURE and not out.folds
    assert 0.9 < out.eps_max_reached < 1 and "Newton" in out.stop_reason
    assert [s.eps for s in out.steps] == [0.6, 0.9]
    for s in out.steps:
        assert s.y[0] == pytest.approx(np.sqrt(1 - s.eps), abs=1e-9)


def test_the_budget_stops_the_march():
    """Consistency check: a budget of inner iterations ends the march with ``kind =
    'budget'`` before the targets it could not afford."""
    y0 = np.sqrt(0.5)
    out = march(Parabola(), [0.99], (0.5, np.array([y0, y0])), MarchOptions(max_iterations=3))
    assert out.kind == StopKind.BUDGET and out.iterations >= 3 and not out.steps
    assert "iteration budget of 3 Newton iterations" in out.stop_reason


@pytest.mark.parametrize("bad", [{"step0": 0.0}, {"step_min": 0.5, "step_max": 0.1},
                                 {"max_iterations": -1}, {"solver": "newton"}])
def test_march_options_are_checked_once(bad):
    """Consistency check: options that cannot be marched with are refused on construction,
    with a one-line reason."""
    with pytest.raises(ValueError, match="MarchOptions"):
        MarchOptions(**bad)


def test_without_the_arclength_phase_the_steps_are_plain_newton():
    """Consistency check: a march without the arclength phase, whose refusals set how far it
    gets, steps by plain Newton whatever ``NewtonOptions.reuse`` says (the chord steps of a
    reused factorisation once stopped natural Newton at ``alpha = 0.8`` with flow at 0.335
    instead of 0.40): on Bratu's problem up to its fold the same path, iterations and stop
    with ``reuse`` 0.25 and 0, one factorisation per Newton iteration, the side solves
    aside."""
    from toys import Bratu

    from skfsi.continuation import NewtonOptions

    runs = [march(Bratu(40), [1.0, 2.0, 3.0, 3.6], (0.0, np.zeros(40)),
                  MarchOptions(step0=0.3, arclength=None, solver=NewtonOptions(reuse=reuse)))
            for reuse in (0.25, 0.0)]
    assert runs[0].iterations == runs[1].iterations
    assert runs[0].eps_max_reached == runs[1].eps_max_reached
    assert runs[0].stop_reason == runs[1].stop_reason
    assert [s.eps for s in runs[0].steps] == [s.eps for s in runs[1].steps] == [1.0, 2.0, 3.0]
