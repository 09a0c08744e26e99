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
    assert list(states) == ["rigid", "series", "one-way", "second-order", "ale",
                            "ale-to-crease"]
    assert states["ale-to-crease"].V == states["ale"].V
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


def test_the_tables_level_is_the_ale_march_ended_at_the_crease_onset():
    """Consistency check: ``'ale-to-crease'`` answers below the crease onset with the ALE
    level's states bit for bit (one path, ended early) in fewer factorisations; past the onset
    the ALE level has smooth states and this one none: ``'not reached'``, with a note naming
    the onset it ends at."""
    points = [Point(0.0, 1.0, e) for e in (0.1, 0.2, 0.3, 0.4, 0.45)]
    whole, part = {}, {}
    full = answer("ale", 0.6, points, 0.16, whole)
    cut = answer("ale-to-crease", 0.6, points, 0.16, part)
    crease = whole["ale"].eps_crease
    assert part["ale"].eps_crease == crease and 0.3 < crease < 0.4
    assert part["ale"].stop_kind == "level" and whole["ale"].stop_kind == "completed"
    assert part["ale"].factorizations < whole["ale"].factorizations
    for p, a, b in zip(points, full, cut, strict=True):
        assert a.stop == "ok"
        if p.eps < crease:
            assert b.stop == "ok" and b.V == a.V and np.array_equal(b.u_r, a.u_r)
        else:
            assert b.stop == "not reached" and np.isnan(b.V)
            assert "past the crease onset" in b.note and "onset" in a.note


def test_a_level_is_registered_once_and_looked_up_by_name():
    """Consistency check: an unknown name is a one-line error naming the levels; a name
    registered twice is refused; the ALE marches one drive at a time."""
    with pytest.raises(ValueError, match="level must be one of"):
        registry.get("fem")
    with pytest.raises(ValueError, match="registered already"):
        registry.register(Level("rigid", "", False, False, "rigid", lambda *a: []))
    with pytest.raises(ValueError, match="one drive"):
        answer("ale", 0.6, [Point(0.0, 1.0, 0.1), Point(1.0, 1.0, 0.1)], 0.3)
