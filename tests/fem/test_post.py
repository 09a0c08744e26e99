"""Surface traction, nodal load and stream function of the rigid-sphere flow."""

import dataclasses

import numpy as np
import pytest

from skfsi.fem import post
from skfsi.levels.rigid import rigid_sphere
from skfsi.mesh.tube import INTERFACE, WALL


@pytest.fixture(scope="module")
def small():
    return rigid_sphere(0.1, h=0.06)


@pytest.fixture(scope="module")
def at06():
    return rigid_sphere(0.6, h=0.06)


def test_traction_on_small_translating_sphere_is_uniform(small):
    """Independent route (Stokes' closed form): Stokes: a translating sphere feels the uniform
    traction -3 U / (2 a) e_z; the wall multiplies it by K to first order in alpha."""
    translating = dataclasses.replace(small, x_poiseuille=0 * small.x_poiseuille)
    t = post.recovered_traction(translating, V=1.0)
    expected = -1.5 / 0.1 * small.K
    assert np.abs(t.z / expected - 1).max() < 0.03
    assert np.abs(t.rho).max() < 0.03 * abs(expected)


def test_nodal_load_sums_to_drag_and_traction_integrates_to_it(at06):
    """Independent route (the drag): the nodal load sums to it, lives on the interface, and the
    recovered traction integrates to it."""
    for V in (0.0, 1.0, at06.V0):
        load = post.nodal_load(at06, V)
        drag = at06.drag(V)
        assert 2 * np.pi * load[at06.spaces.velocity_dofs(INTERFACE, "z")].sum() == \
            pytest.approx(drag, rel=1e-12, abs=1e-12)
        # the load vanishes away from the interface
        others = np.setdiff1d(np.arange(len(load)), at06.spaces.velocity_dofs(INTERFACE))
        assert not load[others].any()
    # the recovered traction, integrated over the sphere by quadrature in theta, is the drag
    t = post.recovered_traction(at06, V=0.0)
    th = np.linspace(0, np.pi, 4001)
    srr, srt = t.at("sigma_rr", th), t.at("sigma_rtheta", th)
    tz = srr * np.cos(th) - srt * np.sin(th)
    force = 2 * np.pi * 0.6**2 * np.trapezoid(tz * np.sin(th), th)
    assert force == pytest.approx(at06.drag(0.0), rel=2e-3)


def test_traction_symmetry_of_fixed_sphere(at06):
    """Independent route (Stokes reversibility): Stokes flow is reversible: for the fixed sphere
    in Poiseuille flow sigma_rtheta is even and sigma_rr odd about theta = pi/2 (up to the
    pressure level)."""
    t = post.recovered_traction(at06, V=0.0)
    th = np.linspace(0.2, np.pi / 2 - 0.1, 20)
    srr1, srt1 = t.at("sigma_rr", th), t.at("sigma_rtheta", th)
    srr2, srt2 = t.at("sigma_rr", np.pi - th), t.at("sigma_rtheta", np.pi - th)
    scale = np.abs(srt1).max()
    assert np.abs(srt1 - srt2).max() < 1e-2 * scale
    level = 0.5 * (srr1 + srr2)
    assert np.ptp(level) < 1e-2 * np.abs(srr1).max()


def test_stream_function(at06):
    """Independent route (the Poiseuille flux): psi = -1/4 on the wall in the lab frame, 0 on the
    sphere in the particle frame."""
    basis, psi = post.stream_function(at06.spaces, at06.velocity("lab"))
    wall = basis.get_dofs(at06.spaces.tube.facets(WALL)).all()
    # lab frame: psi = -Q / (2 pi) = -1/4 on the wall (Poiseuille flux pi / 2)
    assert np.abs(psi[wall] + 0.25).max() < 2e-3
    basis, psi_p = post.stream_function(at06.spaces, at06.velocity("particle"))
    # particle frame: the sphere is at rest and touches the axis, so it is the streamline
    # psi = 0 (up to the discretisation error of the least-squares fit)
    sphere = basis.get_dofs(at06.spaces.tube.facets(INTERFACE)).all()
    assert np.abs(psi_p[sphere]).max() < 2e-3
    with pytest.raises(ValueError, match="theta"):
        post.recovered_traction(at06).at("sigma_rr", [4.0])


def test_interface_geometry_of_an_inflated_and_a_stretched_sphere():
    """Independent route (closed forms): a uniform inflation ``u = delta X``: both stretches ``1
    + delta``, curvature ``1 / (1 + delta)`` of the sphere's; the axial stretch ``u = (0.8 z,
    -0.4 r)`` makes a prolate spheroid whose hoop stretch is 0.6 everywhere and whose tip
    curvature is ``1.8 / 0.36 = 5`` times the sphere's."""
    from skfsi.fem.post import SurfaceField, interface_geometry

    a, th = 0.6, np.linspace(0, np.pi, 401)
    z, r = a * np.cos(th), a * np.sin(th)
    g = interface_geometry(a, SurfaceField(th, {"z": 0.1 * z, "rho": 0.1 * r}))
    assert g["min_stretch"] == pytest.approx(1.1, rel=1e-4)
    assert g["max_curvature"] == pytest.approx(1 / 1.1, rel=1e-3)
    g = interface_geometry(a, SurfaceField(th, {"z": 0.8 * z, "rho": -0.4 * r}))
    assert g["min_stretch"] == pytest.approx(0.6, rel=1e-4)
    assert g["max_curvature"] == pytest.approx(1.8 / 0.36, rel=5e-3)   # differences: 3e-3
