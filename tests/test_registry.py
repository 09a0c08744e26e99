"""The level registry (:mod:`skfsi.registry`): every level registered once, each answering
the same question in the same terms."""

import numpy as np
import pytest

from skfsi import registry
from skfsi.registry import Level, Point, answer

H = 0.2


def test_every_level_answers_one_question_in_one_state():
    """Independent routes (the rigid sphere by finite elements and by the series, the one-way
    and second-order levels on their own meshes): at ``alpha = 0.5``, ``eps = 0.05`` every
    level's ``V`` lies within its stated reach of the others' (the series and the rigid
    FEM to 1e-4 at this mesh, the elastic levels within ``eps^2 |V2|`` of ``V0``), the
    shapes' front moves out and the rear in, and each state says what it leaves out."""
    point = Point(0.0, 1.0, 0.05)
    states = {name: answer(name, 0.5, [point], None if name == "series" else H)[0]
              for name in registry.LEVELS}
    assert list(states) == ["rigid", "series", "one-way", "second-order", "ale"]
    V0 = states["rigid"].V
    assert states["series"].V == pytest.approx(V0, rel=1e-4)
    V2 = states["second-order"].values["V2"]
    for name in ("one-way", "second-order", "ale"):
        assert abs(states[name].V - V0) < 2 * 0.05**2 * abs(V2) + 1e-4, name
    for name in ("series", "one-way", "second-order", "ale"):
        s = states[name]
        assert s.u_r_front > 0 > s.u_r_rear and s.stop == "ok", name
    assert states["rigid"].u_r_front == 0 and states["rigid"].theta is None
    assert "V1 = 0" in states["series"].note
    for name in ("one-way", "second-order", "ale"):
        s = states[name]
        assert s.theta.shape == s.u_r.shape == s.u_theta.shape
        assert s.u_r[0] == s.u_r_front and s.u_r[-1] == s.u_r_rear


def test_a_march_that_does_not_reach_a_point_says_so():
    """Consistency check: an ALE point past the branch's end is ``'not reached'``, NaN, with
    the march's reason and a note pointing at the stability map."""
    (s,) = answer("ale", 0.6, [Point(0.0, 1.0, 1.5)], 0.3)
    assert s.stop == "not reached" and np.isnan(s.V) and s.reason
    assert "stability-map" in s.note


def test_a_level_is_registered_once_and_looked_up_by_name():
    """Consistency check: an unknown name is a one-line error naming the levels; a name
    registered twice is refused; the ALE marches one drive at a time."""
    with pytest.raises(ValueError, match="level must be one of"):
        registry.get("fem")
    with pytest.raises(ValueError, match="registered already"):
        registry.register(Level("rigid", "", False, False, "rigid", lambda *a: []))
    with pytest.raises(ValueError, match="one drive"):
        answer("ale", 0.6, [Point(0.0, 1.0, 0.1), Point(1.0, 1.0, 0.1)], 0.3)
