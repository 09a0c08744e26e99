"""Young's modulus of events from their area and deformation, through a look-up table."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from skfsi.cytometry.channel import Channel
from skfsi.cytometry.table import LookupTable, default_table, read_table
from skfsi.results import Result, package_version

__all__ = ["ModulusResult", "SCHEMES", "emodulus"]


@dataclass(frozen=True, eq=False)
class ModulusResult(Result):
    """Young's modulus of events from their area and deformation (:func:`emodulus`).

    Attributes
    ----------
    emodulus_kPa
        Young's modulus per event (kPa; NaN outside the table).
    sigma_kPa
        Its uncertainty: the interpolation's (``|linear - cubic|``) and the table's stated
        accuracy, in quadrature.
    inside
        Whether each event lies in the table's support.
    area_um, deform
        The events' convex area (µm²) and deformation.
    channel
        The :class:`Channel` of the events.
    table
        The identifier of the table used.
    scheme
        The interpolation (``'skfsi'`` or ``'dclab'``).
    """

    emodulus_kPa: np.ndarray
    sigma_kPa: np.ndarray
    inside: np.ndarray
    area_um: np.ndarray
    deform: np.ndarray
    channel: Channel
    table: str
    scheme: str
    seconds: float = 0.0
    version: str = field(default_factory=package_version, kw_only=True)

    def report(self) -> str:
        """Per event its area, deformation and modulus with its uncertainty."""
        return "\n".join(f"area_um {a:.5g}, deform {d:.5g}: E = {e:.5g} +- {s:.2g} kPa"
                         for a, d, e, s in zip(self.area_um, self.deform, self.emodulus_kPa,
                                               self.sigma_kPa, strict=True))

    def summary(self) -> dict:
        """The inputs and, per event, ``area_um``, ``deform``, ``emodulus_kPa`` (``None``
        outside the table), ``sigma_kPa`` and ``inside``, as lists."""
        def listed(x):
            return [None if not math.isfinite(v) else float(v) for v in np.asarray(x, float)]

        return {**super().summary(), "area_um": listed(self.area_um),
                "deform": listed(self.deform), "emodulus_kPa": listed(self.emodulus_kPa),
                "sigma_kPa": listed(self.sigma_kPa), "inside": self.inside.tolist()}


SCHEMES = ("skfsi", "dclab")


def emodulus(area_um, deform, channel: Channel, table: LookupTable | str | Path | None = None,
             scheme: str = "skfsi", check: bool = True) -> ModulusResult:
    """Young's modulus of events in ``channel`` from a look-up table scaled to it.

    Interpolation (``scheme``): ``'skfsi'``, piecewise linear on the triangles of the
    table's grid cells (:meth:`LookupTable.cells`; the Delaunay triangulation for a table
    without its grid) in ``(sqrt(area_um), log deform)``, of ``log E`` (at small strain
    ``deform`` grows as ``eps^2`` and ``E`` as ``1 / eps``, so ``log E`` is nearly linear in
    these coordinates), the support the cells themselves; ``'dclab'``, ``dclab``'s own:
    linear on the Delaunay triangulation in ``area_um`` and ``deform``, each divided by its
    largest table value, of ``E`` (its support is the points' convex hull, which bridges the
    gaps where the branch ended). The uncertainty is the difference from the cubic
    interpolant of the same data on the same triangles, and the table's stated accuracy, in
    quadrature. An event outside the table's support is NaN.

    Parameters
    ----------
    area_um, deform
        The events' convex area (µm²) and deformation (arrays of one shape, or numbers).
    channel
        The :class:`Channel` the events were measured in (:func:`make_channel`).
    table
        A :class:`LookupTable`, a table file (this package's or dclab's), or ``None``: the
        table shipped with the package.
    scheme
        ``'skfsi'`` (default) or ``'dclab'``, the interpolation above.
    check
        Raise ``ValueError`` when every event is outside the table.
    """
    t0 = time.perf_counter()
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
    table = default_table() if table is None else (
        table if isinstance(table, LookupTable) else read_table(table))
    a = np.atleast_1d(np.asarray(area_um, float))
    d = np.atleast_1d(np.asarray(deform, float))
    if a.shape != d.shape:
        raise ValueError(f"area_um and deform differ in length ({a.size} and {d.size})")
    bad = ~(np.isfinite(a) & np.isfinite(d)) | (a <= 0) | (d <= 0)
    ta, td, te = table.scaled(channel)
    if scheme == "skfsi":
        lin, cubic = _on_cells(table.cells(), np.sqrt(ta), np.log(td), np.log(te),
                               np.sqrt(np.where(bad, 1.0, a)), np.log(np.where(bad, 1.0, d)))
        lin, cubic = np.exp(lin), np.exp(cubic)
    else:
        from scipy.interpolate import CloughTocher2DInterpolator, LinearNDInterpolator

        pts = np.column_stack([ta / ta.max(), td / td.max()])
        q = np.column_stack([a / ta.max(), d / td.max()])
        lin = LinearNDInterpolator(pts, te)(q)
        cubic = CloughTocher2DInterpolator(pts, te)(q)
    lin[bad] = np.nan
    rel = float(np.hypot(*(x if math.isfinite(x) else 0.0 for x in (
        table.accuracy.get("max_rel", 0.0), table.accuracy.get("second_order_max_rel", 0.0)))))
    sigma = np.hypot(np.abs(lin - cubic), rel * lin)
    inside = np.isfinite(lin)
    if check and not inside.any():
        raise ValueError(
            f"every event lies outside the table {table.identifier!r} (in this channel it "
            f"spans area_um {ta.min():.4g} to {ta.max():.4g} and deform {td.min():.3g} to "
            f"{td.max():.3g})")
    return ModulusResult(emodulus_kPa=lin, sigma_kPa=np.where(inside, sigma, np.nan),
                         inside=inside, area_um=a, deform=d, channel=channel,
                         table=table.identifier, scheme=scheme,
                         seconds=time.perf_counter() - t0)


def _on_cells(triangles, x, y, z, xq, yq) -> tuple[np.ndarray, np.ndarray]:
    """The linear and cubic interpolants of ``z`` on the triangles (``None``: Delaunay's)
    at ``(xq, yq)``, NaN outside them (:mod:`matplotlib.tri`)."""
    import matplotlib.tri as mtri

    tri = mtri.Triangulation(x, y, triangles)
    lin = mtri.LinearTriInterpolator(tri, z)(xq, yq)
    cubic = mtri.CubicTriInterpolator(tri, z, kind="geom")(xq, yq)
    return np.ma.filled(lin, np.nan), np.ma.filled(cubic, np.nan)
