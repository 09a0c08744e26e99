"""Leading-order solid solve against a manufactured solution; equilibrium of its loads."""

import numpy as np
import pytest
from skfem import Functional, LinearForm, asm

from skfsi.fem.axisym import radius
from skfsi.fem.spaces import facet_basis, solid_spaces
from skfsi.levels.elasticity import axial_unit, solid_operator, stress
from skfsi.mesh.params import MeshParams
from skfsi.mesh.tube import INTERFACE, SOLID, build_mesh

ALPHA = 0.6


def exact(z, r):
    """Incompressible u = (2 z^3, -3 r z^2) (div u = 6z^2 - 3z^2 - 3z^2 = 0), p = z."""
    return 2 * z**3, -3 * r * z**2, z


def exact_stress(z, r):
    uz, ur, p = exact(z, r)
    return -p + 12 * z**2, -6 * r * z, -p - 6 * z**2   # sigma_zz, sigma_zr, sigma_rr


@LinearForm
def body(w, wf):
    # b = -div sigma = (1 - 12 z, 6 r)
    z, r = wf.x
    return ((1 - 12 * z) * w[0] + 6 * r * w[1]) * radius(wf)


@LinearForm
def traction(w, wf):
    z, r = wf.x
    szz, szr, srr = exact_stress(z, r)
    nz, nr = z / ALPHA, r / ALPHA
    return ((szz * nz + szr * nr) * w[0] + (szr * nz + srr * nr) * w[1]) * radius(wf)


def solve_manufactured(h):
    tube = build_mesh(MeshParams(ALPHA, h=h, L=1.8))
    spaces = solid_spaces(tube)
    op = solid_operator(spaces)
    load = asm(body, spaces.u) + asm(traction, facet_basis(tube, INTERFACE, tube.elements(SOLID)))
    (x, lam), = op.solve([load])
    return spaces, x, lam, load


@Functional
def error_sq(wf):
    z, r = wf.x
    uz, ur, _ = exact(z, r)
    return ((wf["u"][0] - uz) ** 2 + (wf["u"][1] - ur) ** 2) * radius(wf)


def test_manufactured_solution_converges_at_third_order():
    """Independent route (a manufactured solution): the incompressible solid's L2 error falls at
    third order."""
    hs = np.array([0.2, 0.1, 0.05])
    errors, lams = [], []
    for h in hs:
        spaces, x, lam, _ = solve_manufactured(h)
        u = spaces.u.interpolate(spaces.split(x)[0])
        errors.append(np.sqrt(error_sq.assemble(spaces.u, u=u)))
        lams.append(abs(lam))
    order = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert 2.6 < order < 3.5, (order, errors)
    assert errors[-1] < 1e-6
    # the exact loads balance, so the pinning multiplier vanishes with the discretisation
    assert lams[-1] < 1e-7 and lams[-1] < lams[0]


def test_manufactured_stress_and_pressure():
    """Independent route (a manufactured solution): the recovered stress and pressure, and the
    pinned mean displacement."""
    spaces, x, lam, load = solve_manufactured(0.05)
    s = stress(spaces, x)
    szz, szr, srr = exact_stress(s.z, s.r)
    rho = np.hypot(s.z, s.r)
    c, sn = s.z / rho, s.r / rho
    exact_rt = -c * sn * szz + (c * c - sn * sn) * szr + c * sn * srr
    assert np.abs(s.sigma_rtheta - exact_rt).max() < 2e-3 * np.abs(exact_rt).max()
    # the mean axial displacement is pinned to zero
    u = spaces.split(x)[0]
    assert abs(asm(axial_unit, spaces.u) @ u) < 1e-12


def test_equilibrium_of_loads_and_multiplier():
    """Independent route (a closed form): a load with a net axial force is balanced by the
    multiplier: lam = F / V_s."""
    spaces, _, _, load = solve_manufactured(0.1)
    op = solid_operator(spaces)
    unit = asm(axial_unit, spaces.u)
    volume = unit.sum()            # int r dA over the solid = alpha^3 * 2/3
    assert volume == pytest.approx(2 / 3 * ALPHA**3, rel=1e-6)
    (_, lam), = op.solve([load + 5.0 * unit])
    assert lam == pytest.approx(5.0, rel=1e-4)


@Functional
def compressible_error_sq(wf):
    z, r = wf.x
    return ((wf["u"][0] - z**2 - wf["shift"]) ** 2 + (wf["u"][1] - r * z) ** 2) * radius(wf)


@pytest.mark.parametrize("nu", [0.1, 0.3, 0.45])
def test_compressible_manufactured_solution_converges(nu):
    """Independent route (a manufactured solution): ``u = (z^2, r z)``, ``div u = 4 z``, ``p = -4
    lambda z``: the body force ``-div sigma = (-(4 lambda + 6), 0)`` and the traction of the
    exact stress on the sphere. P2 would hold it exactly but for the polygonal interface:
    third order in ``h`` (up to the rigid shift that the zero-mean pin takes out)."""
    lam_ = 2 * nu / (1 - 2 * nu)

    @LinearForm
    def load_body(w, wf):
        return -(4 * lam_ + 6) * w[0] * radius(wf)

    @LinearForm
    def load_traction(w, wf):
        z, r = wf.x
        szz, szr, srr = 4 * lam_ * z + 4 * z, r, 4 * lam_ * z + 2 * z
        nz, nr = z / ALPHA, r / ALPHA
        return ((szz * nz + szr * nr) * w[0] + (szr * nz + srr * nr) * w[1]) * radius(wf)

    errors = []
    for h in (0.2, 0.1):
        tube = build_mesh(MeshParams(ALPHA, h=h, L=1.8))
        spaces = solid_spaces(tube)
        load = asm(load_body, spaces.u) + asm(
            load_traction, facet_basis(tube, INTERFACE, tube.elements(SOLID)))
        (x, _), = solid_operator(spaces, nu=nu).solve([load])
        u = spaces.u.interpolate(spaces.split(x)[0])
        # the pin takes out the exact field's mean axial displacement
        shift = -Functional(lambda w: w.x[0] ** 2 * radius(w)).assemble(spaces.u) / \
            Functional(lambda w: radius(w)).assemble(spaces.u)
        errors.append(np.sqrt(compressible_error_sq.assemble(spaces.u, u=u, shift=shift)))
    assert errors[1] < 1e-6 and np.log2(errors[0] / errors[1]) > 2.6, errors


def test_the_compressible_operator_is_the_linearised_neo_hookean_solid():
    """Independent route (the nonlinear solid): the nonlinear compressible solid
    (:func:`skfsi.fsi.solid.solve_solid`, bulk parameter ``kappa``) under a small load is the
    linear one with ``lambda = kappa``, ``nu = kappa / (2 (1 + kappa))`` — an independent
    code; and ``nu -> 1/2`` is the incompressible solid."""
    from skfsi.fsi.solid import solve_solid

    tube = build_mesh(MeshParams(ALPHA, h=0.15, L=1.8))
    spaces = solid_spaces(tube)
    load = 1e-5 * asm(traction, facet_basis(tube, INTERFACE, tube.elements(SOLID)))
    kappa, eps = 2.0, 0.5
    d = solve_solid(tube, eps, load, bulk=kappa)[0]
    (x, _), = solid_operator(spaces, nu=kappa / (2 * (1 + kappa))).solve([eps * load])
    u = spaces.split(x)[0]
    assert np.abs(d - u).max() < 1e-4 * np.abs(u).max()
    (xi, _), = solid_operator(spaces).solve([load])
    (xn, _), = solid_operator(spaces, nu=0.5 - 1e-7).solve([load])
    ui, un = spaces.split(xi)[0], spaces.split(xn)[0]
    assert np.abs(ui - un).max() < 1e-5 * np.abs(ui).max()
    with pytest.raises(ValueError, match="Poisson ratio"):
        solid_operator(spaces, nu=0.6)
