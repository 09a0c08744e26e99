"""The contour's cytometry measures (:mod:`skfsi.contour`): closed forms and refinement."""

import numpy as np
import pytest
from scipy.special import ellipe

from skfsi.contour import POINTS, measures, meridian, surface_measures
from skfsi.units import physical


def test_a_sphere_is_a_circle():
    """Independent route (the circle's closed forms): area ``pi alpha^2``, perimeter
    ``2 pi alpha``, deformation 0 (3e-8 on the sampled curve), aspect and inertia ratio 1,
    from a displacement of zero at 33 nodes."""
    theta = np.linspace(0, np.pi, 33)
    m = surface_measures(0.6, theta, 0 * theta, 0 * theta)
    assert m.area == pytest.approx(np.pi * 0.36, rel=1e-6)
    assert m.perimeter == pytest.approx(2 * np.pi * 0.6, rel=1e-6)
    assert abs(m.deformation) < 5e-8 and abs(m.deformation_cvx) < 5e-8
    assert m.aspect == pytest.approx(1, abs=1e-12)
    assert m.inertia_ratio == pytest.approx(1, rel=1e-9)


@pytest.mark.parametrize("a, b", [(0.7, 0.5), (0.4, 0.6), (0.62, 0.58)])
def test_an_ellipse_against_its_closed_forms(a, b):
    """Independent route (the ellipse: area ``pi a b``, perimeter ``4 a E(1 - b^2/a^2)``
    with the complete elliptic integral, inertia ratio and aspect ``a / b``): the semi-axis
    ``a`` along the flow, ``b`` across, elongated and flattened and nearly round."""
    t = np.linspace(0, np.pi, POINTS)
    m = measures(a * np.cos(t), b * np.sin(t))
    major, minor = max(a, b), min(a, b)
    P = 4 * major * ellipe(1 - (minor / major) ** 2)
    D = 1 - 2 * np.sqrt(np.pi * np.pi * a * b) / P
    assert m.area == pytest.approx(np.pi * a * b, rel=1e-6)
    assert m.perimeter == pytest.approx(P, rel=1e-6)
    assert m.deformation == pytest.approx(D, abs=5e-8)
    assert m.aspect == pytest.approx(a / b, rel=1e-12)
    assert m.inertia_ratio == pytest.approx(a / b, rel=1e-6)
    assert m.area_cvx == pytest.approx(m.area, rel=1e-12)


def test_the_convex_hull_of_a_concave_rear():
    """Independent route (a shape built to have a dimple at the rear): the hull's area
    exceeds the contour's, its perimeter is shorter, so RT-DC's deformation (the hull's) is
    the smaller; on the convex ellipse the two agree (above)."""
    t = np.linspace(0, np.pi, POINTS)
    rho = 0.6 * (1 - 0.3 * np.exp(-((t - np.pi) / 0.4) ** 2))   # pulled in at the rear
    m = measures(rho * np.cos(t), rho * np.sin(t))
    assert m.area_cvx > m.area * 1.001 and m.perimeter_cvx < m.perimeter
    assert m.deformation_cvx < m.deformation


def test_measures_converge_with_the_contour_and_its_nodes():
    """Consistency check (the contour's own refinement) on the one-way shape at alpha 0.6,
    eps 0.1 (deformation 0.0031): sampled twice as densely, the deformation moves by less
    than 5e-8 (the sampling's error, second order); through every second node by less than
    2e-6 (measured 1.2e-6, the spline's; the area by 3e-6); the polygon through the nodes
    alone is off by 1e-4 (why the curve is sampled)."""
    from skfsi.levels.oneway import one_way

    r = one_way(0.6, 0.0, 0.1, h=0.12)
    fine = r.measures()
    dense = surface_measures(r.alpha, r.theta, 0.1 * r.u0_r, 0.1 * r.u0_theta, 2 * POINTS)
    half = surface_measures(r.alpha, r.theta[::2], 0.1 * r.u0_r[::2], 0.1 * r.u0_theta[::2])
    assert r.theta.size % 2 == 1
    assert dense.deformation == pytest.approx(fine.deformation, abs=5e-8)
    assert half.deformation == pytest.approx(fine.deformation, abs=2e-6)
    assert half.area == pytest.approx(fine.area, rel=1e-5)
    polygon = measures(*r.shape())
    assert abs(polygon.deformation - fine.deformation) > 10 * abs(half.deformation
                                                                  - fine.deformation)
    assert 0.001 < fine.deformation < 0.05
    assert r.summary()["shape"]["deformation"] == fine.deformation


def test_micrometres_through_the_units():
    """Consistency check: the physical measures (through the experiment's units) are the
    dimensionless ones times the tube radius (µm) and its square (µm²), 10.94 µm here."""
    theta = np.linspace(0, np.pi, 17)
    m = surface_measures(0.5, theta, 0 * theta, 0 * theta)
    p = physical("10.94 um", "5.47 um", "15 mPa*s", youngs_modulus="1 kPa",
                 flow_rate="0.04 uL/s")
    um = m.physical(p)
    assert um["area_cvx_um2"] == pytest.approx(np.pi * 5.47**2, rel=1e-6)
    assert um["perimeter_um"] == pytest.approx(2 * np.pi * 5.47, rel=1e-6)


def test_bad_curves_are_refused():
    """Consistency check: a meridian that does not run from pole to pole, is not finite or
    crosses the axis is an error, not a number."""
    with pytest.raises(ValueError, match="front"):
        meridian(0.5, np.linspace(0.1, np.pi, 9), np.zeros(9), np.zeros(9))
    with pytest.raises(ValueError, match="non-finite"):
        measures([1, 0, np.nan], [0, 1, 0])
    t = np.linspace(0, np.pi, 101)
    with pytest.raises(ValueError, match="crosses the axis"):
        measures(np.cos(t), np.sin(t) * np.cos(3 * t))


def test_a_result_far_beyond_its_range_has_no_shape():
    """Consistency check: the one-way shape at eps = 3 (its small-strain warning on)
    intersects itself; its JSON says ``shape: null`` instead of failing or giving
    measures of a tangled curve, and ``measures()`` raises."""
    import warnings

    from skfsi.levels.oneway import one_way

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = one_way(0.6, 0.0, 3.0, h=0.2)
    assert r.summary()["shape"] is None
    with pytest.raises(ValueError, match="intersects itself"):
        r.measures()


def test_the_volume_is_the_sphere_s_and_dclab_s():
    """Independent route (the sphere's ``4 pi a^3 / 3``; dclab's own ``get_volume``, which
    revolves the upper and lower halves of a contour by truncated cones): the volume of a
    sampled sphere to 1e-6, and of a deformed one-way contour as dclab computes it from the
    same closed contour to 1e-10."""
    import numpy as np

    from skfsi.contour import measures, meridian

    theta = np.linspace(0, np.pi, 4001)
    m = measures(0.5 * np.cos(theta), 0.5 * np.sin(theta))
    assert m.volume == pytest.approx(4 * np.pi * 0.5**3 / 3, rel=1e-6)
    t = np.linspace(0, np.pi, 33)
    z, r = meridian(0.6, t, 0.05 * np.cos(t) + 0.02 * np.cos(2 * t), -0.03 * np.sin(t))
    dclab_volume = pytest.importorskip("dclab.features.volume")
    contour = np.column_stack([np.r_[z, z[-2:0:-1]], np.r_[r, -r[-2:0:-1]]])[::-1]
    ours = measures(z, r).volume
    theirs = dclab_volume.get_volume(contour, 0.0, 0.0, 1.0)
    assert ours == pytest.approx(theirs, rel=1e-10)
