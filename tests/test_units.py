"""Physical quantities to (alpha, eps, f) and back (:mod:`skfsi.units`)."""

import math

import pytest

from skfsi.units import physical, ureg

BASE = dict(tube_radius="50um", particle_radius="30um", viscosity="1 mPa*s",
            shear_modulus="2 kPa")


def test_the_issue_example_by_hand():
    """Independent route (a hand calculation): 1 uL/min through a 50 um tube: U_c = 2 Q / (pi
    rho0^2) = 4.244 mm/s; eps = mu_f U_c / (mu_s rho0) = 4.244e-5."""
    p = physical(**BASE, flow_rate="1 uL/min")
    U_c = 2 * (1e-9 / 60) / (math.pi * 50e-6**2)
    assert p.alpha == pytest.approx(0.6) and p.f == 0 and p.poiseuille == 1
    assert p.speed_scale == pytest.approx(U_c, rel=1e-12)
    assert p.eps == pytest.approx(1e-3 * U_c / (2e3 * 50e-6), rel=1e-12)
    assert p.velocity(0.5) == pytest.approx(0.5 * U_c)
    assert p.length(0.1) == pytest.approx(5e-6) and p.stress(2.0) == pytest.approx(
        2 * 1e-3 * U_c / 50e-6)


def test_every_drive_and_unit_spelling_gives_the_same_problem():
    """Independent route (the drive by hand in SI units): every drive and unit spelling gives the
    same eps."""
    Q = 1e-9 / 60
    U_c = 2 * Q / (math.pi * 50e-6**2)
    drives = [{"flow_rate": "1 uL/min"}, {"flow_rate": ureg.Quantity(Q, "m^3/s")},
              {"mean_speed": f"{U_c / 2} m/s"}, {"centreline_speed": f"{U_c * 1e3} mm/s"},
              {"pressure_gradient": f"{4 * 1e-3 * U_c / 50e-6**2} Pa/m"}]
    eps = [physical(**BASE, **d).eps for d in drives]
    assert max(eps) - min(eps) < 1e-12 * eps[0]
    young = physical(**{**BASE, "shear_modulus": None}, youngs_modulus="6 kPa",
                     flow_rate="1 uL/min")
    assert young.eps == pytest.approx(eps[0], rel=1e-12)


def test_body_force_with_and_without_flow():
    """Independent route (the formula by hand): f = Delta rho g rho0^2 / (mu_f U_c); an applied
    force F over the volume is the same density; without a flow the body force sets the speed
    scale and f = +-1."""
    p = physical(**BASE, flow_rate="1 uL/min", density_difference="50 kg/m^3")
    b = 50 * 9.80665
    assert p.f == pytest.approx(b * 50e-6**2 / (1e-3 * p.speed_scale), rel=1e-12)
    F = b * 4 / 3 * math.pi * 30e-6**3
    assert physical(**BASE, flow_rate="1 uL/min", force=f"{F} N").f == pytest.approx(p.f)
    sed = physical(**BASE, density_difference="50 kg/m^3", g="-9.81 m/s^2")
    assert sed.poiseuille == 0 and sed.f == pytest.approx(-1)
    assert sed.speed_scale == pytest.approx(50 * 9.81 * 50e-6**2 / 1e-3)


@pytest.mark.parametrize("change, message", [
    ({"flow_rate": "1 Pa"}, "flow rate must have the dimension"),
    ({"flow_rate": "-1 uL/min"}, "flow rate must be positive"),
    ({"particle_radius": "60 um", "flow_rate": "1 uL/min"}, "must be narrower than the tube"),
    ({"shear_modulus": "-2 kPa", "flow_rate": "1 uL/min"}, "shear modulus must be positive"),
    ({"viscosity": "1 kPa", "flow_rate": "1 uL/min"}, "viscosity must have the dimension"),
    ({"tube_radius": "50", "flow_rate": "1 uL/min"}, "tube radius must have the dimension"),
    ({"tube_radius": "50 blah", "flow_rate": "1 uL/min"}, "tube radius: cannot read"),
    ({"flow_rate": "1 uL/min", "mean_speed": "1 mm/s"}, "at most one drive"),
    ({}, "give a drive"),
    ({"flow_rate": "1 uL/min", "youngs_modulus": "1 kPa"}, "one of shear modulus"),
    ({"flow_rate": "1 uL/min", "force": "1 nN", "density_difference": "1 kg/m^3"},
     "not both"),
])
def test_bad_input_is_a_one_line_error_that_names_the_quantity(change, message):
    """Consistency check: bad quantities are one-line errors naming them."""
    with pytest.raises(ValueError, match=message) as err:
        physical(**{**BASE, **change})
    assert "\n" not in str(err.value)


def test_quantities_mix_with_the_users_own():
    """Consistency check: the package parses with pint's application registry (made with
    pint's definition cache when nothing had used it), so its quantities and the user's
    ``pint.get_application_registry()`` quantities combine."""
    import pint

    from skfsi.units import quantity, registry

    theirs = pint.get_application_registry().Quantity("3 um")
    assert registry().get() is pint.get_application_registry().get()
    assert (quantity("tube radius", "2 um") + theirs).to("um").magnitude == pytest.approx(5)
    assert quantity("tube radius", theirs).to("m").magnitude == pytest.approx(3e-6)


def test_a_power_law_medium_sets_its_own_scales():
    """Independent route (the power-law Poiseuille flow's closed forms, by quadrature in
    ``tests/test_rheology.py``): the centre-line speed from the flow rate, the mean speed
    and the pressure gradient agree; the viscosity scale is ``K (U_c / rho0)^(n-1)``, so
    ``eps = K (U_c / rho0)^n / mu_s``; without a flow the body force's speed makes ``f = 1``;
    a medium of index 1 is the Newtonian problem of its viscosity, bit for bit."""
    from skfsi.rheology import Medium, flow_rate, pressure_gradient

    n, K, R = 0.6, 0.4057, 10e-6
    law = Medium("power law", n, K)
    by_q = physical("10um", "5um", medium=law, shear_modulus="1 kPa", flow_rate="0.04 uL/s")
    U = by_q.speed_scale
    Q = 0.04e-9
    assert U == pytest.approx(Q / (R**2 * flow_rate(n)), rel=1e-12)
    by_mean = physical("10um", "5um", medium=law, shear_modulus="1 kPa",
                       mean_speed=f"{Q / (math.pi * R**2)} m/s")
    G = -pressure_gradient(n) * K * (U / R) ** n / R
    by_g = physical("10um", "5um", medium=law, shear_modulus="1 kPa",
                    pressure_gradient=f"{G} Pa/m")
    assert by_mean.speed_scale == pytest.approx(U, rel=1e-12)
    assert by_g.speed_scale == pytest.approx(U, rel=1e-12)
    assert by_q.eps == pytest.approx(K * (U / R) ** n / 1e3, rel=1e-12)
    settling = physical("10um", "5um", medium=law, shear_modulus="1 kPa",
                        density_difference="50 kg/m^3")
    assert settling.f == pytest.approx(1.0, rel=1e-12) and settling.poiseuille == 0
    assert by_q.summary()["medium"]["flow_index"] == n
    newtonian = physical("10um", "5um", "15 mPa*s", shear_modulus="1 kPa", flow_rate="0.04 uL/s")
    assert physical("10um", "5um", medium=Medium("m", 1.0, 0.015), shear_modulus="1 kPa",
                    flow_rate="0.04 uL/s") == newtonian
    with pytest.raises(ValueError, match="viscosity or its medium"):
        physical("10um", "5um", "15 mPa*s", medium=law, shear_modulus="1 kPa",
                 flow_rate="0.04 uL/s")
