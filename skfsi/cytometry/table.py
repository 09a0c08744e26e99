"""A look-up table of ``(area, deformation) -> E``: its type, dclab's text format (written
and read), its interpolation, and where the shipped table is."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from datetime import date
from pathlib import Path

import numpy as np

from skfsi.cytometry.channel import EQUIVALENT_RADIUS, Channel, from_metadata
from skfsi.levels.accuracy import TABLE_TOL, strain_bound
from skfsi.results import Result, package_version

__all__ = ["DEFAULT_TABLE", "LUT_SECOND_STRAIN", "SCHEMES", "STANDARD_SETTING", "LookupTable",
           "read_table"]


#: The interpolation schemes of :meth:`LookupTable.moduli`.
SCHEMES = ("skfsi", "dclab")

#: The second order serves a table point up to this leading-order strain, where its
#: estimated error in ``E`` reaches :data:`skfsi.levels.accuracy.TABLE_TOL` (0.25 %); each
#: build measures it at every size's last second-order point (:attr:`LookupTable.accuracy`
#: ``second_order_max_rel``: 0.12 % for the shipped table).
LUT_SECOND_STRAIN = strain_bound("second-order", TABLE_TOL)


@dataclass(frozen=True, eq=False)
class LookupTable(Result):
    """A table of ``(area, deformation) -> E`` for one :class:`Channel`.

    Attributes
    ----------
    channel
        The channel it is computed for (:meth:`scaled` moves it to another).
    alpha, eps
        Every grid point, table or flagged.
    level
        Per point, the level that gave it: ``'second-order'`` or ``'ale'``.
    stop
        Per point, ``'ok'`` (in the table), ``'not reached'`` (the march ended before it),
        ``'past crease'`` (beyond the surface's crease onset), ``'failed'``.
    V, area, deformation
        Per point, the velocity and the convex contour's area (tube radii squared) and
        deformation (NaN where not ok).
    volume, inertia_ratio
        Per point, the contour's volume of revolution (tube radii cubed, dclab's ``volume``)
        and the convex contour's inertia ratio (dclab's ``inert_ratio_cvx``); NaN where not
        ok or not known (a table written before them, or dclab's own).
    accuracy
        The table's own accuracy: ``E`` of points recomputed on a finer mesh, read back
        through this table, against the ``E`` they were computed with (``max_rel``,
        ``rms_rel``, ``points``, ``h_fine``), and the second order's largest error in ``E``
        against the ALE at the last point it serves (``second_order_max_rel``); empty if
        not measured. :func:`emodulus` takes the two in quadrature into its uncertainty.
    h, identifier, metadata, seconds
        The mesh, the table's name, ``dclab``'s metadata (for a table read from a file)
        and the wall time of the build.
    """

    channel: Channel
    alpha: np.ndarray
    eps: np.ndarray
    level: list
    stop: list
    V: np.ndarray
    area: np.ndarray
    deformation: np.ndarray
    accuracy: dict = field(default_factory=dict)
    h: float | None = None
    identifier: str = "skfsi-NH-2D-FEM"
    volume: np.ndarray | None = None
    inertia_ratio: np.ndarray | None = None
    metadata: dict = field(default_factory=dict)
    seconds: float = 0.0
    version: str = field(default_factory=package_version, kw_only=True)

    @property
    def ok(self) -> np.ndarray:
        """Which points are in the table."""
        return np.array([s == "ok" for s in self.stop], bool)

    @property
    def area_um(self) -> np.ndarray:
        """The table points' convex area in µm² (RT-DC's ``area_um``)."""
        return self.channel.area_um2(self.area[self.ok])

    @property
    def deform(self) -> np.ndarray:
        """The table points' deformation (RT-DC's ``deform``)."""
        return self.deformation[self.ok]

    @property
    def emodulus_kPa(self) -> np.ndarray:
        """The table points' Young's modulus in kPa."""
        return self.channel.youngs_modulus(self.eps[self.ok]) / 1e3

    def report(self) -> str:
        """How many points the table has and how many were flagged, its build time and
        its stated accuracy."""
        acc, n_ok = self.accuracy, int(self.ok.sum())
        return (f"{n_ok} table points of {len(self.stop)} ({len(self.stop) - n_ok} flagged: not "
                f"reached or past the crease onset) in {self.seconds:.1f} s"
                + (f"; accuracy in E: {acc['max_rel']:.2%} at most, {acc['rms_rel']:.2%} rms "
                   f"(h {self.h:g} against {acc['h_fine']:.3g})" if "h_fine" in acc else ""))

    def coverage(self, channel: Channel | None = None) -> list[dict]:
        """What the table covers, in what a user sees: per size of its grid, in ``channel``
        (default its own), the particle's undeformed diameter ``diameter_um`` and the convex
        areas ``area_um`` of its points (``area_min``, ``area_max``), the moduli from
        ``E_min_kPa`` (the softest point) to ``E_max_kPa``, the largest deformation
        ``deform_max``, and ``soft_end``, why the softest point is there: ``'branch'`` where
        the smooth steady branch ended before the grid's softest modulus (the march's fold,
        or the surface's crease onset past which a point is left out), ``'grid'`` at the
        grid's own end. Stiffer than ``E_max_kPa`` the grid ends (deformations below the
        stiffest point's); smaller or larger sizes than the grid's are outside.
        ``ValueError`` for a table without its grid (``dclab``'s: its support is its points'
        convex hull)."""
        ch = self.channel if channel is None else channel
        ok = self.ok
        a, e = self.alpha[ok], self.eps[ok]
        if not np.all(np.isfinite(a)):
            raise ValueError(f"the table {self.identifier!r} has no grid (alpha, eps): it "
                             "covers the convex hull of its points")
        area, deform, modulus = self.scaled(ch)
        softest = max(self.metadata.get("grid_eps") or np.unique(np.round(self.eps, 6)))
        out = []
        for size in np.unique(np.round(a, 6)):
            k = np.isclose(a, size)
            out.append({"alpha": float(size), "diameter_um": 2e6 * float(size) * ch.radius,
                        "area_min": float(area[k].min()), "area_max": float(area[k].max()),
                        "E_min_kPa": float(modulus[k].min()),
                        "E_max_kPa": float(modulus[k].max()),
                        "deform_max": float(deform[k].max()),
                        "soft_end": "grid" if e[k].max() >= softest * (1 - 1e-6) else "branch"})
        return out

    def cells(self) -> np.ndarray | None:
        """Triangles (rows of indices into the table points) of the grid's cells: each cell
        between neighbouring sizes and moduli whose four corners are in the table is two
        triangles, one with three corners one. Their union is the table's support, so that
        no interpolation bridges a gap the branch left (the end of the march at one size is
        not a line to the next). ``None`` for a table without its grid (dclab's)."""
        a, e = self.alpha[self.ok], self.eps[self.ok]
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(e))):
            return None
        sizes, moduli = np.unique(np.round(a, 6)), np.unique(np.round(e, 6))
        index = {(i, j): k for k, (i, j) in enumerate(zip(
            np.searchsorted(sizes, np.round(a, 6)), np.searchsorted(moduli, np.round(e, 6)),
            strict=True))}
        out = []
        for i in range(sizes.size - 1):
            for j in range(moduli.size - 1):
                c = [index.get(x) for x in ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1))]
                have = [k for k in c if k is not None]
                if len(have) == 4:
                    out += [[c[0], c[1], c[2]], [c[0], c[2], c[3]]]
                elif len(have) == 3:
                    out.append(have)
        return np.array(out, int).reshape(-1, 3)

    def scaled(self, other: Channel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(area_um, deform, emodulus_kPa)`` of the table points in channel ``other``:
        areas times ``(rho0'/rho0)^2``, moduli times ``(mu_f' Q' / rho0'^3) / (mu_f Q /
        rho0^3)``; in a power law ``(K' (U_c' / rho0')^n) / (K (U_c / rho0)^n)``, exact
        for every channel, flow rate and consistency of the same flow index ``n`` (the
        dimensionless problem is that of ``n`` alone); a medium of another index is refused
        (``ValueError``: one table per ``n``)."""
        c = self.channel
        if other.flow_index != c.flow_index:
            raise ValueError(f"the table is for a medium of flow index {c.flow_index:g}, the "
                             f"channel's has {other.flow_index:g}: a table per flow index "
                             f"(skfsi lut with the medium)")
        k_area = (other.radius / c.radius) ** 2
        if c.flow_index == 1:
            k_mod = (other.viscosity * other.flow_rate / other.radius**3) / (
                c.viscosity * c.flow_rate / c.radius**3)
        else:
            k_mod = other.youngs_modulus(1.0) / c.youngs_modulus(1.0)
        return self.area_um * k_area, self.deform, self.emodulus_kPa * k_mod

    def moduli(self, channel: Channel, area_um, deform,
               scheme: str = "skfsi") -> tuple[np.ndarray, np.ndarray]:
        """The linear and cubic interpolants of ``E`` (kPa) at the events ``(area_um,
        deform)`` (arrays) in ``channel``, NaN outside the support and at non-positive
        inputs: ``scheme`` ``'skfsi'`` on the table's own triangles in ``(sqrt(area),
        log(deform))`` with ``log E`` interpolated, ``'dclab'`` on the Delaunay
        triangulation of the normalised ``(area, deform)`` as ``dclab`` does."""
        a, d = area_um, deform
        ta, td, te = self.scaled(channel)
        ok = np.isfinite(a) & np.isfinite(d) & (a > 0) & (d > 0)
        if scheme == "skfsi":
            lin, cubic = _on_cells(self.cells(), np.sqrt(ta), np.log(td), np.log(te),
                                   np.sqrt(np.where(ok, a, 1.0)), np.log(np.where(ok, d, 1.0)))
            lin, cubic = np.exp(lin), np.exp(cubic)
        else:
            from scipy.interpolate import CloughTocher2DInterpolator, LinearNDInterpolator

            pts = np.column_stack([ta / ta.max(), td / td.max()])
            q = np.column_stack([a / ta.max(), d / td.max()])
            lin = LinearNDInterpolator(pts, te)(q)
            cubic = CloughTocher2DInterpolator(pts, te)(q)
        return np.where(ok, lin, np.nan), np.where(ok, cubic, np.nan)

    def write(self, path: str | Path) -> Path:
        """The table in ``dclab``'s LUT text format (module doc); returns the path."""
        from skfsi.cache import store

        ok = self.ok
        meta = {"authors": "skfsi", "date": date.today().isoformat(),
                "dimensionality": "2Daxis", "identifier": self.identifier, "method": "FEM",
                "model": "neo-Hookean solid (incompressible) / " + (
                    "Newtonian fluid" if self.channel.flow_index == 1 else
                    f"power-law fluid (n = {self.channel.flow_index:g})"),
                "software": f"skfsi {self.version}", "fluid_density": 1000.0,
                "fluid_density_unit": "kg m^-3", "solid_density": 1000.0,
                "solid_density_unit": "kg m^-3", **self.channel.metadata(),
                "summary": "2D-axis-symmetric FEM simulation of a free neo-Hookean particle "
                           "on the axis of the equivalent cylinder; " + (
                               "second order at small strain, nonlinear ALE beyond"
                               if self.channel.flow_index == 1 else
                               "nonlinear ALE (power-law fluid) at every point"),
                "equivalent_radius_factor": EQUIVALENT_RADIUS, "mesh_h": self.h,
                "second_order_strain": LUT_SECOND_STRAIN, "accuracy": self.accuracy,
                "extra_columns": ["alpha", "eps", "V", "volume", "inertia_ratio"],
                "extra_columns_units": {"volume": "um^3",
                                        "inertia_ratio": "of the convex contour"},
                "grid_eps": sorted({round(float(e), 6) for e in self.eps}),
                "levels": {lev: int(sum(1 for i in np.flatnonzero(ok)
                                        if self.level[i] == lev))
                           for lev in ("second-order", "ale")},
                "flagged": int((~ok).sum())}
        fluid = ("Newtonian medium" if self.channel.flow_index == 1 else
                 f"power-law medium n = {self.channel.flow_index:g}")
        lines = ["# A look-up table of the Young's modulus of RT-DC events from their",
                 "# convex area and deformation, computed by skfsi (neo-Hookean particle,",
                 f"# {fluid}, the square channel's equivalent cylinder). The",
                 "# columns after emodulus are the dimensionless alpha, eps and V, the",
                 "# volume (um^3) and the inertia ratio (metadata: extra_columns); dclab",
                 "# reads the first three.", "#",
                 "# BEGIN METADATA"]
        lines += ["# " + ln for ln in json.dumps(meta, indent=2).splitlines()]
        lines += ["# END METADATA", "#", "# area_um [um^2]\tdeform\temodulus [kPa]"]
        nan = np.full(len(self.stop), np.nan)
        volume = nan if self.volume is None else self.volume
        inertia = nan if self.inertia_ratio is None else self.inertia_ratio
        rows = np.column_stack([self.area_um, self.deform, self.emodulus_kPa,
                                self.alpha[ok], self.eps[ok], self.V[ok],
                                volume[ok] * (self.channel.radius * 1e6) ** 3, inertia[ok]])
        lines += ["\t".join(f"{x:.8e}" for x in row) for row in rows]
        path = Path(path)
        store(path, text="\n".join(lines) + "\n")
        return path


def read_table(path: str | Path) -> LookupTable:
    """A table in ``dclab``'s LUT text format: this package's (:meth:`LookupTable.write`)
    or ``dclab``'s own (``alpha``, ``eps`` and ``V`` NaN then); ``ValueError`` if the file
    is not one.

    Parameters
    ----------
    path
        The table's file.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no table at {path}")
    meta_lines, header, inside = [], None, False
    for line in path.read_text(errors="replace").splitlines():
        if not line.startswith("#"):
            if line.strip():
                break
            continue
        if line.startswith("# BEGIN METADATA"):
            inside = True
        elif line.startswith("# END METADATA"):
            inside = False
        elif inside:
            meta_lines.append(line[1:])
        elif line.strip("# "):
            header = line
    try:
        meta = json.loads("\n".join(meta_lines))
        data = np.atleast_2d(np.loadtxt(path))
    except ValueError as err:
        raise ValueError(f"{path} is not a look-up table ({err})") from None
    features = [h.split(" ")[0] for h in (header or "").strip("# ").split("\t")]
    if features[:3] != ["area_um", "deform", "emodulus"] or data.shape[1] < 3:
        raise ValueError(f"{path}: expected the columns area_um, deform, emodulus")
    ch = from_metadata(meta)
    n = len(data)
    extra = meta.get("extra_columns", [])
    col = {name: data[:, 3 + i] for i, name in enumerate(extra) if 3 + i < data.shape[1]}
    nan = np.full(n, np.nan)
    area = data[:, 0] / (ch.radius * 1e6) ** 2
    eps = col.get("eps", 3 * ch.viscosity * ch.speed_scale / (data[:, 2] * 1e3 * ch.radius))
    return LookupTable(channel=ch, alpha=col.get("alpha", nan), eps=np.asarray(eps),
                       level=["table"] * n, stop=["ok"] * n, V=col.get("V", nan), area=area,
                       deformation=data[:, 1], accuracy=meta.get("accuracy", {}),
                       h=meta.get("mesh_h"), identifier=meta.get("identifier", path.stem),
                       metadata=meta, volume=col.get("volume", nan) / (ch.radius * 1e6) ** 3,
                       inertia_ratio=col.get("inertia_ratio", nan))


#: The table shipped with the package (``skfsi lut`` at its grid's defaults).
DEFAULT_TABLE = Path(__file__).parent.parent / "data" / "lut_skfsi-NH-2D-FEM.txt"

#: The setting the shipped table is computed for, that of the published tables
#: (LE-2D-FEM-19): a table's identity, not a default of any input (a table scales to any
#: channel, :meth:`LookupTable.scaled`).
STANDARD_SETTING = ("20 um", "0.04 uL/s", "15 mPa*s")


def _on_cells(triangles, x, y, z, xq, yq) -> tuple[np.ndarray, np.ndarray]:
    """The linear and cubic interpolants of ``z`` on the triangles (``None``: Delaunay's)
    at ``(xq, yq)``, NaN outside them (:mod:`matplotlib.tri`)."""
    import matplotlib.tri as mtri

    tri = mtri.Triangulation(x, y, triangles)
    lin = mtri.LinearTriInterpolator(tri, z)(xq, yq)
    cubic = mtri.CubicTriInterpolator(tri, z, kind="geom")(xq, yq)
    return np.ma.filled(lin, np.nan), np.ma.filled(cubic, np.nan)
