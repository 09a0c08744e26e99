"""The inverse problem (:mod:`skfsi.fit`): forward ALE states at known eps, recovered."""

import json

import numpy as np
import pytest

from skfsi.cli.app import main
from skfsi.contour import surface_measures
from skfsi.fsi.level import ale
from skfsi.fsi.options import AleMesh
from skfsi.questions.inverse import fit
from skfsi.units import physical

H = 0.12
EXPERIMENT = dict(viscosity="1 mPa*s", shear_modulus="1 Pa", centreline_speed="1 mm/s")


def _observed(alpha, eps):
    """Front displacement (m), aspect and velocity (m/s) of the ALE state at ``eps``."""
    r = ale(alpha, eps=[eps], mesh=AleMesh(h=H))
    m = surface_measures(alpha, r.theta, r.u_r[-1], r.u_theta[-1])
    return {"front": (r.u_r[-1][0] * 50e-6, 1e-9), "aspect": (m.aspect, 1e-4),
            "velocity": (r.V[-1] * 1e-3, 1e-10)}


def _problem(alpha):
    return physical("50 um", f"{50 * alpha} um", **EXPERIMENT)


@pytest.mark.parametrize("alpha, eps, model", [
    (0.6, 0.05, "second-order"), pytest.param(0.6, 0.25, "ale", marks=pytest.mark.slow),
    (0.2, 0.1, "second-order"),
    pytest.param(0.4, 0.05, "second-order", marks=pytest.mark.slow),
    pytest.param(0.4, 0.35, "ale", marks=pytest.mark.slow),
    pytest.param(0.2, 0.6, "ale", marks=pytest.mark.slow)])
def test_round_trip_recovers_eps_to_one_percent(alpha, eps, model):
    """Consistency check: small eps by the second order's closed form, large eps by the ALE table
    (measured: 0.05 -> 0.05004 / 0.05015 from the front / the aspect at alpha 0.6; 0.25 ->
    0.25000). The front and the combined estimate to 1 %; the aspect within its own propagated
    error: at small eps the particle's length hardly changes (front out, rear in), ``aspect -
    1`` is ``O(eps)`` and the second order's ``O(eps^2)`` error is ``O(eps)`` of it (0.04947
    at alpha 0.4, eps 0.05, against an error of 0.0076 for an aspect known to 1e-4)."""
    obs = _observed(alpha, eps)
    res = fit(_problem(alpha), {"front": obs["front"], "aspect": obs["aspect"]}, h=H)
    front, aspect = res.estimates
    assert front.model == aspect.model == model
    assert front.eps == pytest.approx(eps, rel=0.01)
    assert abs(aspect.eps - eps) < max(0.01 * eps, 2 * aspect.eps_sigma)
    assert res.eps == pytest.approx(eps, rel=0.01) and res.consistent
    assert res.shear_modulus_Pa == pytest.approx(1e-3 * 1e-3 / 50e-6 / res.eps)


def test_velocity_alone_at_small_eps():
    """Independent route (the ALE state, inverted by the second order's closed form) where
    the velocity hardly tells: at eps = 0.05, ``V0 - V`` is 5e-5 of ``V``, so the two levels'
    meshes must agree on ``V0`` to about 1e-6 for eps to 1 %. They do at h = 0.08 (measured
    0.18 %); at h = 0.12 the second order's standard mesh and the ALE's layered one differ
    by 5e-6 in ``V0`` and eps came out 2.1 % low."""
    h = 0.08
    r = ale(0.6, eps=[0.05], mesh=AleMesh(h=h))
    res = fit(_problem(0.6), {"velocity": (r.V[-1] * 1e-3, 1e-10)}, h=h)
    assert res.eps == pytest.approx(0.05, rel=0.01)


def test_disagreeing_observables_and_a_problem_without_a_flow():
    """Consistency check: the front of the state at ``eps = 0.05`` and the aspect of the one
    at 0.02 (both in the second order's range) are reported as disagreeing; a sedimenting
    particle has no flow to fit a velocity against."""
    front, aspect = _observed(0.6, 0.05)["front"], _observed(0.6, 0.02)["aspect"][0]
    res = fit(_problem(0.6), {"front": front, "aspect": (aspect, 1e-5)}, h=H)
    assert [e.model for e in res.estimates] == ["second-order", "second-order"]
    assert not res.consistent and "disagree" in res.message
    with pytest.raises(ValueError, match="needs a flow"):
        sed = physical("50 um", "30 um", "1 mPa*s", shear_modulus="1 Pa",
                       density_difference="50 kg/m^3")
        fit(sed, {"relative_velocity": (1.5, 0.01)}, h=H)


@pytest.mark.slow
def test_an_observable_past_the_tables_end_is_not_extrapolated():
    """Consistency check: a front displacement no state up to where the ALE march stopped
    reaches is refused, not extrapolated (builds the table: the march to its end)."""
    with pytest.raises(ValueError, match="not extrapolated"):
        fit(_problem(0.6), {"front": (20e-6, 1e-8)}, h=H)       # far past the fold


def test_the_first_root_of_an_observable_that_rises_and_falls():
    """Independent route (a closed form): closed form: an observable that rises and falls in
    ``eps`` (as the aspect does at alpha = 0.6, to 1.012 near ``eps = 0.3`` and down again) is
    reproduced at the smallest ``eps`` that gives it, though both ends of the range are below
    it (a bracket of the ends alone found no root); a value it never reaches has none."""
    from skfsi.questions.inverse import _root

    def g(eps, name):
        return np.sin(np.pi * eps)

    assert _root(g, "aspect", 0.5, 1.0) == pytest.approx(1 / 6, abs=1e-10)
    assert _root(g, "aspect", 1.5, 1.0) is None


def test_cli_fit(capsys):
    """Consistency check: ``skfsi fit --json`` returns eps from a front displacement; a value
    without error is refused."""
    args = ["fit", "--tube-radius", "50um", "--particle-radius", "30um", "--viscosity",
            "1mPa*s", "--centreline-speed", "1mm/s", "--front", "0.5um+-0.02um", "--h", str(H)]
    assert main(args + ["--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["eps"] == pytest.approx(0.0269, rel=0.01) and out["consistent"]
    assert main(args[:-4] + ["--front", "0.5um"]) == 2
    assert "VALUE+-ERROR" in capsys.readouterr().err


def test_predict_in_a_named_medium(capsys):
    """Consistency check: in a power-law medium (0.59 % MC-PBS at 23 degC, dclab's K and
    n) ``predict`` answers by the ALE in that law (its ``V`` the march's, its JSON with
    the medium); ``skfsi predict --medium`` is the same."""
    from skfsi.questions.prediction import predict
    from skfsi.rheology import medium

    mc = medium("0.59% MC-PBS", 23.0)
    problem = physical("10.94 um", "6 um", youngs_modulus="1.5 kPa", medium=mc,
                       flow_rate="0.04 uL/s")
    pred = predict(problem, h=0.16)
    march = ale(problem.alpha, eps=[problem.eps], mesh=AleMesh(h=0.16), medium=mc)
    assert pred.level == "ale" and pred.V == march.V[-1]
    assert pred.medium == mc.as_dict() and np.isnan(pred.V2)
    assert main(["predict", "--tube-radius", "10.94um", "--particle-radius", "6um",
                 "--medium", "0.59% MC-PBS", "--temperature", "23degC", "--youngs-modulus",
                 "1.5kPa", "--flow-rate", "0.04uL/s", "--h", "0.16", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["V"] == pred.V and out["medium"]["name"] == "0.59% MC-PBS"


@pytest.mark.slow
def test_fit_in_a_named_medium_recovers_the_modulus_predict_was_given():
    """Consistency check: ``fit`` of the deformation ``predict`` gives in a power-law medium
    recovers the modulus it was given to 1e-3 (the ALE table's splines; no second order)."""
    from skfsi.questions.prediction import predict
    from skfsi.rheology import medium

    setting = dict(medium=medium("0.59% MC-PBS", 23.0), flow_rate="0.04 uL/s")
    pred = predict(physical("10.94 um", "6 um", youngs_modulus="1.5 kPa", **setting), h=0.16)
    res = fit(physical("10.94 um", "6 um", youngs_modulus="1 kPa", **setting),
              {"deformation": (pred.shape["deformation_cvx"], 1e-4)}, h=0.16)
    assert res.estimates[0].model == "ale"
    assert 3 * res.shear_modulus_Pa == pytest.approx(1500.0, rel=1e-3)
