"""Every level on one question (:mod:`skfsi.compare`, ``skfsi compare``)."""

import json

import numpy as np
import pytest

from skfsi.cli.app import main
from skfsi.fsi.level import ale
from skfsi.fsi.options import AleMesh
from skfsi.levels.oneway import SmallStrainWarning
from skfsi.levels.perturbation import coefficients
from skfsi.questions.comparison import LEVELS, compare
from skfsi.questions.prediction import choose

H = 0.12


@pytest.fixture(scope="module")
def flow():
    return compare(0.6, eps=0.2, h=H)


def test_the_levels_agree_where_they_should_and_part_as_eps_squared(flow):
    """Independent routes: the rigid sphere by finite elements and by the series agree to the
    FEM's error (6e-6 at h = 0.12), the one-way shape is the series' to 1e-3, ``V1 = 0``
    (the one-way V is the rigid one to 1e-6); the second order is closer to the ALE than
    the rigid level, in V and in the front displacement, and the ALE's own estimate (a mesh
    1.5 times coarser) is below the second order's distance from it."""
    assert [r.level for r in flow.levels] == list(LEVELS)
    rigid, series, oneway, second, ale_ = (flow.level(n) for n in LEVELS)
    assert abs(rigid.V - series.V) < 2e-5 * series.V
    assert abs(oneway.V - rigid.V) < 1e-6
    assert oneway.u_r_front == pytest.approx(series.u_r_front, rel=1e-3)
    assert oneway.u_r_rear == pytest.approx(series.u_r_rear, rel=1e-3)
    assert rigid.u_r_front == rigid.u_r_rear == 0.0
    assert abs(second.V - ale_.V) < 0.2 * abs(rigid.V - ale_.V)
    assert abs(second.u_r_front - ale_.u_r_front) < 0.2 * abs(oneway.u_r_front - ale_.u_r_front)
    assert ale_.error_estimate < second.error_estimate
    assert flow.reference == "ale"


def test_error_estimates_are_distances_from_the_reference_and_the_ale_is_the_march(flow):
    """Consistency check: each error estimate is its level's relative distance from the ALE;
    the ALE row is :func:`skfsi.fsi.level.ale`'s state at eps on the same mesh."""
    ref = flow.level("ale")
    for r in flow.levels[:-1]:
        assert r.error_estimate == pytest.approx(abs(r.V - ref.V) / ref.V, rel=1e-12)
    r = ale(0.6, eps=[0.2], mesh=AleMesh(h=H))
    assert ref.V == r.V[-1] and ref.u_r_front == r.u_r[-1][0]


def test_the_two_marches_side_by_side_give_what_one_after_the_other_gives(flow, monkeypatch):
    """Consistency check: the ALE row and its error estimate (the coarse march, run in a
    process of its own on two cores) are the same to the bit with one core (the two marches
    one after the other, here)."""
    import skfsi.questions.comparison as comparison

    monkeypatch.setattr(comparison.os, "cpu_count", lambda: 1)
    alone = compare(0.6, eps=0.2, h=H)
    keys = ("V", "u_r_front", "u_r_rear", "error_estimate")
    assert [getattr(alone.level("ale"), k) for k in keys] == [
        getattr(flow.level("ale"), k) for k in keys]


def test_tol_picks_the_level_predicts_rule_picks(flow):
    """Consistency check with :func:`skfsi.questions.prediction.choose`; a warning where the
    chosen level's distance from the ALE exceeds tol (at eps = 0.3 the second order's
    next-term estimate, 5.5e-4, is below tol = 1e-3; the ALE finds 1.2e-3)."""
    c = coefficients(0.6, H)
    assert flow.chosen == choose(c, 0.2, 0.0, 1.0, 1e-3).level
    assert not flow.warning and flow.level(flow.chosen).error_estimate < flow.tol
    assert choose(c, 0.05, 0.0, 1.0, 0.5).level == "rigid"
    assert choose(c, 0.05, 0.0, 1.0, 1e-9).level == "ale"
    far = compare(0.6, eps=0.3, h=H)
    assert far.chosen == "second-order" and far.warning
    assert far.level("second-order").error_estimate > far.tol


def test_the_body_force_alone(capsys):
    """Independent route (series against FEM): superposition of the series' two drives against
    the one-way FEM without a flow (the one-way V is V0: V1 = 0 by symmetry, noted); the JSON
    the CLI prints."""
    assert main(["compare", "--no-flow", "--f", "10", "--eps", "0.1", "--h", str(H),
                 "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    rows = {r["level"]: r for r in out["levels"]}
    assert set(rows) == set(LEVELS) and out["poiseuille"] == 0.0
    for r in out["levels"]:
        assert {"level", "V", "u_r_front", "u_r_rear", "seconds", "error_estimate"} <= set(r)
    assert rows["one-way"]["u_r_front"] == pytest.approx(rows["series"]["u_r_front"],
                                                         rel=1e-3)
    assert rows["one-way"]["V"] == pytest.approx(rows["series"]["V"], rel=2e-4)
    assert "symmetry" in rows["one-way"]["note"]
    assert rows["ale"]["V"] < rows["rigid"]["V"]           # sedimenting, slowed by eps^2


def test_beyond_every_march_the_second_order_is_the_reference():
    """Consistency check: past ``predict``'s reach the ALE is not marched (said in its note)
    and the error estimates are against the second order."""
    with pytest.warns(SmallStrainWarning):
        r = compare(0.6, eps=5.0, h=H)
    assert np.isnan(r.level("ale").V) and r.level("ale").seconds == 0.0      # no march
    assert r.reference == "second-order"


@pytest.mark.parametrize("args, message", [
    (["--eps", "0"], "eps must be positive"), (["--no-flow"], "nothing drives"),
    (["--tol", "2"], "tol"), (["--alpha", "1.2"], "alpha")])
def test_bad_input_is_a_one_line_error(capsys, args, message):
    """Consistency check: bad input is one line on stderr and exit status 2."""
    assert main(["compare", "--quiet", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("skfsi: error:") == 1 and message in err


def test_the_table(flow):
    """Consistency check: the text table has a row per level and marks the chosen one."""
    text = flow.report()
    assert f"*{flow.chosen}" in text
    assert len(text.splitlines()) >= 2 + len(LEVELS)


def test_in_a_power_law_the_levels_that_apply_run(capsys):
    """Consistency check: in a power law ``compare`` runs the rigid, one-way and ALE levels
    (the series and the second order rest on superposition and are not run; asked for
    directly they refuse in one line), their ``V`` agree to the eps^2 departure, the ALE's
    is the one-way's where eps is small, and ``skfsi compare --flow-index`` is the same table
    with the law in its JSON."""
    from skfsi.levels.rigid import flow_speed
    from skfsi.registry import Point, answer
    from skfsi.rheology import PowerLaw

    law = PowerLaw(0.6)
    r = compare(0.6, eps=0.1, h=0.16, medium=law)
    assert [row.level for row in r.levels] == ["rigid", "one-way", "ale"]
    assert r.reference == "ale" and r.medium == {"flow_index": 0.6, "delta": 1e-3}
    V = {row.level: row.V for row in r.levels}
    assert V["rigid"] == flow_speed(0.6, law, h=0.16)
    assert abs(V["one-way"] - V["rigid"]) < 1e-5 * V["rigid"]           # V1 = 0
    assert 1e-5 < abs(V["ale"] - V["one-way"]) / V["ale"] < 1e-2        # eps^2 V2
    assert r.chosen in ("rigid", "one-way", "ale")
    for level in ("series", "second-order"):
        with pytest.raises(ValueError, match="needs a Newtonian fluid"):
            answer(level, 0.6, [Point()], 0.16, medium=law)
    assert main(["compare", "--alpha", "0.6", "--eps", "0.1", "--h", "0.16", "--json",
                 "--quiet", "--flow-index", "0.6"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["medium"] == r.medium
    assert [row["V"] for row in out["levels"]] == [row.V for row in r.levels]
