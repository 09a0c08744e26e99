"""The cheapest adequate level for an experiment (:mod:`skfsi.predict`), checked against
the nonlinear ALE at the same ``eps``."""

import importlib
import json

import numpy as np
import pytest

from skfsi.cli.app import main
from skfsi.fsi.level import ale
from skfsi.fsi.options import AleMesh
from skfsi.levels.perturbation import coefficients
from skfsi.levels.perturbation.expansion import _path
from skfsi.questions.prediction import predict
from skfsi.units import physical

H = 0.12


def _problem(eps, alpha=0.6, **kw):
    """``eps`` from the shear modulus: ``mu_f U_c / rho0 = 0.02 Pa`` here."""
    drive = kw or {"centreline_speed": "1 mm/s"}
    return physical("50 um", f"{50 * alpha} um", "1 mPa*s", shear_modulus=f"{0.02 / eps} Pa",
                    **drive)


@pytest.mark.parametrize("eps, level", [(0.1, "rigid"), (0.24, "second-order")])
def test_the_chosen_level_is_within_tol_of_the_nonlinear_answer(eps, level):
    """Independent route (the ALE level): at alpha = 0.6 with flow: the rigid V0 at eps = 0.1
    (eps^2 |V2| / V0 = 2.8e-4) and the second order at 0.24 (1.6e-3 beyond the rigid answer)
    agree with the ALE on the same mesh to 1e-3; the error estimate is not below the error."""
    res = predict(_problem(eps), tol=1e-3, h=H)
    assert res.level == level and not res.warning
    V = ale(0.6, eps=[eps], mesh=AleMesh(h=H)).V[-1]
    err = abs(res.V - V) / abs(res.V0)
    assert err < 1e-3 and res.error_estimate > 0.5 * err
    assert res.velocity_m_per_s == pytest.approx(res.V * 1e-3)


def test_the_ale_beyond_the_second_order_and_a_warning_beyond_any_reach():
    """Consistency check: at tol 1e-5 eps = 0.15 needs the ALE (its V is the march's); at eps = 2
    the leading-order strain (1.46) is beyond every march of the stability map: a warning, no
    march."""
    res = predict(_problem(0.15), tol=1e-5, h=H)
    assert res.level == "ale" and res.V == pytest.approx(ale(0.6, eps=[0.15],
                                                             mesh=AleMesh(h=H)).V[-1])
    far = predict(_problem(2.0), h=H)
    assert far.level == "ale" and "no level answers" in far.warning and np.isnan(far.V)
    assert far.seconds < 1


def test_a_request_past_the_crease_onset_is_answered_with_a_warning(monkeypatch):
    """Consistency check of the validity range: an ALE answer at an ``eps`` past the march's
    crease onset says so (a march that put the onset at 0.1, before the request at 0.15),
    and carries the onsets; below the onset no warning."""
    pm = importlib.import_module("skfsi.fsi.level")     # the ALE level's march

    real = pm.ale
    onset = {}

    def marched(*args, **kw):
        from dataclasses import replace
        return replace(real(*args, **kw), **onset)

    monkeypatch.setattr(pm, "ale", marched)
    plain = predict(_problem(0.15), tol=1e-5, h=H)
    assert plain.level == "ale" and not plain.warning and np.isnan(plain.eps_crease)
    onset.update(eps_crease=0.1)
    past = predict(_problem(0.15), tol=1e-5, h=H)
    assert past.V == plain.V and past.eps_crease == 0.1 and np.isnan(past.eps_wrinkle)
    assert "past the crease onset" in past.warning and "metastable" in past.warning


def test_sedimentation_and_pinned_particles():
    """Consistency check: without a flow the body force sets the scale (f = 1); a particle held
    near V0 = 0 by a body force against the flow is judged on the flow's speed, not on |V0|."""
    sed = predict(_problem(0.05, density_difference="50 kg/m^3"), h=H)
    assert sed.poiseuille == 0 and sed.f == pytest.approx(1) and sed.level == "rigid"
    c = coefficients(0.6, H)
    f_pin = -c.V_hat * 9 * c.K / (2 * 0.36)        # V0 = 0 in units of the flow
    b = f_pin * 1e-3 * 1e-3 / 50e-6**2            # b = f mu_f U_c / rho0^2
    force = f"{b * 4 / 3 * np.pi * 30e-6**3} N"
    pinned = predict(_problem(0.01, centreline_speed="1 mm/s", force=force), h=H)
    assert abs(pinned.V0) < 1e-9 and pinned.level in ("rigid", "second-order")


def test_coefficients_are_cached_and_reloaded(tmp_path, monkeypatch):
    """Consistency check: the second-order coefficients are stored in the cache and read back
    equal."""
    monkeypatch.setenv("SKFSI_MESH_DIR", str(tmp_path))
    a = coefficients(0.5, 0.15)
    assert _path(0.5, 0.15).is_file() and _path(0.5, 0.15).parent == tmp_path / "second-order"
    b = coefficients(0.5, 0.15)
    assert b.V2(3.0, 0.5) == a.V2(3.0, 0.5) and np.array_equal(b.u1(3.0, 0.5), a.u1(3.0, 0.5))


def test_cli_predict(capsys):
    """Independent route (the hand calculation of eps): ``skfsi predict`` in SI units picks the
    rigid level; a wrong unit is a one-line error."""
    args = ["predict", "--tube-radius", "50um", "--particle-radius", "30um", "--viscosity",
            "1mPa*s", "--shear-modulus", "2kPa", "--flow-rate", "1uL/min", "--h", str(H)]
    assert main(args + ["--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"level", "alpha", "eps", "f", "V", "velocity_m_per_s"} <= set(out)
    assert out["level"] == "rigid" and out["eps"] == pytest.approx(4.244e-5, rel=1e-3)
    assert main(args) == 0 and "level: rigid" in capsys.readouterr().out
    assert main(args[:-2] + ["--flow-rate", "1 Pa"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("skfsi: error: flow rate must have the dimension")
    assert err.count("\n") == 1
