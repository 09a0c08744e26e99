"""The ALE's constitutive laws (:mod:`skfsi.fsi.laws`): the compressible neo-Hookean solid
against a manufactured finite-strain displacement (the solution and its loads:
:mod:`skfsi.studies.verification`), the generalized Newtonian fluid's exact derivative."""

import numpy as np
import pytest
from skfem import asm

from skfsi.fem.spaces import facet_basis
from skfsi.fsi.laws import fluid_flux, fluid_flux_derivative, fluid_state
from skfsi.fsi.solid import solve_solid
from skfsi.mesh.params import MeshParams
from skfsi.mesh.tube import INTERFACE, SOLID, build_mesh
from skfsi.rheology import Newtonian, PowerLaw
from skfsi.studies.verification import EPS, A, load_traction, manufactured


def test_finite_strain_manufactured_solution_converges():
    """Independent route (a manufactured solution at 14 % strain): third order in h, balanced
    loads, several Newton steps."""
    hs = np.array([0.2, 0.1, 0.05])
    results = [manufactured(h) for h in hs]
    errors = np.array([r[0] for r in results])
    order = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert 2.6 < order < 3.6, (order, errors)
    # |u| reaches 0.033 (strains of 14 %); the L2 error at h = 0.05 is 3.5e-8
    assert errors[-1] < 1e-7
    assert all(abs(r[1]) < 1e-6 for r in results)     # balanced loads: no pinning force
    assert all(r[2] >= 3 for r in results)             # genuinely nonlinear (several steps)


def test_compressible_limit_is_the_incompressible_solid():
    """Independent route (the incompressible formulation): a large bulk parameter makes the
    compressible and incompressible answers agree."""
    tube = build_mesh(MeshParams(A, h=0.15, L=1.8))
    load = 0.05 * asm(load_traction, facet_basis(tube, INTERFACE, tube.elements(SOLID)))
    d_inc = solve_solid(tube, EPS, load)[0]
    d_big = solve_solid(tube, EPS, load, bulk=1e8)[0]
    assert np.abs(d_inc - d_big).max() < 1e-5 * np.abs(d_inc).max() + 1e-12
    with pytest.raises(ValueError, match="did not converge"):
        solve_solid(tube, EPS, 1e3 * load, max_iter=2)


def _fluid_point_data(rng, n=50):
    """Random fluid states at ``n`` points: mesh and velocity gradients, radial
    displacement and velocity, pressure, reference radius (kept positive, ``F`` near 1)."""
    return (0.2 * rng.standard_normal((2, 2, n)), 0.1 * rng.random(n),
            rng.standard_normal((2, 2, n)), rng.standard_normal(n), rng.standard_normal(n),
            0.5 + rng.random(n))


@pytest.mark.parametrize("law", [PowerLaw(0.6), PowerLaw(0.5, 1e-2), PowerLaw(1.3)])
def test_the_generalized_newtonian_flux_derivative_is_exact(law):
    """Consistency check (Taylor): with a power-law viscosity the fluid's fluxes (momentum
    in the plane and around the hoop, mass) at ``x + h dx`` differ from ``flux(x) + h
    dflux(x) dx`` by ``O(h^2)``: the remainder falls by 4 within 1 % when ``h`` halves, for
    increments of every unknown (mesh, velocity, pressure) at once."""
    rng = np.random.default_rng(3)
    x = _fluid_point_data(rng)
    dx = [0.3 * rng.standard_normal(np.shape(a)) for a in x[:5]]

    def flux(h):
        return fluid_flux(fluid_state(*(a + h * b for a, b in zip(x[:5], dx, strict=True)),
                                      x[5], viscosity=law))

    s = fluid_state(*x, viscosity=law)
    d = fluid_flux_derivative(s, x[2], *dx)
    ratios = []
    for k in range(3):
        rem = [np.abs(flux(h)[k] - flux(0.0)[k] - h * d[k]).max() for h in (1e-3, 5e-4)]
        ratios.append(rem[0] / rem[1])
    assert ratios == pytest.approx([4.0] * 3, rel=1e-2)


def test_the_newtonian_law_is_the_newtonian_flux_to_the_bit():
    """Consistency check: ``Newtonian()`` and ``PowerLaw(1)`` (``eta = 1``, ``d eta = 0``)
    give the fluxes and their derivative of the fluid without a law, bit for bit."""
    rng = np.random.default_rng(4)
    x = _fluid_point_data(rng)
    dx = [rng.standard_normal(np.shape(a)) for a in x[:5]]
    plain = fluid_state(*x)
    for law in (Newtonian(), PowerLaw(1.0)):
        s = fluid_state(*x, viscosity=law)
        for a, b in zip(fluid_flux(s), fluid_flux(plain), strict=True):
            assert np.array_equal(a, b)
        for a, b in zip(fluid_flux_derivative(s, x[2], *dx),
                        fluid_flux_derivative(plain, x[2], *dx), strict=True):
            assert np.array_equal(a, b)
