"""The stability map: how far each method marches, why it stops, and the scales beside it."""

import importlib
import json
import warnings

import numpy as np
import pytest

from skfsi.cli.app import main
from skfsi.fsi.level import ale
from skfsi.fsi.options import AleMesh
from skfsi.levels.oneway import SmallStrainWarning, one_way
from skfsi.levels.rigid import rigid_sphere
from skfsi.levels.series import direct

sm = importlib.import_module("skfsi.questions.reach")   # skfsi.stability_map is the function


@pytest.mark.slow
def test_each_method_at_alpha_06():
    """Consistency check: Poiseuille flow, alpha = 0.6, h = 0.12: the arclength march passes the
    wrinkle onset (0.45913) and goes round the fold just after it (0.46642, docs/research.md):
    its point says 'past the wrinkle onset' and is not re-checked on the refined mesh (there
    the end moves, 0.47295 on h = 0.08, as an end past the onset must); natural-parameter
    Newton stops just before that fold (measured 0.46240), past the onset too; Picard, with a
    budget of 20 iterations, stops on the budget."""
    arc = sm.march_point(0.6, "poiseuille", "arclength", check=True)
    assert arc.stop == "past the wrinkle onset" and np.isnan(arc.refined_fold_eps)
    assert arc.eps_wrinkle == pytest.approx(0.45913, abs=1e-5)
    assert arc.fold_eps == pytest.approx(0.46642, abs=1e-5) and arc.fold_eps > arc.eps_wrinkle
    nat = sm.march_point(0.6, "poiseuille", "natural")
    assert nat.stop == "past the wrinkle onset" and np.isnan(nat.fold_eps)
    assert arc.eps_wrinkle < nat.eps_reached <= arc.eps_reached
    # the same branch: V falls along it, from 0.76788 at eps = 0.4 (h = 0.12) to the fold
    assert arc.V < nat.V < 0.76788
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sm, "PICARD_BUDGET", 20)
        pic = sm.march_point(0.6, "poiseuille", "picard")
    assert pic.stop == "Picard iteration budget" and "budget of 20" in pic.reason
    assert 0 < pic.eps_reached < arc.eps_reached


def test_the_scales_against_the_levels_they_come_from():
    """Independent route (the ALE, one-way and FEM levels): at alpha = 0.6 under the body force
    alone the ALE velocity at ``eps_1pct`` is 1 % away from the leading order (to the next
    order); the small-strain bound is where the one-way level starts warning; at alpha = 0.9
    the series' N = 3 error is its distance from the FEM rigid sphere."""
    rows = {r.load: r for r in sm.scales(0.6)}
    body = rows["body"]
    assert body.f == sm.F_BODY and body.poiseuille == 0.0
    r = ale(0.6, sm.F_BODY, eps=[body.eps_1pct], mesh=AleMesh(h=sm.MAP_H), poiseuille=0.0)
    assert abs(r.V[0] / body.V0 - 1) == pytest.approx(0.01, rel=0.1)
    crit = rows["critical"]
    with warnings.catch_warnings():
        warnings.simplefilter("error", SmallStrainWarning)
        one_way(0.6, crit.f, eps=0.99 * crit.eps_small_strain, h=sm.MAP_H)
        with pytest.raises(SmallStrainWarning):
            one_way(0.6, crit.f, eps=1.01 * crit.eps_small_strain, h=sm.MAP_H)
    assert rows["poiseuille"].lubrication == pytest.approx(0.4**2.5)
    err = sm.scales(0.9)[0].series_N3_error
    fem = rigid_sphere(0.9).V_hat
    assert err == pytest.approx(abs(direct(0.9, N=3).V_hat / fem - 1), rel=1e-2)
    assert 1e-3 < err < 1e-2


def _points(smap):
    """The points as JSON (NaN equal to NaN), wall times and memory left out."""
    return json.dumps([{k: v for k, v in p.__dict__.items() if k not in ("seconds", "peak_MB")}
                       for p in smap.points])


@pytest.mark.slow
def test_pool_and_serial_give_the_same_map(tmp_path):
    """Consistency check: two processes or one: the same points (seconds aside); saved and
    reloaded whole."""
    kw = dict(loads=["poiseuille", "critical"], marches=["natural"], check=False)
    one = sm.stability_map([0.1], workers=1, **kw)
    two = sm.stability_map([0.1], workers=2, **kw)
    assert _points(one) == _points(two)
    assert all(np.isnan(p.peak_MB) for p in one.points)       # one process: not per task
    assert all(50 < p.peak_MB < 400 for p in two.points)      # a process per task
    pois, crit = one.points
    assert pois.stop == "end of range" and pois.eps_reached > sm.EPS_END
    # f* = -2.9e3 at alpha = 0.1: the branch folds near eps = 0.008 (arclength), where the
    # natural march's step floor 1e-3 is an eighth of eps
    assert crit.stop == "Newton failure" and 0.004 < crit.eps_reached < 0.008
    js, cs = one.save(tmp_path / "map"), one.write_csv(tmp_path / "map")
    back = sm.StabilityMap.load(js)
    assert back == one and _points(back) == _points(one) and back.scales == one.scales
    header = cs.read_text().splitlines()[0].split(",")
    assert {"alpha", "load", "march", "eps_reached", "stop", "eps_1pct",
            "eps_small_strain", "series_N3_error"} <= set(header)


def test_bad_requests_are_refused():
    """Consistency check: unknown loads, marches and alpha outside (0, 1) are refused."""
    with pytest.raises(ValueError, match="loads must be"):
        sm.stability_map([0.5], loads=["shear"])
    with pytest.raises(ValueError, match="marches must be"):
        sm.stability_map([0.5], marches=[])
    with pytest.raises(ValueError, match="alpha"):
        sm.stability_map([1.2])
    with pytest.raises(ValueError, match="march must be"):
        sm.march_point(0.5, "body", "secant")


def test_cli_writes_the_table_the_json_and_the_figure(tmp_path, capsys):
    """Consistency check: ``skfsi stability-map`` prints the rows and writes the JSON, the CSV
    and the figure."""
    out = tmp_path / "m"
    assert main(["stability-map", "--alpha", "0.1", "--loads", "critical", "--marches",
                 "natural", "--no-check", "--workers", "1", "--quiet", "--json",
                 "--save", str(out), "--plot", str(tmp_path / "m.png")]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["stop"] for r in rows] == ["Newton failure"]
    assert out.with_suffix(".json").exists() and out.with_suffix(".csv").exists()
    assert (tmp_path / "m.png").stat().st_size > 10_000


@pytest.mark.slow
def test_a_march_that_raises_is_an_error_point_and_the_map_goes_on(monkeypatch, tmp_path,
                                                                    capsys):
    """Consistency check: a bug in one march does not lose the others: its row says ``error``
    with the exception, the figure and the table are still written, and the command exits 1."""
    real = sm.march_point

    def march(alpha, load, method, *args):
        if load == "critical":
            raise TypeError("'NoneType' object is not callable")
        return real(alpha, load, method, *args)

    monkeypatch.setattr(sm, "march_point", march)
    out = tmp_path / "m"
    assert main(["stability-map", "--alpha", "0.1", "--loads", "poiseuille", "critical",
                 "--marches", "natural", "--no-check", "--workers", "1", "--quiet", "--json",
                 "--save", str(out), "--plot", str(tmp_path / "m.png")]) == 1
    captured = capsys.readouterr()
    rows = json.loads(captured.out)
    assert [r["stop"] for r in rows] == ["end of range", "error"]
    assert rows[1]["reason"] == "TypeError: 'NoneType' object is not callable"
    assert rows[1]["f"] < 0 and np.isnan(rows[1]["eps_reached"])
    assert "alpha = 0.1, critical, natural raised: TypeError" in captured.err
    assert (tmp_path / "m.png").stat().st_size > 10_000
    assert sm.StabilityMap.load(out.with_suffix(".json")).points[1].stop == "error"


def test_an_end_past_the_wrinkle_onset_is_said_so_whatever_stopped_it():
    """Consistency check of the stop reasons: a fold or a failure after the surface passed
    the wrinkle onset is 'past the wrinkle onset' (the refinement check would compare two
    meshes' shortest waves); before it, the march's own kind."""
    from types import SimpleNamespace

    def stop(kind, wrinkle):
        return sm._stop(SimpleNamespace(stop_kind=kind, eps_wrinkle=wrinkle), "arclength")

    assert stop("fold", 0.43) == stop("inverted element", 0.43) == "past the wrinkle onset"
    assert stop("solver failure", 0.43) == "past the wrinkle onset"
    assert stop("fold", np.nan) == "fold (not checked)"
    assert stop("inverted element", np.nan) == "inverted element"
    assert stop("completed", 0.43) == "end of range"


def _peaks():
    import resource

    return sm.peak_memory_MB(), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def test_a_task_s_peak_memory_is_its_own_not_its_parent_s():
    """Consistency check: a process spawned from a parent holding 480 MB: ``ru_maxrss`` counts
    the parent's pages it mapped before ``exec`` (measured 539 MB), ``VmHWM`` does not (81
    MB)."""
    from concurrent.futures import ProcessPoolExecutor

    big = np.ones(60_000_000)
    with ProcessPoolExecutor(1, max_tasks_per_child=1) as pool:
        own, inherited = pool.submit(_peaks).result()
    assert big.sum() == 60_000_000 and own < 250 < 400 < inherited


@pytest.mark.slow
def test_a_map_in_a_power_law(tmp_path, capsys):
    """Consistency check: the map in a power law marches each point in it (its crease
    onset the power law's, 0.51 at ``h = 0.16``, not the Newtonian 0.385), its scales are
    the one-way level's (``V2`` and the series' error NaN: they rest on superposition), its
    meta names the flow index (a Newtonian map's does not), and ``skfsi stability-map
    --flow-index`` is that map (its cached point)."""
    from skfsi.questions.reach import stability_map
    from skfsi.rheology import PowerLaw

    law = PowerLaw(0.6)
    smap = stability_map([0.6], loads=["poiseuille"], marches=["arclength"], h=0.16,
                         check=False, workers=1, medium=law)
    (point,) = smap.points
    row = next(s for s in smap.scales if s.load == "poiseuille")
    assert 0.48 < point.eps_crease < 0.54 < point.eps_wrinkle <= point.eps_reached
    assert row.V0 == one_way(0.6, h=0.16, medium=law).V0 and np.isnan(row.V2)
    assert smap.meta["flow_index"] == 0.6
    assert main(["stability-map", "--alpha", "0.6", "--loads", "poiseuille", "--marches",
                 "arclength", "--no-check", "--h", "0.16", "--workers", "1", "--quiet",
                 "--json", "--flow-index", "0.6"]) == 0
    (out,) = json.loads(capsys.readouterr().out.replace("NaN", "null"))
    assert out["eps_reached"] == point.eps_reached
