"""Each study runs with quick=True and gives the number it is about; ``skfsi study``
writes its figure and data."""

import json

import numpy as np
import pytest

from skfsi.cli import main
from skfsi.studies import FIGURES, load


def test_rigid_convergence_quick():
    study = load("rigid_convergence")
    data = study.run(quick=True)
    e = data["alpha"][0.6]
    assert 2.7 < e["K"]["order"] < 5.5
    assert e["K"]["error_default"] < 1e-5 and e["V_hat"]["error_default"] < 1e-6
    assert study.plot(data) is not None


def test_wall_factors_quick():
    study = load("wall_factors")
    data = study.run(quick=True)
    assert data["alpha"][int(np.argmax(data["V_tilde"]))] == pytest.approx(0.4)
    assert np.all(np.diff(data["K"]) > 0) and np.all(np.diff(data["V_hat"]) < 0)
    assert study.plot(data) is not None


def test_phase_diagram_quick():
    study = load("phase_diagram")
    data = study.run(quick=True)
    assert data.f_critical[1] == pytest.approx(-39.2, abs=0.3)      # alpha = 0.6
    assert np.all(np.diff(data.f_critical) > 0)
    assert study.plot(data) is not None


def test_stress_range_quick():
    study = load("stress_range")
    data = study.run(quick=True)
    f, smin, smax = data["f"], data["min"], data["max"]
    # pinned particle (f = -107.7): clockwise shear dominates the upper half
    i = np.argmin(np.abs(f + 110))
    assert smin[i] < -10 and smax[i] < 0.05 * abs(smin[i])
    # envelopes of functions linear in f: the maximum is convex, the minimum concave
    assert np.all(np.diff(smax, 2) >= -1e-9) and np.all(np.diff(smin, 2) <= 1e-9)
    assert study.plot(data) is not None


def test_first_order_flow_quick():
    study = load("first_order_flow")
    data = study.run(quick=True)
    rows = {r["f"]: r for r in data["rows"]}
    assert rows[100.3]["recirculation"] and not rows[-39.3]["recirculation"]
    assert not rows[-107.7]["recirculation"]
    assert all(abs(r["V1"]) < 1e-4 for r in data["rows"])
    assert study.plot(data) is not None


def test_ale_departure_quick():
    study = load("ale_departure")
    data = study.run(quick=True)
    assert 1.8 < data["slope_V"] < 2.3 and 1.8 < data["slope_u"] < 2.3
    assert study.plot(data) is not None


def test_every_study_is_tested_here():
    import inspect
    import sys

    tested = {name.removeprefix("test_").removesuffix("_quick")
              for name, _ in inspect.getmembers(sys.modules[__name__], inspect.isfunction)}
    assert set(FIGURES) <= tested


def test_the_study_command(tmp_path, capsys):
    """``--list`` names every study with its figure; a run writes the figure as PNG and PDF
    and the data as JSON into ``--out``, with a progress line and the wall time; an
    unknown name is a one-line error before anything runs."""
    assert main(["study", "--list"]) == 0
    listing = capsys.readouterr().out
    assert all(name in listing and FIGURES[name] in listing for name in FIGURES)
    assert main(["study", "wall_factors", "--quick", "--out", str(tmp_path / "figs")]) == 0
    err = capsys.readouterr().err
    assert "[1/1] wall_factors" in err and " s -> " in err
    files = sorted(p.name for p in (tmp_path / "figs").iterdir())
    assert files == ["wall_factors.json", "wall_factors.pdf", "wall_factors.png"]
    data = json.loads((tmp_path / "figs" / "wall_factors.json").read_text())
    assert data["alpha"][2] == pytest.approx(0.4) and len(data["K"]) == 5
    assert main(["study", "no_such_study"]) == 2
    assert "unknown study 'no_such_study'" in capsys.readouterr().err
