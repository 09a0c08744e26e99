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
