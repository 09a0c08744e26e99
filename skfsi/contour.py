"""The particle's outline as an image shows it, and the numbers cytometry reads off it.

The surface ``X + u`` of the axisymmetric particle is a meridian ``(z, r)``, ``r >= 0``,
from the front (polar angle ``theta = 0``) to the rear (``pi``); an image taken across the
axis shows the closed contour of that meridian and its mirror ``(z, -r)``. Its measures,
with ``x`` along the flow (``z``) and ``y`` across it, as real-time deformability
cytometry (RT-DC, ``dclab``) defines them:

* ``area`` ``A`` and ``perimeter`` ``P`` of the closed contour;
* ``deformation`` ``1 - 2 sqrt(pi A) / P`` (one minus the circularity; 0 for a circle);
* ``aspect``: the bounding box's length along the flow over its width across it;
* ``inertia_ratio`` ``sqrt(mu20 / mu02)``: the central second moments of the enclosed
  region, ``mu20 = int (x - x_c)^2 dA`` along the flow, ``mu02 = int y^2 dA`` across it;
* the same of the contour's convex hull (``area_cvx``, ``perimeter_cvx``,
  ``deformation_cvx``, ``inertia_ratio_cvx``): RT-DC's ``area_um`` and ``deform`` are those
  of the convex hull. For a convex particle (every shape short of a concave rear) the two
  sets agree;
* ``volume``: the contour revolved about the axis, as ``dclab.features.volume`` computes it
  (the upper and lower halves revolved, by truncated cones, and averaged: for the mirrored
  meridian ``pi sum (r_i^2 + r_i r_i+1 + r_i+1^2) |z_i+1 - z_i| / 3``).

A displacement known at the surface nodes is first made a smooth curve
(:func:`meridian`: cubic splines in ``theta``, ``u_r`` even and ``u_theta`` odd about both
poles), then sampled on :data:`POINTS` angles, so that the measures are those of the
surface, not of the polygon through its nodes (a circle's 64-gon has a deformation of 4e-4,
a tenth of the smallest RT-DC reads; the sampled circle's is 3e-8, and the curve through the
nodes of the one-way shape at ``alpha = 0.6``, ``eps = 0.1``, ``h = 0.12`` (65 nodes) moves the
deformation 0.00307 by 1.2e-6 when every second node is left out).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial import ConvexHull

__all__ = ["ContourMeasures", "POINTS", "dense", "measures", "meridian", "outline",
           "shape_summary", "surface_measures"]

#: Angles the meridian is sampled on (front to rear, poles included).
POINTS = 4001


def outline(alpha: float, theta, u_r, u_theta) -> tuple[np.ndarray, np.ndarray]:
    """The meridian ``(z, r)`` of the surface ``X + u`` at the polar angles ``theta`` of the
    spherical components ``u_r``, ``u_theta`` of the displacement:
    ``z = (alpha + u_r) cos(theta) - u_theta sin(theta)``,
    ``r = (alpha + u_r) sin(theta) + u_theta cos(theta)``.

    Parameters
    ----------
    alpha
        The undeformed radius.
    theta, u_r, u_theta
        The surface nodes' polar angles (0 to ``pi``) and the displacement's spherical
        components there.
    """
    c, s = np.cos(theta), np.sin(theta)
    return (alpha + u_r) * c - u_theta * s, (alpha + u_r) * s + u_theta * c


def dense(theta, u_r, u_theta, points: int = POINTS):
    """The displacement's nodal values (``theta`` increasing from 0 to ``pi``) on
    ``points`` equally spaced angles: ``(angles, u_r, u_theta)`` by cubic splines, ``u_r``
    with ``du_r/dtheta = 0`` at the poles (even), ``u_theta`` with ``d2u_theta/dtheta2 = 0``
    (odd, and zero there). Linear in the displacement, so the samples of a sum are the sum
    of the samples.

    Parameters
    ----------
    theta, u_r, u_theta
        The surface nodes' polar angles (0 to ``pi``) and the displacement's spherical
        components there.
    points
        The number of samples.
    """
    theta = np.asarray(theta, float)
    if theta.ndim != 1 or theta.size < 4 or np.any(np.diff(theta) <= 0):
        raise ValueError("theta must be at least four increasing angles from the front")
    if not (np.isclose(theta[0], 0.0) and np.isclose(theta[-1], np.pi)):
        raise ValueError("theta must run from the front (0) to the rear (pi)")
    t = np.linspace(0.0, np.pi, points)
    return (t, CubicSpline(theta, u_r, bc_type="clamped")(t),
            CubicSpline(theta, u_theta, bc_type="natural")(t))


def meridian(alpha: float, theta, u_r, u_theta, points: int = POINTS):
    """The meridian of ``X + u`` on ``points`` equally spaced angles from 0 to ``pi``, the
    displacement's nodal values interpolated by :func:`dense`.

    Parameters
    ----------
    alpha
        The undeformed radius.
    theta, u_r, u_theta
        The surface nodes' polar angles (0 to ``pi``) and the displacement's spherical
        components there.
    points
        The number of samples.
    """
    return outline(alpha, *dense(theta, u_r, u_theta, points))


@dataclass(frozen=True)
class ContourMeasures:
    """The measures of one contour (module doc), lengths in tube radii (areas in their
    squares); :meth:`physical` gives them in micrometres through :mod:`skfsi.units`.

    Attributes
    ----------
    length, width
        The extent along the axis and across it.
    aspect
        ``length / width``.
    area, perimeter
        The outline's area and perimeter.
    deformation
        ``1 - 2 sqrt(pi area) / perimeter`` (one minus the circularity).
    inertia_ratio
        ``sqrt(mu20 / mu02)`` of the outline's second moments.
    area_cvx, perimeter_cvx, deformation_cvx, inertia_ratio_cvx
        The same of the convex hull (RT-DC's ``area_um`` and ``deform`` are these).
    volume
        The contour revolved about the axis (dclab's ``volume``).
    """

    length: float
    width: float
    aspect: float
    area: float
    perimeter: float
    deformation: float
    inertia_ratio: float
    area_cvx: float
    perimeter_cvx: float
    deformation_cvx: float
    inertia_ratio_cvx: float
    volume: float

    def as_dict(self) -> dict:
        return asdict(self)

    def physical(self, problem) -> dict:
        """Lengths in µm and areas in µm² in the experiment ``problem`` (a
        :class:`skfsi.units.PhysicalProblem`: its ``length`` and ``area``): ``length_um``,
        ``width_um``, ``perimeter_um``, ``area_um2``, ``area_cvx_um2`` (RT-DC's ``area_um``),
        ``perimeter_cvx_um``, ``volume_um3``."""
        um, um2 = (lambda x: problem.length(x) * 1e6), (lambda x: problem.area(x) * 1e12)
        return {"length_um": um(self.length), "width_um": um(self.width),
                "perimeter_um": um(self.perimeter), "area_um2": um2(self.area),
                "area_cvx_um2": um2(self.area_cvx), "perimeter_cvx_um": um(self.perimeter_cvx),
                "volume_um3": self.volume * (problem.length(1.0) * 1e6) ** 3}


def _polygon(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """Area, perimeter and inertia ratio of a closed polygon (Green's theorem: the area
    ``sum c_i / 2`` with ``c_i = x_i y_{i+1} - x_{i+1} y_i``, the moments
    ``sum (x_i^2 + x_i x_{i+1} + x_{i+1}^2) c_i / 12`` and likewise in ``y``)."""
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    c = x * y1 - x1 * y
    A = c.sum() / 2
    xc, yc = ((x + x1) * c).sum() / (6 * A), ((y + y1) * c).sum() / (6 * A)
    mu20 = ((x * x + x * x1 + x1 * x1) * c).sum() / 12 - A * xc**2
    mu02 = ((y * y + y * y1 + y1 * y1) * c).sum() / 12 - A * yc**2
    if not mu20 / A > 0 < mu02 / A:
        raise ValueError("the contour intersects itself")
    return abs(A), float(np.hypot(x1 - x, y1 - y).sum()), float(np.sqrt(mu20 / mu02))


def _convex(x: np.ndarray, y: np.ndarray) -> bool:
    """Whether the closed polygon turns one way at every vertex (then it is its own hull)."""
    dx, dy = np.roll(x, -1) - x, np.roll(y, -1) - y
    turn = dx * np.roll(dy, -1) - dy * np.roll(dx, -1)
    return bool(np.all(turn >= 0) or np.all(turn <= 0))


def measures(z, r) -> ContourMeasures:
    """The measures (module doc) of the contour of a meridian ``(z, r)`` given from the
    front to the rear with both poles on the axis (``r > 0`` between them): the closed
    curve is the meridian and its mirror. A curve that crosses the axis or intersects
    itself (a second-order shape far beyond its range, say) is a ``ValueError``.

    Parameters
    ----------
    z, r
        The meridian's points, front to rear.

    Examples
    --------
    A circle of radius 1/2 (a sphere's meridian): area ``pi / 4``, deformation 0.

    >>> import numpy as np
    >>> theta = np.linspace(0, np.pi, 2001)
    >>> m = measures(0.5 * np.cos(theta), 0.5 * np.sin(theta))
    >>> round(m.area, 6), round(m.deformation, 6), m.aspect
    (0.785398, 0.0, 1.0)
    """
    z, r = np.asarray(z, float), np.asarray(r, float)
    if z.shape != r.shape or z.ndim != 1 or z.size < 3:
        raise ValueError("z and r must be one curve of at least three points")
    if not np.all(np.isfinite(z)) or not np.all(np.isfinite(r)):
        raise ValueError("the meridian has non-finite points")
    if np.any(r[1:-1] <= 0):
        raise ValueError("the meridian crosses the axis: the surface intersects itself")
    x = np.r_[z, z[-2:0:-1]]
    y = np.r_[r, -r[-2:0:-1]]
    area, perimeter, inertia = _polygon(x, y)
    if area <= 0:
        raise ValueError("the contour encloses no area")
    if _convex(x, y):
        area_c, perimeter_c, inertia_c = area, perimeter, inertia
    else:
        hull = ConvexHull(np.column_stack([x, y])).vertices
        area_c, perimeter_c, inertia_c = _polygon(x[hull], y[hull])
    length, width = float(z.max() - z.min()), float(2 * r.max())
    volume = abs(np.pi / 3 * np.sum((r[:-1] ** 2 + r[:-1] * r[1:] + r[1:] ** 2) * np.diff(z)))
    return ContourMeasures(
        length=length, width=width, aspect=length / width, area=float(area),
        perimeter=perimeter, deformation=float(1 - 2 * np.sqrt(np.pi * area) / perimeter),
        inertia_ratio=inertia, area_cvx=float(area_c), perimeter_cvx=perimeter_c,
        deformation_cvx=float(1 - 2 * np.sqrt(np.pi * area_c) / perimeter_c),
        inertia_ratio_cvx=inertia_c, volume=float(volume))


def surface_measures(alpha: float, theta, u_r, u_theta,
                     points: int = POINTS) -> ContourMeasures:
    """:func:`measures` of the smooth surface through the nodal displacement
    (:func:`meridian`).

    Parameters
    ----------
    alpha
        The undeformed radius.
    theta, u_r, u_theta
        The surface nodes' polar angles (0 to ``pi``) and the displacement's spherical
        components there.
    points
        The number of samples.
    """
    return measures(*meridian(alpha, theta, u_r, u_theta, points))


def shape_summary(alpha: float, theta, u_r, u_theta) -> dict | None:
    """:func:`surface_measures` as a dictionary for a result's JSON, ``None`` for a surface
    that intersects itself (a one-way or second-order shape far beyond its range: the
    level's own small-strain warning says so).

    Parameters
    ----------
    alpha
        The undeformed radius.
    theta, u_r, u_theta
        The surface nodes' polar angles (0 to ``pi``) and the displacement's spherical
        components there.
    """
    try:
        return surface_measures(alpha, theta, u_r, u_theta).as_dict()
    except ValueError:
        return None
