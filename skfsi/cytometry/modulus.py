"""Young's modulus of events from their area and deformation, through a look-up table."""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from skfsi.cytometry.build import default_table
from skfsi.cytometry.channel import Channel
from skfsi.cytometry.table import SCHEMES, LookupTable, read_table
from skfsi.results import Result, package_version

__all__ = ["MODEL_SPREAD", "ModulusResult", "SCHEMES", "emodulus"]


#: The spread between this model and LE-2D-FEM-19 (dclab's linear-elastic FEM table,
#: Mokbel et al. 2017) per size: ``E_LE / E - 1 = intercept + slope deform``, fitted over
#: deformations 0.005 to 0.03 at each size of the shipped table, against the convex area in
#: tube radii squared (written by :func:`skfsi.studies.rtdc.write_spread`).
MODEL_SPREAD = Path(__file__).parent.parent / "data" / "spread_LE-2D-FEM-19.csv"


@dataclass(frozen=True, eq=False)
class ModulusResult(Result):
    """Young's modulus of events from their area and deformation (:func:`emodulus`).

    Attributes
    ----------
    emodulus_kPa
        Young's modulus per event (kPa; NaN outside the table).
    sigma_kPa
        The table's uncertainty: the interpolation's (``|linear - cubic|``) and the table's
        stated accuracy (mesh, second order), in quadrature.
    inside
        Whether each event lies in the table's support.
    area_um, deform
        The events' convex area (µm²) and deformation as given.
    channel
        The :class:`Channel` of the events.
    table
        The identifier of the table used.
    scheme
        The interpolation (``'skfsi'`` or ``'dclab'``).
    sigma_input_kPa
        The uncertainty the inputs' errors carry (``area_err``, ``deform_err``; zero when
        none is given).
    model_kPa
        The model's own uncertainty: how far another model of the same experiment,
        LE-2D-FEM-19 (a linear-elastic particle, another FEM code), is from this one at the
        event, ``|E_LE / E - 1| E`` (:data:`MODEL_SPREAD`). Not in ``sigma_kPa``: it is
        systematic, the same for every event of a size and deformation.
    px_um
        The pixel size the deformations were corrected for (``dclab``'s correction), or
        ``None``: taken as corrected already.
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
    sigma_input_kPa: np.ndarray | None = None
    model_kPa: np.ndarray | None = None
    px_um: float | None = None
    version: str = field(default_factory=package_version, kw_only=True)

    def report(self) -> str:
        """The channel, the pixelation correction, and per event its area, deformation
        and modulus with its uncertainties: the table's, the inputs', the model's."""
        px = (f"deform corrected for pixelation at {self.px_um:g} µm per pixel (dclab's "
              "correction)" if self.px_um else
              "deform taken as pixelation-corrected already (give px_um to correct it)")
        lines = [f"{self.table} in a {self.channel.describe()}; {px}"]
        zero = np.zeros_like(self.emodulus_kPa)
        for a, d, e, s, si, m in zip(self.area_um, self.deform, self.emodulus_kPa,
                                     self.sigma_kPa, _or(self.sigma_input_kPa, zero),
                                     _or(self.model_kPa, zero * np.nan), strict=True):
            if not math.isfinite(e):
                lines.append(f"area_um {a:.5g}, deform {d:.5g}: outside the table")
                continue
            inputs = f" +- {si:.2g} (inputs)" if si > 0 else ""
            model = (f"; model +- {m:.2g} kPa ({m / e:.1%}, against LE-2D-FEM-19)"
                     if math.isfinite(m) else "")
            lines.append(f"area_um {a:.5g}, deform {d:.5g}: E = {e:.5g} kPa +- {s:.2g} "
                         f"(table){inputs}{model}")
        return "\n".join(lines)

    def summary(self) -> dict:
        """The inputs and, per event, ``area_um``, ``deform``, ``emodulus_kPa`` (``None``
        outside the table), ``sigma_kPa``, ``sigma_input_kPa``, ``model_kPa`` and
        ``inside``, as lists; the channel in words (``channel_text``)."""
        def listed(x):
            return [None if not math.isfinite(v) else float(v) for v in np.asarray(x, float)]

        zero = np.zeros_like(self.emodulus_kPa)
        return {**super().summary(), "channel_text": self.channel.describe(),
                "medium": self.channel.medium_summary(),
                "area_um": listed(self.area_um), "deform": listed(self.deform),
                "emodulus_kPa": listed(self.emodulus_kPa), "sigma_kPa": listed(self.sigma_kPa),
                "sigma_input_kPa": listed(_or(self.sigma_input_kPa, zero)),
                "model_kPa": listed(_or(self.model_kPa, zero * np.nan)),
                "inside": self.inside.tolist()}




def _or(x, default):
    return default if x is None else x


def emodulus(area_um, deform, channel: Channel, table: LookupTable | str | Path | None = None,
             scheme: str = "skfsi", check: bool = True, *, area_err=None, deform_err=None,
             px_um: float | None = None) -> ModulusResult:
    """Young's modulus of events in ``channel`` from a look-up table scaled to it.

    Interpolation (``scheme``): ``'skfsi'``, piecewise linear on the triangles of the
    table's grid cells (:meth:`LookupTable.cells`; the Delaunay triangulation for a table
    without its grid) in ``(sqrt(area_um), log deform)``, of ``log E`` (at small strain
    ``deform`` grows as ``eps^2`` and ``E`` as ``1 / eps``, so ``log E`` is nearly linear in
    these coordinates), the support the cells themselves; ``'dclab'``, ``dclab``'s own:
    linear on the Delaunay triangulation in ``area_um`` and ``deform``, each divided by its
    largest table value, of ``E`` (its support is the points' convex hull, which bridges the
    gaps where the branch ended). An event outside the table's support is NaN.

    Uncertainties: the table's, ``sigma_kPa``, the difference from the cubic interpolant of
    the same data on the same triangles and the table's stated accuracy in quadrature; the
    inputs', ``sigma_input_kPa``, ``sqrt(dE_A^2 + dE_D^2)`` with ``dE_A = (E(A + s_A, D) -
    E(A - s_A, D)) / 2`` the secant over the area's error bar (one-sided at the support's
    edge) and ``dE_D`` the same over the deformation's; the model's, ``model_kPa``, the
    spread against LE-2D-FEM-19 (:data:`MODEL_SPREAD`, measured over deformations 0.005
    to 0.03 and extrapolated linearly beyond; NaN at areas beyond the sizes it was measured
    at).

    Parameters
    ----------
    area_um, deform
        The events' convex area (µm²) and deformation (arrays of one shape, or numbers).
    channel
        The :class:`Channel` the events were measured in (:func:`make_channel`).
    table
        A :class:`LookupTable`, a table file (this package's or dclab's), or ``None``: the
        table shipped with the package, or in a power-law medium the table of its flow
        index (:func:`skfsi.cytometry.build.default_table`: reused, else built once).
    scheme
        ``'skfsi'`` (default) or ``'dclab'``, the interpolation above.
    check
        Raise ``ValueError`` when every event is outside the table.
    area_err, deform_err
        One-sigma errors of the inputs (numbers, or arrays of their shape); ``None``: none.
    px_um
        The camera's pixel size (µm): the deformations are first corrected for pixelation
        by ``dclab``'s correction for the convex area (``deform - delta(area_um, px_um)``,
        ``dclab.features.emodulus.pxcorr``; ``pip install 'skfsi[cytometry]'``), as
        ``dclab``'s ``get_emodulus`` does. ``None``: they are corrected already (the
        table's own deformations are those of smooth contours, with no pixels).
    """
    t0 = time.perf_counter()
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
    table = default_table(channel.flow_index) if table is None else (
        table if isinstance(table, LookupTable) else read_table(table))
    a = np.atleast_1d(np.asarray(area_um, float))
    given = np.atleast_1d(np.asarray(deform, float))
    if a.shape != given.shape:
        raise ValueError(f"area_um and deform differ in length ({a.size} and {given.size})")
    errs = [np.broadcast_to(np.asarray(0.0 if x is None else x, float), a.shape)
            for x in (area_err, deform_err)]
    if any(np.any(~np.isfinite(x) | (x < 0)) for x in errs):
        raise ValueError("area_err and deform_err must be finite and non-negative")
    d = given - _pixelation(a, px_um) if px_um else given
    lin, cubic = table.moduli(channel, a, d, scheme)
    rel = float(np.hypot(*(x if math.isfinite(x) else 0.0 for x in (
        table.accuracy.get("max_rel", 0.0), table.accuracy.get("second_order_max_rel", 0.0)))))
    sigma = np.hypot(np.abs(lin - cubic), rel * lin)
    inside = np.isfinite(lin)
    if check and not inside.any():
        ta, td, _ = table.scaled(channel)
        raise ValueError(
            f"every event lies outside the table {table.identifier!r} (in this channel it "
            f"spans area_um {ta.min():.4g} to {ta.max():.4g} and deform {td.min():.3g} to "
            f"{td.max():.3g}; LookupTable.coverage gives it per size)")
    s_in = np.hypot(_secant(table, channel, scheme, a, d, lin, errs[0], 0),
                    _secant(table, channel, scheme, a, d, lin, errs[1], 1))
    model = (np.abs(_spread(a / (channel.radius * 1e6) ** 2, d)) * lin
             if channel.flow_index == 1 else np.full_like(lin, np.nan))
    return ModulusResult(emodulus_kPa=lin, sigma_kPa=np.where(inside, sigma, np.nan),
                         inside=inside, area_um=a, deform=given, channel=channel,
                         table=table.identifier, scheme=scheme,
                         seconds=time.perf_counter() - t0,
                         sigma_input_kPa=np.where(inside, s_in, np.nan), model_kPa=model,
                         px_um=float(px_um) if px_um else None)


def _secant(table, channel, scheme, a, d, centre, err, which) -> np.ndarray:
    """Half the change of ``E`` over ``+- err`` in input ``which`` (0: area, 1: deform);
    where one side leaves the support, the change to the other; zero without an error."""
    if not np.any(err > 0):
        return np.zeros_like(centre)
    shift = [np.zeros_like(a), np.zeros_like(a)]
    shift[which] = err
    up = table.moduli(channel, a + shift[0], d + shift[1], scheme)[0]
    down = table.moduli(channel, a - shift[0], d - shift[1], scheme)[0]
    both = np.abs(up - down) / 2
    one = np.where(np.isfinite(up), np.abs(up - centre), np.abs(down - centre))
    return np.where(err > 0, np.where(np.isfinite(both), both, one), 0.0)


def _pixelation(area_um, px_um) -> np.ndarray:
    """``dclab``'s pixelation offset of the deformation at a convex area and pixel size."""
    if not (math.isfinite(px_um) and px_um > 0):
        raise ValueError(f"px_um must be a positive pixel size in µm, got {px_um!r}")
    try:
        from dclab.features.emodulus.pxcorr import corr_deform_with_area_um
    except ImportError:
        raise ValueError("px_um: the pixelation correction is dclab's: pip install "
                         "'skfsi[cytometry]'") from None
    return np.asarray(corr_deform_with_area_um(area_um, px_um=px_um), float)


@functools.cache
def _spread_lines() -> np.ndarray:
    return np.loadtxt(MODEL_SPREAD, delimiter=",", skiprows=1, ndmin=2)


def _spread(area, deform) -> np.ndarray:
    """``E_LE / E - 1`` (:data:`MODEL_SPREAD`) at dimensionless convex areas and
    deformations: each size's line, linear in the area between sizes; NaN beyond the sizes
    it was measured at."""
    lines = _spread_lines()
    out = (np.interp(area, lines[:, 0], lines[:, 1])
           + np.interp(area, lines[:, 0], lines[:, 2]) * deform)
    return np.where((area >= lines[0, 0]) & (area <= lines[-1, 0]), out, np.nan)
