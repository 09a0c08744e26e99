"""The short-wave interface check: Biot's limit, the rest state, and a computed state."""

import numpy as np
import pytest
from scipy.optimize import brentq

from skfsi.ale import ale
from skfsi.stability import interface_symbol, lopatinskii


def test_rest_state_is_one_and_approached_continuously():
    assert lopatinskii(1.0, 0.0, 1.0) == pytest.approx(1.0)
    assert lopatinskii(1 + 1e-6, 1e-6, 1 - 1e-6) == pytest.approx(1.0, abs=1e-5)


def test_biot_surface_instability_of_a_compressed_half_space():
    """Without shear the fluid drops out: the zero is Biot's critical stretch 0.5437 for an
    incompressible neo-Hookean half-space in plane-strain compression (Biot 1963)."""
    def D(stretch):
        return lopatinskii(stretch**2, 0.0, stretch**-2)

    assert abs(D(0.7).imag) < 1e-12 and D(0.7).real > 0 and D(0.5).real < 0
    assert brentq(lambda s: D(s).real, 0.5, 0.7, xtol=1e-10) == pytest.approx(0.5437, abs=1e-4)
    assert D(1.3).real > 0   # extension does not destabilise


def test_the_symbol_does_not_depend_on_the_tangent_orientation():
    """Reversing ``x`` flips the sign of ``B_xy`` and conjugates the determinant."""
    a, b = lopatinskii(0.7, 0.6, 1.8), lopatinskii(0.7, -0.6, 1.8)
    assert a == pytest.approx(np.conj(b))


def test_interface_symbol_of_a_computed_state():
    """At alpha = 0.6 the surface behind the equator is compressed along the meridian and
    sheared, and |D| falls from 1 as eps grows, there and not at the poles."""
    r = ale(0.6, eps=[0.1, 0.25], h=0.12)
    s1, s2 = (interface_symbol(r.system, y) for y in r.states)
    assert s1.theta.min() < 5 and s1.theta.max() > 175
    assert 1 > s1.min_abs > s2.min_abs > 0.5
    assert 90 < s2.theta_min < 130
