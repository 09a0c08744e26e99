"""Deformability cytometry (RT-DC): channels, look-up tables and the moduli of events.

A cell or bead flowing through an RT-DC channel is this package's problem: a free
particle on the axis of a tube in Poiseuille flow (no body force: the densities match).
The square channel of width ``w`` is replaced by its equivalent cylinder of radius
``R = 1.094 w / 2`` (:data:`EQUIVALENT_RADIUS`; Mietke et al., Biophys. J. 109, 2023, 2015,
supplement S3), as the published tables do; a true tube has ``R = w / 2``. With the flow
rate ``Q``, ``U_c = 2 Q / (pi R^2)``, and a particle of Young's modulus ``E`` (shear
modulus ``mu = E / 3``, incompressible) and radius ``a``:

``alpha = a / R``,  ``eps = eta U_c / (mu R) = 3 eta U_c / (E R)``.

A look-up table (:func:`lut`) is the contour's ``area_cvx`` and ``deformation_cvx``
(:mod:`skfsi.contour`; RT-DC's ``area_um`` and ``deform``) over a grid of ``(alpha, eps)``,
each point from the cheapest adequate level: the second order while the leading-order
strain ``eps max|u0| / alpha`` is at most :data:`LUT_SECOND_STRAIN` (about 0.1 % in
``E``), the nonlinear ALE beyond (one march per ``alpha``, :mod:`skfsi.sweep`). A point the
march did not reach, or past the surface's crease onset (where the smooth state is only
metastable), is flagged and left out of the table. The model has no scale of its own, so
a table serves any channel, flow rate and viscosity: areas scale with ``R^2`` and moduli
with ``eta Q / R^3`` (:meth:`LookupTable.scaled`; the same rule as ``dclab``'s
``scale_linear``).

Tables are written in ``dclab``'s text format (:meth:`LookupTable.write`: the metadata block,
the columns ``area_um [um^2]``, ``deform``, ``emodulus [kPa]``, then the dimensionless
``alpha``, ``eps``, ``V``), so ``dclab.features.emodulus.get_emodulus(lut_data=path)`` reads
them, and :func:`read_table` reads ``dclab``'s own tables.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field, replace
from datetime import date
from pathlib import Path

import numpy as np

from skfsi.parallel import Pool
from skfsi.results import Result, package_version
from skfsi.units import physical, poiseuille_speed, quantity

__all__ = ["Channel", "LookupTable", "LutGrid", "ModulusResult", "default_table", "emodulus", "lut",
           "make_channel", "read_table", "EQUIVALENT_RADIUS", "LUT_SECOND_STRAIN"]

#: Radius of the cylinder equivalent to a square channel, in half-widths.
EQUIVALENT_RADIUS = 1.094

#: The second order serves a table point up to this leading-order strain: its deformation
#: is then within 0.2 % of the ALE's, its ``E`` about 0.1 % (h = 0.12, flow: -0.20 % at
#: alpha 0.3, strain 0.033; -0.17 % at 0.6, strain 0.037; -0.41 % at 0.3, strain 0.050).
#: Each build measures it again at every size's last second-order point
#: (:attr:`LookupTable.accuracy` ``second_order_max_rel``: 0.12 % for the shipped table).
LUT_SECOND_STRAIN = 0.035

#: The default grid: sizes from 23 to 270 µm² in a 20 µm channel, moduli over a factor 20.
LUT_ALPHA = tuple(np.round(np.linspace(0.25, 0.85, 20), 6))
LUT_EPS = tuple(np.round(np.geomspace(0.05, 1.0, 20), 6))
LUT_H = 0.12
#: ``--quick``: a coarse first look (and the tests' table).
QUICK_ALPHA = tuple(np.round(np.linspace(0.3, 0.8, 5), 6))
QUICK_EPS = tuple(np.round(np.geomspace(0.08, 0.8, 6), 6))
QUICK_H = 0.16
#: Near these sizes, between two of the grid's, points are computed on a finer mesh
#: (``h / 1.5``) to state the table's accuracy.
ACCURACY_ALPHA = (0.4, 0.7)


@dataclass(frozen=True)
class Channel:
    """A channel in SI units: ``width`` (m), ``flow_rate`` (m³/s), ``viscosity`` (Pa s),
    ``shape`` ``'square'`` or ``'tube'``.

    Attributes
    ----------
    width
        The channel's width (m): a square's side, or a tube's diameter.
    flow_rate
        The flow rate (m³/s).
    viscosity
        The medium's viscosity (Pa s).
    shape
        ``'square'`` (the equivalent cylinder of radius ``1.094 width / 2``) or ``'tube'``.
    """

    width: float
    flow_rate: float
    viscosity: float
    shape: str = "square"

    @property
    def radius(self) -> float:
        """The (equivalent) tube radius ``R`` in metres."""
        return self.width / 2 * (EQUIVALENT_RADIUS if self.shape == "square" else 1.0)

    @property
    def speed_scale(self) -> float:
        """``U_c = 2 Q / (pi R^2)`` (m/s; :func:`skfsi.units.poiseuille_speed`)."""
        return poiseuille_speed(self.flow_rate, self.radius)

    def youngs_modulus(self, eps):
        """``E = 3 eta U_c / (eps R)`` in Pa."""
        return 3 * self.viscosity * self.speed_scale / (np.asarray(eps, float) * self.radius)

    def area_um2(self, area):
        """A dimensionless area (tube radii squared) in µm²."""
        return np.asarray(area, float) * (self.radius * 1e6) ** 2

    def problem(self, particle_radius, youngs_modulus):
        """The :class:`skfsi.units.PhysicalProblem` of a particle (radius and modulus as
        quantities) in this channel."""
        return physical(f"{self.radius} m", particle_radius, f"{self.viscosity} Pa*s",
                        youngs_modulus=youngs_modulus, flow_rate=f"{self.flow_rate} m^3/s")

    def metadata(self) -> dict:
        """``dclab``'s metadata keys of the channel."""
        return {"channel_width": self.width * 1e6, "channel_width_unit": "um",
                "flow_rate": self.flow_rate * 1e9, "flow_rate_unit": "uL/s",
                "fluid_viscosity": self.viscosity * 1e3, "fluid_viscosity_unit": "mPa s",
                "channel_shape": self.shape}


def make_channel(width="20 um", flow_rate="0.04 uL/s", viscosity="15 mPa*s",
            shape: str = "square") -> Channel:
    """A :class:`Channel` from quantities with units (strings or pint quantities), each
    checked for its dimension and sign (a one-line ``ValueError`` otherwise).

    Parameters
    ----------
    width
        The channel's width (a square's side, a tube's diameter).
    flow_rate
        The flow rate.
    viscosity
        The medium's viscosity.
    shape
        ``'square'`` or ``'tube'``.
    """
    if shape not in ("square", "tube"):
        raise ValueError(f"the channel's shape must be 'square' or 'tube', got {shape!r}")
    values = []
    for name, value in (("channel width", width), ("flow rate", flow_rate),
                        ("viscosity", viscosity)):
        x = float(quantity(name, value).to_base_units().magnitude)
        if x <= 0:
            raise ValueError(f"{name} must be positive, got {value}")
        values.append(x)
    return Channel(*values, shape=shape)


def _from_metadata(meta: dict) -> Channel:
    return Channel(meta["channel_width"] * 1e-6, meta["flow_rate"] * 1e-9,
                   meta["fluid_viscosity"] * 1e-3, meta.get("channel_shape", "square"))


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
        areas times ``(R'/R)^2``, moduli times ``(eta' Q' / R'^3) / (eta Q / R^3)``."""
        c = self.channel
        k_area = (other.radius / c.radius) ** 2
        k_mod = (other.viscosity * other.flow_rate / other.radius**3) / (
            c.viscosity * c.flow_rate / c.radius**3)
        return self.area_um * k_area, self.deform, self.emodulus_kPa * k_mod

    def write(self, path: str | Path) -> Path:
        """The table in ``dclab``'s LUT text format (module doc); returns the path."""
        from skfsi.cache import store

        ok = self.ok
        meta = {"authors": "skfsi", "date": date.today().isoformat(),
                "dimensionality": "2Daxis", "identifier": self.identifier, "method": "FEM",
                "model": "neo-Hookean solid (incompressible) / Newtonian fluid",
                "software": f"skfsi {self.version}", "fluid_density": 1000.0,
                "fluid_density_unit": "kg m^-3", "solid_density": 1000.0,
                "solid_density_unit": "kg m^-3", **self.channel.metadata(),
                "summary": "2D-axis-symmetric FEM simulation of a free neo-Hookean particle "
                           "on the axis of the equivalent cylinder; second order at small "
                           "strain, nonlinear ALE beyond",
                "equivalent_radius_factor": EQUIVALENT_RADIUS, "mesh_h": self.h,
                "second_order_strain": LUT_SECOND_STRAIN, "accuracy": self.accuracy,
                "extra_columns": ["alpha", "eps", "V"],
                "levels": {lev: int(sum(1 for i in np.flatnonzero(ok)
                                        if self.level[i] == lev))
                           for lev in ("second-order", "ale")},
                "flagged": int((~ok).sum())}
        lines = ["# A look-up table of the Young's modulus of RT-DC events from their",
                 "# convex area and deformation, computed by skfsi (neo-Hookean particle,",
                 "# Newtonian medium, the square channel's equivalent cylinder). The",
                 "# columns after emodulus are the dimensionless alpha, eps and V",
                 "# (metadata: extra_columns); dclab reads the first three.", "#",
                 "# BEGIN METADATA"]
        lines += ["# " + ln for ln in json.dumps(meta, indent=2).splitlines()]
        lines += ["# END METADATA", "#", "# area_um [um^2]\tdeform\temodulus [kPa]"]
        rows = np.column_stack([self.area_um, self.deform, self.emodulus_kPa,
                                self.alpha[ok], self.eps[ok], self.V[ok]])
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
    ch = _from_metadata(meta)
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
                       metadata=meta)


def _rows(alphas, eps, h, pool, progress) -> tuple[list[dict], list[float]]:
    """The table's points (module doc): every point at the second order, those above
    :data:`LUT_SECOND_STRAIN` replaced by the ALE's (one march per ``alpha``), and, per
    size, the second order's error in ``E`` at its last point: the march also goes through
    it, and ``E ~ deform^(-1/2)`` at one size turns the two deformations into
    ``|D_second / D_ale - 1| / 2``."""
    from skfsi.questions.sweeps import grid, sweep

    second = sweep(grid("second-order", alphas, (0.0,), eps, h=h, cache=pool.cache),
                   workers=pool.workers, dask=pool.dask, progress=progress)
    strained, last = {}, {}
    for r in second:
        if r["stop"] != "ok":
            continue
        if r["strain"] > LUT_SECOND_STRAIN:
            strained.setdefault(r["alpha"], []).append(r["eps"])
        else:
            last[r["alpha"]] = max(last.get(r["alpha"], 0.0), r["eps"])
    tasks = [t for a, es in strained.items()
             for t in grid("ale", [a], (0.0,), sorted({*es, *([last[a]] if a in last else [])}),
                           h=h, cache=pool.cache)]
    marched = {(r["alpha"], r["eps"]): r
               for r in sweep(tasks, workers=pool.workers, dask=pool.dask, progress=progress)} \
        if tasks else {}
    rows, switch = [], []
    for r in second:
        row = marched.get((r["alpha"], r["eps"]))
        if row is None or r["strain"] <= LUT_SECOND_STRAIN:
            rows.append({**r, "level": "second-order"})
            if row is not None and row["stop"] == "ok":
                switch.append(abs(r["deformation_cvx"] / row["deformation_cvx"] - 1) / 2)
            continue
        stop = row["stop"]
        if stop == "ok" and math.isfinite(row.get("eps_crease") or math.nan) \
                and row["eps"] >= row["eps_crease"]:
            stop = "past crease"
        rows.append({**row, "level": "ale", "stop": stop})
    return rows, switch


def _table(ch, rows, h, seconds=0.0, accuracy=None) -> LookupTable:
    def col(name):
        return np.array([r.get(name) if r["stop"] == "ok" and r.get(name) is not None
                         else np.nan for r in rows], float)

    return LookupTable(channel=ch, alpha=np.array([r["alpha"] for r in rows]),
                       eps=np.array([r["eps"] for r in rows]),
                       level=[r["level"] for r in rows], stop=[str(r["stop"]) for r in rows],
                       V=col("V"), area=col("area_cvx"), deformation=col("deformation_cvx"),
                       accuracy=accuracy or {}, h=h, seconds=seconds)


def _between(alphas, targets) -> list[float]:
    """For each target, the midpoint of the two grid sizes around it (the grid's ends
    clamp it): sizes the table has not seen."""
    a = np.sort(np.asarray(alphas, float))
    if a.size == 1:
        return [float(a[0])]
    out = set()
    for t in targets:
        i = int(np.clip(np.searchsorted(a, t), 1, a.size - 1))
        out.add(round(float(a[i - 1] + a[i]) / 2, 6))
    return sorted(out)


@dataclass(frozen=True)
class LutGrid:
    """The grid of a look-up table and its mesh.

    Attributes
    ----------
    alphas
        The sizes (particle radius over the equivalent cylinder's).
    eps
        The stiffness ratios ``eta U_c / (mu R)``.
    h
        The element size of the meshes (the ALE's layered mesh and the second order's).
    """

    alphas: tuple = LUT_ALPHA
    eps: tuple = LUT_EPS
    h: float = LUT_H

    def __post_init__(self):
        object.__setattr__(self, "alphas", tuple(float(a) for a in self.alphas))
        object.__setattr__(self, "eps", tuple(float(e) for e in self.eps))
        if not (self.alphas and self.eps):
            raise ValueError("LutGrid: give at least one alpha and one eps")
        if not (math.isfinite(self.h) and self.h > 0):
            raise ValueError(f"LutGrid.h must be positive, got {self.h!r}")

    @classmethod
    def quick(cls) -> LutGrid:
        """The coarse grid and mesh (:data:`QUICK_ALPHA`, :data:`QUICK_EPS`,
        :data:`QUICK_H`): a first look, and the tests'."""
        return cls(QUICK_ALPHA, QUICK_EPS, QUICK_H)


def lut(channel: Channel | None = None, grid: LutGrid = LutGrid(), accuracy: bool = True,
        pool: Pool = Pool(), progress: bool = False) -> LookupTable:
    """The look-up table of a channel (module doc; default: 20 µm, 0.04 µL/s, 15 mPa s).

    Parameters
    ----------
    channel
        The :class:`Channel` (default :func:`make_channel`'s); the table scales to any
        other (:meth:`LookupTable.scaled`).
    grid
        The sizes, moduli and mesh (:class:`LutGrid`; :meth:`LutGrid.quick` the coarse
        one).
    accuracy
        Compute the points of two sizes between the grid's (around :data:`ACCURACY_ALPHA`)
        on a mesh ``h / 1.5`` and state how far their ``E``, read through the table, is from
        the one they were computed with (:attr:`LookupTable.accuracy`): the mesh's error and
        the interpolation's together.
    pool
        Where the points are solved and kept (:class:`skfsi.parallel.Pool`; the points are
        cached and a build resumes).
    progress
        Show a progress bar.
    """
    t0 = time.perf_counter()
    ch = make_channel() if channel is None else channel
    alphas, eps, h = list(grid.alphas), list(grid.eps), grid.h
    rows, switch = _rows(alphas, eps, h, pool, progress)
    table = _table(ch, rows, h)
    measured = {"second_order_max_rel": max(switch)} if switch else {}
    if accuracy:
        subset = _between(alphas, ACCURACY_ALPHA)
        fine = _table(ch, _rows(subset, eps, h / 1.5, pool, progress)[0], h / 1.5)
        ok = fine.ok
        got = emodulus(fine.area_um, fine.deform, ch, table, check=False).emodulus_kPa
        rel = np.abs(got / fine.emodulus_kPa - 1)
        rel = rel[np.isfinite(rel)]
        measured |= {"h_fine": h / 1.5, "alpha": subset, "points": int(rel.size),
                     "of": int(ok.sum()),
                     "max_rel": float(rel.max()) if rel.size else math.nan,
                     "rms_rel": float(np.sqrt(np.mean(rel**2))) if rel.size else math.nan}
    return replace(table, accuracy=measured, seconds=time.perf_counter() - t0)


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


#: The table shipped with the package (``skfsi lut`` at its defaults).
DEFAULT_TABLE = Path(__file__).parent.parent / "data" / "lut_skfsi-NH-2D-FEM.txt"


def default_table() -> LookupTable:
    """The shipped table for the standard setting (20 µm, 0.04 µL/s, 15 mPa s;
    :data:`DEFAULT_TABLE`), or, when a source tree lacks it, the table built at the
    defaults into the user cache on first use."""
    if DEFAULT_TABLE.is_file():
        return read_table(DEFAULT_TABLE)
    from skfsi.cache import cached, entry

    path = entry("tables", f"lut_skfsi-NH-2D-FEM_{package_version()}.txt")
    table = cached(path, read_table)
    if table is None:                   # the file's digits, as every later call reads them
        table = read_table(lut(progress=True).write(path))
    return table
