"""The axisymmetric calculus on its own: volumes, divergences, an exact Stokes solution."""

import numpy as np
import pytest
import scipy.sparse as sp
from skfem import Basis, ElementTriP1, Functional, MeshTri, MeshTri2, asm, condense, solve

from skfsi.fem import axisym, forms
from skfsi.fem.spaces import INTORDER, vector_p2
from skfsi.mesh.params import MeshParams
from skfsi.mesh.tube import FLUID, SOLID, build_mesh


@pytest.fixture(scope="module")
def tube():
    return build_mesh(MeshParams(0.6, h=0.08, L=2.0))


@Functional
def volume(w):
    return axisym.TWO_PI * axisym.radius(w)


def test_volumes_of_fluid_and_solid(tube):
    """Independent route (closed forms): the sphere's volume to the P2 geometric error, the
    tube's exactly."""
    a, L = 0.6, 2.0
    solid = volume.assemble(Basis(tube.mesh, ElementTriP1(), elements=tube.elements(SOLID)))
    fluid = volume.assemble(Basis(tube.mesh, ElementTriP1(), elements=tube.elements(FLUID)))
    # the curved (P2) sphere carries a geometric error of order h^4; the tube is exact
    assert solid == pytest.approx(4 / 3 * np.pi * a**3, rel=1e-6)
    assert fluid + solid == pytest.approx(np.pi * 2 * L, rel=1e-13)


def _interpolated(tube, fz, fr):
    basis = Basis(tube.mesh, vector_p2(), intorder=INTORDER)
    x = basis.doflocs
    y = np.zeros(basis.N)
    y[0::2], y[1::2] = fz(x[0, 0::2], x[1, 0::2]), fr(x[0, 1::2], x[1, 1::2])
    return basis, basis.interpolate(y)


def test_divergence_of_known_fields(tube):
    # stagnation flow (-2z, r) is divergence free only with the hoop term u_r / r
    """Independent route (closed forms): the axisymmetric divergence and hoop term of known
    fields."""
    basis, u = _interpolated(tube, lambda z, r: -2 * z, lambda z, r: r)
    r = basis.global_coordinates()[1]
    assert np.abs(axisym.div(u, r)).max() < 1e-12
    assert np.abs(axisym.hoop(u, r) - 1.0).max() < 1e-12
    # (z + 2 r, 3 r + z): div = 1 + 3 + (3 + z / r); linear fields are exact on curved P2
    basis, u = _interpolated(tube, lambda z, r: z + 2 * r, lambda z, r: 3 * r + z)
    z, r = basis.global_coordinates()
    assert np.abs(axisym.div(u, r) - (7 + z / r)).max() < 1e-9


def test_strain_energy_of_radial_field():
    # u = (0, r): e = diag(0, 1, 1), 2 e:e r integrated over [-L, L] x [0, 1] is 4 L
    """Independent route (a closed form): the strain energy of u = (0, r)."""
    tube = build_mesh(MeshParams(0.5, h=0.1, L=2.0))
    basis, u = _interpolated(tube, lambda z, r: 0 * z, lambda z, r: r)

    @Functional
    def energy(w):
        return 2 * axisym.strain_inner(w["u"], w["u"], axisym.radius(w)) * axisym.radius(w)

    assert energy.assemble(basis, u=u) == pytest.approx(8.0, rel=1e-12)


def test_poiseuille_flow_in_empty_tube_is_exact():
    """Independent route (an exact solution): straight P2 mesh of an empty tube: Taylor-Hood
    reproduces v = (1 - r^2) e_z, p = -4 z.

    (On curved isoparametric elements ``r^2`` is no longer in the space, so the tube mesh
    with its sphere is not used here.)
    """
    L = 2.0
    mesh = MeshTri2.from_mesh(MeshTri.init_tensor(np.linspace(-L, L, 17), np.linspace(0, 1, 6)))
    ub = Basis(mesh, vector_p2(), intorder=INTORDER)
    pb = ub.with_element(ElementTriP1())
    A = asm(forms.viscous, ub)
    B = asm(forms.divergence, ub, pb)
    K = sp.bmat([[A, B.T], [B, None]], format="csr")
    ends = mesh.facets_satisfying(lambda x: np.isclose(np.abs(x[0]), L))
    wall = mesh.facets_satisfying(lambda x: np.isclose(x[1], 1.0))
    axis = mesh.facets_satisfying(lambda x: np.isclose(x[1], 0.0))
    x = np.zeros(K.shape[0])
    inflow = ub.get_dofs(ends).all("u^1")
    x[inflow] = 1 - ub.doflocs[1, inflow] ** 2
    pin = ub.N + pb.get_dofs(nodes=lambda p: np.isclose(p[0], 0) & np.isclose(p[1], 1)).all()
    assert len(pin) == 1
    D = np.concatenate([ub.get_dofs(ends).all(), ub.get_dofs(wall).all(),
                        ub.get_dofs(axis).all("u^2"), pin])
    x = solve(*condense(K, np.zeros_like(x), x=x, D=D))
    v, p = x[: ub.N], x[ub.N:]
    exact = np.zeros(ub.N)
    exact[0::2] = 1 - ub.doflocs[1, 0::2] ** 2
    assert np.abs(v - exact).max() < 1e-12
    assert np.abs(p - (-4 * pb.doflocs[0])).max() < 1e-11
    # the flux 2 pi int v_z r dr is pi / 2 at every section
    flux = Functional(lambda w: axisym.TWO_PI * w["vel"][0] * axisym.radius(w))
    assert flux.assemble(ub, vel=ub.interpolate(v)) == pytest.approx(np.pi / 2 * 2 * L, rel=1e-13)
