"""Sweeps (:mod:`skfsi.sweep`): serial, pool and Dask give one table; interrupted sweeps
resume; failed points are rows."""

import csv
import importlib
import importlib.util

import pytest

from skfsi.cli.app import main

sw = importlib.import_module("skfsi.questions.sweeps")     # skfsi.sweep is the function

H = 0.15
ALPHAS, FS, EPS = (0.3, 0.5), (-5.0, 0.0, 5.0), (0.05, 0.1)


def _table(rows):
    """The rows without their wall times."""
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


def test_serial_pool_and_dask_give_the_same_table(tmp_path):
    """Consistency check: one process, a pool and Dask give the same table."""
    dd = pytest.importorskip("distributed")
    tasks = {k: sw.grid("second-order", ALPHAS, FS, EPS, h=H, cache=tmp_path / k)
             for k in ("serial", "pool", "dask")}
    serial = sw.sweep(tasks["serial"], workers=1)
    pool = sw.sweep(tasks["pool"], workers=2)
    with dd.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                         dashboard_address=None) as cluster, dd.Client(cluster) as client:
        dask = sw.sweep(tasks["dask"], dask=client)
    assert len(serial) == len(ALPHAS) * len(FS) * len(EPS)
    assert _table(serial) == _table(pool) == _table(dask)
    assert all(r["stop"] == "ok" for r in serial)
    r = serial[0]
    assert (r["alpha"], r["f"], r["eps"]) == (0.3, -5.0, 0.05)
    assert r["V"] == pytest.approx(r["V0"] + 0.05**2 * r["V2"])


def test_an_interrupted_sweep_resumes_without_recomputing(tmp_path, monkeypatch):
    """Consistency check: killed in its second task (one alpha each), the sweep kept the first
    task's points; run again, it solves only the second."""
    solved = []
    real = sw._solve

    def killed(level, alpha, h, points):
        if alpha == 0.5:
            raise KeyboardInterrupt
        solved.append(alpha)
        return real(level, alpha, h, points)

    tasks = sw.grid("rigid", ALPHAS, FS, h=H, cache=tmp_path)
    monkeypatch.setattr(sw, "_solve", killed)
    with pytest.raises(KeyboardInterrupt):
        sw.sweep(tasks, workers=1)
    monkeypatch.setattr(sw, "_solve", lambda *a: (solved.append(a[1]), real(*a))[1])
    rows = sw.sweep(tasks, workers=1)
    assert solved == [0.3, 0.5] and len(rows) == 6
    again = sw.sweep(tasks, workers=1)
    assert solved == [0.3, 0.5] and _table(again) == _table(rows)


def test_a_failed_point_is_a_row_with_its_reason(tmp_path):
    """Consistency check: a point that fails (a mesh too fine to make) is a row that says
    why; the sweep goes on."""
    rows = sw.sweep(sw.grid("one-way", [0.4], [5.0], poiseuille=0.0, h=1e-3, cache=tmp_path),
                    workers=1)
    assert len(rows) == 1 and rows[0]["stop"] == sw.PointStop.FAILED
    assert "h (mesh size)" in rows[0]["reason"]


def test_the_one_way_level_without_flow_is_the_second_orders_leading_term(tmp_path):
    """Independent route (the second order's ``V0`` and ``u0`` on the same mesh): the one-way
    level sedimenting without flow (``V1 = 0`` by symmetry) gives ``V = V0`` and the shape
    ``eps u0`` of the second order's leading order."""
    def rows(level):
        return sw.sweep(sw.grid(level, [0.4], [5.0], [0.1], poiseuille=0.0, h=H,
                                cache=tmp_path), workers=1)[0]

    one, second = rows("one-way"), rows("second-order")
    assert one["stop"] == "ok" and one["V1"] == 0.0
    assert one["V"] == pytest.approx(second["V0"], rel=1e-12)
    assert one["u_r_front"] == pytest.approx(0.1 * second["u0_r_front"], rel=1e-9)
    assert one["u_r_rear"] == pytest.approx(0.1 * second["u0_r_rear"], rel=1e-9)


def test_bad_grids():
    """Consistency check: an unknown level, negative eps and no drive are refused."""
    for kw, msg in ((dict(level="fem"), "level must be one of"),
                    (dict(eps=[-0.1]), "eps must be positive"),
                    (dict(fs=[0.0], poiseuille=0.0), "no drive")):
        with pytest.raises(ValueError, match=msg):
            sw.grid(**{"level": "rigid", "alphas": [0.4], **kw})


def test_cli_sweep_writes_a_tidy_csv(tmp_path, monkeypatch, capsys):
    """Consistency check: ``skfsi sweep`` writes one row per point with the inputs first, CSV or
    Parquet."""
    monkeypatch.setattr(sw, "points_dir", lambda: tmp_path / "points")
    out = tmp_path / "t.csv"
    assert main(["sweep", "--level", "rigid", "--alpha", "0.3:0.5:2", "--f=-5,5", "--h",
                 str(H), "--workers", "1", "--out", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert [list(rows[0])[:7]] == [["level", "alpha", "f", "eps", "poiseuille", "h", "stop"]]
    assert len(rows) == 4 and {"V0", "V", "K", "D", "seconds"} <= set(rows[0])
    assert "4 points (0 not ok)" in capsys.readouterr().out
    parquet = ["sweep", "--level", "rigid", "--alpha", "0.3", "--out",
               str(tmp_path / "x.parquet"), "--workers", "1", "--h", str(H)]
    if importlib.util.find_spec("pyarrow") is None:
        assert main(parquet) == 2 and "needs pyarrow" in capsys.readouterr().err
    else:
        assert main(parquet) == 0 and (tmp_path / "x.parquet").is_file()


def test_an_ale_row_does_not_depend_on_the_other_eps_of_its_march(tmp_path):
    """Consistency check (the output schedule must not matter): the ALE points of one
    ``alpha`` share one march; the row at eps 0.2 from a march to 0.05, 0.1, 0.2 equals the
    row of a march to 0.2 alone: velocity and the contour's deformation to 1e-8 of
    themselves (measured: identical)."""
    rows = {}
    for name, eps in (("all", (0.05, 0.1, 0.2)), ("one", (0.2,))):
        tasks = sw.grid("ale", [0.5], (0.0,), eps, h=0.25, cache=tmp_path / name)
        assert len(tasks) == 1
        rows[name] = sw.sweep(tasks, workers=1)[-1]
    a, b = rows["all"], rows["one"]
    assert a["stop"] == b["stop"] == "ok" and a["eps"] == b["eps"] == 0.2
    assert a["V"] == pytest.approx(b["V"], rel=1e-8)
    assert a["deformation_cvx"] == pytest.approx(b["deformation_cvx"], rel=1e-8)


def test_a_power_law_sweep_carries_its_flow_index(tmp_path):
    """Consistency check: a sweep in a power law is its level's answer in that law (the
    one-way level's ``V0`` is ``one_way(medium=...)``'s), each row with its ``flow_index``
    (a Newtonian row has none: its key and columns are the ones it had), cached under its
    own key; a level that needs a Newtonian fluid refuses in one line."""
    from skfsi.levels.oneway import one_way
    from skfsi.rheology import PowerLaw

    rows = sw.sweep(sw.grid("one-way", [0.5], [0.0], [0.1], h=H, cache=tmp_path,
                            flow_index=0.6), workers=1)
    newtonian = sw.sweep(sw.grid("one-way", [0.5], [0.0], [0.1], h=H, cache=tmp_path),
                         workers=1)
    assert rows[0]["flow_index"] == 0.6 and "flow_index" not in newtonian[0]
    assert rows[0]["V0"] == one_way(0.5, eps=0.1, h=H, medium=PowerLaw(0.6)).V0
    assert rows[0]["V0"] != newtonian[0]["V0"]
    with pytest.raises(ValueError, match="needs a Newtonian fluid"):
        sw.grid("second-order", [0.5], h=H, cache=tmp_path, flow_index=0.6)
