"""A monitored scalar's level crossings along a march (:mod:`skfsi.continuation.monitor`)."""

import numpy as np
import pytest
from toys import Parabola

from skfsi.continuation import MarchOptions, Monitor, march
from skfsi.continuation import monitor as mon

Y0 = np.sqrt(0.5)


@pytest.mark.parametrize("step0", [0.02, 0.03])
def test_a_monitored_level_is_located_on_the_path_whatever_the_steps(step0):
    """Independent route: on the parabola's branch ``y_0 = sqrt(1 - eps)`` the monitor
    ``1 - y_0`` reaches 0.5, 0.9 and 0.995 at ``eps = 1 - (1 - level)^2`` = 0.75, 0.99 and
    0.999975 (the last two in the arclength phase, the last next to the fold), to 1e-6
    whatever the first step. Past the fold (``y_0 < 0``) it exceeds 1, but only the primary
    branch is followed: the level 1.1 is not reported."""
    levels = {"half": 0.5, "most": 0.9, "near": 0.995, "beyond": 1.1}
    out = march(Parabola(), [2.0], (0.5, np.array([Y0, Y0])), MarchOptions(step0=step0),
                Monitor(lambda y: 1 - y[0], levels))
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
    reach of a step, :func:`skfsi.continuation.monitor.sampled`); compared at the steps'
    ends only, every one of these first steps misses the crest and reports a later
    crossing."""
    from scipy.optimize import brentq

    def g(e):
        return _wavy(np.array([np.sqrt(1 - e)])) - 0.8

    grid = np.arange(0.5, 0.99, 1e-5)
    k = int(np.argmax(np.array([g(e) for e in grid]) >= 0))
    first = brentq(g, grid[k - 1], grid[k], xtol=1e-12)

    def crossing():
        out = march(Parabola(), [0.98], (0.5, np.array([Y0, Y0])), MarchOptions(step0=step0),
                    Monitor(_wavy, {"level": 0.8}))
        eps = [e for e, _ in out.monitored]
        assert eps == sorted(eps)       # the sampled states are in the monitor's record
        return out.crossings["level"]

    assert first == pytest.approx(0.7217, abs=1e-4)
    assert crossing() == pytest.approx(first, abs=1e-6)
    monkeypatch.setattr(mon, "sampled", lambda solve_at, monitor, *ends: ends[:2])
    assert crossing() > first + 0.05


@pytest.mark.parametrize("name, phase", [("half", "natural"), ("most", "arclength")])
def test_a_march_asked_to_end_at_a_level_ends_there_with_the_whole_march_s_states(name, phase):
    """Consistency check: a march with ``Monitor.until`` ends after the step that crossed
    the level (``kind = 'level'``; in the natural phase at 0.75, in the arclength phase next
    to the fold at 0.999975, the closed forms of the test above), its states, crossings and
    monitor record those of the whole march up to there, bit for bit (the path does not
    depend on where it ends), and the targets beyond it are not reported."""
    levels = {"half": 0.5, "most": 0.9}
    targets = [0.6, 0.7, 0.8, 0.9, 0.99, 0.9999, 1.5]
    start = (0.5, np.array([Y0, Y0]))
    whole = march(Parabola(), targets, start, MarchOptions(), Monitor(lambda y: 1 - y[0], levels))
    part = march(Parabola(), targets, start, MarchOptions(),
                 Monitor(lambda y: 1 - y[0], levels, until=(name,)))
    level = 1 - (1 - levels[name]) ** 2
    assert part.kind == "level" and f"its {name} level" in part.stop_reason
    assert ("arclength" in part.stop_reason or "failures" in part.stop_reason) == (
        phase == "arclength")
    assert part.crossings[name] == whole.crossings[name] == pytest.approx(level, abs=1e-6)
    assert part.eps_max_reached >= part.crossings[name] and not part.folds
    assert [s.eps for s in part.steps] == [t for t in targets if t <= part.eps_max_reached]
    assert whole.folds and len(part.steps) < len(whole.steps)
    for a, b in zip(part.steps, whole.steps[:len(part.steps)], strict=True):
        assert a.eps == b.eps and np.array_equal(a.y, b.y)
    assert part.monitored == whole.monitored[:len(part.monitored)]
    assert part.factorizations < whole.factorizations
    with pytest.raises(ValueError, match="does not have"):
        Monitor(lambda y: 1 - y[0], levels, until=("beyond",))
