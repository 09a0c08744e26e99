"""Each study runs with quick=True and gives the number it is about."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

STUDIES = Path(__file__).resolve().parent.parent / "studies"


def load(name):
    spec = importlib.util.spec_from_file_location(name, STUDIES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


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
