"""The carrier fluid's laws, the power-law Poiseuille flow and the media by name
(:mod:`skfsi.rheology`)."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from skfsi import rheology
from skfsi.rheology import Medium, Newtonian, PowerLaw, medium


@pytest.mark.parametrize("n", [0.5, 0.6039, 0.8, 1.0, 1.3])
def test_the_power_law_poiseuille_flow_solves_the_momentum_balance(n):
    """Independent route: the axial momentum balance integrated by quadrature. With the
    pressure gradient ``G`` the shear stress is ``-G r / 2``, the shear rate ``|du/dr|`` is
    ``(|G| r / 2)^(1/n)`` and ``u(r)`` is its integral from ``r`` to 1; with
    ``pressure_gradient(n)`` that is the closed form ``1 - r^((n + 1) / n)`` to 1e-12, its
    centre-line speed 1, and ``2 pi int u r dr`` is ``flow_rate(n)`` (to the quadrature's
    1e-10); at ``n = 1`` the Newtonian ``1 - r^2``, ``-4`` and ``pi / 2``."""
    G = rheology.pressure_gradient(n)
    for r in (0.0, 0.3, 0.7, 0.95):
        u, _ = quad(lambda s: (abs(G) * s / 2) ** (1 / n), r, 1.0, epsabs=1e-14, epsrel=1e-13)
        assert u == pytest.approx(rheology.poiseuille_profile(n, r), abs=1e-12)
    Q, _ = quad(lambda r: 2 * math.pi * r * rheology.poiseuille_profile(n, r), 0, 1,
                epsabs=1e-14)
    assert Q == pytest.approx(rheology.flow_rate(n), rel=1e-10)
    if n == 1.0:
        assert (G, rheology.flow_rate(n)) == (-4.0, pytest.approx(math.pi / 2))
        assert rheology.centre_line_speed(1e-12, 1e-5) == pytest.approx(
            2e-12 / (math.pi * 1e-10))


def test_the_centre_line_speed_carries_the_flow_rate():
    """Consistency check: the flow rate is ``U_c rho0^2 flow_rate(n)`` with ``U_c`` from
    ``centre_line_speed(Q, rho0, n)`` (the tube-unit flow rate scaled back)."""
    for n in (0.5, 0.6039, 1.0):
        U = rheology.centre_line_speed(4e-11, 10.94e-6, n)
        assert U * (10.94e-6) ** 2 * rheology.flow_rate(n) == pytest.approx(4e-11, rel=1e-14)


@pytest.mark.parametrize("law", [PowerLaw(0.6), PowerLaw(0.5, 1e-2), PowerLaw(1.4),
                                 Newtonian()])
def test_the_viscosity_s_derivative_is_exact(law):
    """Consistency check (Taylor): ``eta(g2 + h) - eta(g2) - h eta'(g2)`` falls as ``h^2``
    (the ratio at ``h`` and ``h / 2`` is 4 within 1 %, the step a fraction ``h`` of ``g2 +
    delta^2``), from the axis (``g2 = 0``) to fast shear."""
    g2 = np.array([0.0, 1e-4, 0.3, 2.0, 40.0])
    base = g2 + getattr(law, "delta", 1.0) ** 2
    err = [np.abs(law.viscosity(g2 + h * base) - law.viscosity(g2)
                  - h * base * law.dviscosity(g2)) for h in (1e-2, 5e-3)]
    if isinstance(law, Newtonian):
        assert not np.any(err[0]) and np.all(law.viscosity(g2) == 1)
        return
    assert np.allclose(err[0] / err[1], 4.0, rtol=1e-2)


def test_the_regularisation_is_felt_only_where_the_shear_rate_vanishes():
    """Consistency check: ``eta = g^(n-1) (1 + O(delta^2 / g^2))`` (relative 1e-6 at ``g =
    1e3 delta``), finite at ``g = 0`` (``delta^(n-1)``)."""
    law = PowerLaw(0.6, 1e-3)
    g = np.array([1.0, 10.0])
    assert law.viscosity(g**2) == pytest.approx(g ** (0.6 - 1), rel=1e-6)
    assert law.viscosity(0.0) == pytest.approx(1e-3 ** -0.4)


def test_media_by_name_are_dclab_s():
    """Independent route: dclab's ``get_viscosity`` (its own code) is ``K g^(n-1)`` from this
    module's ``K`` and ``n`` at the shear rate of the square channel each of dclab's models
    uses, to 1e-12, for every MC-PBS buffer and model, and water by Kestin et al. (dclab's
    two MC-PBS models take the wall shear rate ``8 Q / W^3 (c + 0.2121 / n)`` with ``c =
    0.6671``, Büyükurgancı, and ``0.6771``, Herold.)"""
    dclab_visc = pytest.importorskip("dclab.features.emodulus.viscosity")
    for name in rheology.MC_PBS:
        for model in ("buyukurganci-2022", "herold-2017"):
            if model == "herold-2017" and name == "0.83% MC-PBS":
                continue
            c = 0.6671 if model == "buyukurganci-2022" else 0.6771
            for T in (22.0, 23.0, 25.0):
                m = medium(name, T, model)
                for width, flow in ((20.0, 0.04), (30.0, 0.16)):
                    g = 8 * flow / (width * 1e-3) ** 3 * (c + 0.2121 / m.flow_index)
                    theirs = dclab_visc.get_viscosity(name, width, flow, T, model)
                    assert m.viscosity(g) * 1e3 == pytest.approx(theirs, rel=1e-12)
    for T in (4.0, 23.0, 37.0):
        w = medium("water", T)
        assert w.flow_index == 1 and w.consistency * 1e3 == pytest.approx(
            dclab_visc.get_viscosity("water", temperature=T), rel=1e-12)
    m = medium("CellCarrier B", 23.0)
    assert m.name == "0.59% MC-PBS" and 0.5 < m.flow_index < 0.7
    assert m.as_dict() == {"name": "0.59% MC-PBS", "flow_index": m.flow_index,
                           "consistency": m.consistency, "temperature": 23.0,
                           "model": "buyukurganci-2022"}
    assert isinstance(m.law(), PowerLaw) and isinstance(w.law(), Newtonian)


@pytest.mark.parametrize("call, message", [
    (lambda: medium("ketchup", 23.0), "unknown medium"),
    (lambda: medium("0.49% MC-PBS", 40.0), "holds from 22 to 37"),
    (lambda: medium("0.59% MC-PBS", 30.0, "herold-2017"), "holds from 18 to 26"),
    (lambda: medium("0.83% MC-PBS", 23.0, "herold-2017"), "has no 0.83% MC-PBS"),
    (lambda: medium("0.49% MC-PBS", 23.0, "carreau"), "unknown viscosity model"),
    (lambda: medium("water", 45.0), "holds from 0 to 40"),
    (lambda: PowerLaw(0.0), "PowerLaw.flow_index"),
    (lambda: PowerLaw(0.6, delta=-1.0), "PowerLaw.delta"),
    (lambda: Medium("x", 0.6, -1.0), "Medium.consistency"),
    (lambda: rheology.flow_rate(2.5), "flow index n"),
])
def test_bad_input_is_a_one_line_error(call, message):
    """Consistency check: an unknown medium or model, a temperature outside the model's
    range, a flow index outside (0, 2), a negative regularisation or consistency."""
    with pytest.raises(ValueError, match=message) as err:
        call()
    assert "\n" not in str(err.value)
