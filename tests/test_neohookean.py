"""Compressible neo-Hookean solid against a manufactured finite-strain displacement."""

import numpy as np
import pytest
from skfem import Basis, Functional, LinearForm, asm

from skfsi.axisym import radius
from skfsi.coupled import solve_solid
from skfsi.geometry import INTERFACE, SOLID, build_mesh
from skfsi.params import MeshParams
from skfsi.spaces import INTORDER, facet_basis, vector_p2

A, EPS, KAPPA, C = 0.6, 0.5, 2.0, 0.4   # radius, 1/mu, bulk parameter, amplitude


def displacement(Z, R):
    """u = C (Z R^2, R Z^2): odd axial part (zero mean), u_r = 0 on the axis."""
    return C * Z * R**2, C * R * Z**2


def stress(Z, R):
    """First Piola-Kirchhoff stress of the exact field: (P_zZ, P_zR, P_rZ, P_rR, P_tt)."""
    F = np.array([[1 + C * R**2, 2 * C * Z * R], [2 * C * R * Z, 1 + C * Z**2]])
    Ftt = 1 + C * Z**2
    det = F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]
    FiT = np.array([[F[1, 1], -F[1, 0]], [-F[0, 1], F[0, 0]]]) / det
    lnJ = np.log(det * Ftt)
    P = (F - FiT) / EPS + KAPPA / EPS * lnJ * FiT
    Ptt = (Ftt - 1 / Ftt) / EPS + KAPPA / EPS * lnJ / Ftt
    return P[0, 0], P[0, 1], P[1, 0], P[1, 1], Ptt


def body_force(Z, R, h=1e-5):
    """B = -Div P (axisymmetric, reference coordinates), by central differences."""
    dZ = [(a - b) / (2 * h) for a, b in zip(stress(Z + h, R), stress(Z - h, R), strict=True)]
    dR = [(a - b) / (2 * h) for a, b in zip(stress(Z, R + h), stress(Z, R - h), strict=True)]
    PzZ, PzR, PrZ, PrR, Ptt = stress(Z, R)
    div_z = dZ[0] + dR[1] + PzR / R
    div_r = dZ[2] + dR[3] + (PrR - Ptt) / R
    return -div_z, -div_r


@LinearForm
def load_body(w, wf):
    Bz, Br = body_force(*wf.x)
    return (Bz * w[0] + Br * w[1]) * radius(wf)


@LinearForm
def load_traction(w, wf):
    Z, R = wf.x
    PzZ, PzR, PrZ, PrR, _ = stress(Z, R)
    nZ, nR = Z / A, R / A
    return ((PzZ * nZ + PzR * nR) * w[0] + (PrZ * nZ + PrR * nR) * w[1]) * radius(wf)


@Functional
def error_sq(wf):
    uz, ur = displacement(*wf.x)
    return ((wf["u"][0] - uz) ** 2 + (wf["u"][1] - ur) ** 2) * radius(wf)


def solve(h):
    tube = build_mesh(MeshParams(A, h=h, L=1.8))
    bS = Basis(tube.mesh, vector_p2(), elements=tube.elements(SOLID), intorder=INTORDER)
    load = asm(load_body, bS) + asm(load_traction, facet_basis(tube, INTERFACE,
                                                                 tube.elements(SOLID)))
    d, p, lam, its = solve_solid(tube, EPS, load, bulk=KAPPA)
    return np.sqrt(error_sq.assemble(bS, u=bS.interpolate(d))), lam, its, d


def test_finite_strain_manufactured_solution_converges():
    hs = np.array([0.2, 0.1, 0.05])
    results = [solve(h) for h in hs]
    errors = np.array([r[0] for r in results])
    order = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert 2.6 < order < 3.6, (order, errors)
    # |u| reaches 0.033 (strains of 14 %); the L2 error at h = 0.05 is 3.5e-8
    assert errors[-1] < 1e-7
    assert all(abs(r[1]) < 1e-6 for r in results)     # balanced loads: no pinning force
    assert all(r[2] >= 3 for r in results)             # genuinely nonlinear (several steps)


def test_compressible_limit_is_the_incompressible_solid():
    """A large bulk parameter makes the compressible and incompressible answers agree."""
    tube = build_mesh(MeshParams(A, h=0.15, L=1.8))
    load = 0.05 * asm(load_traction, facet_basis(tube, INTERFACE, tube.elements(SOLID)))
    d_inc = solve_solid(tube, EPS, load)[0]
    d_big = solve_solid(tube, EPS, load, bulk=1e8)[0]
    assert np.abs(d_inc - d_big).max() < 1e-5 * np.abs(d_inc).max() + 1e-12
    with pytest.raises(ValueError, match="did not converge"):
        solve_solid(tube, EPS, 1e3 * load, max_iter=2)
