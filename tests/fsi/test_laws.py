"""Compressible neo-Hookean solid against a manufactured finite-strain displacement (the
solution and its loads: :mod:`skfsi.studies.verification`)."""

import numpy as np
import pytest
from skfem import asm

from skfsi.fem.spaces import facet_basis
from skfsi.fsi.system import solve_solid
from skfsi.mesh.params import MeshParams
from skfsi.mesh.tube import INTERFACE, SOLID, build_mesh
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
