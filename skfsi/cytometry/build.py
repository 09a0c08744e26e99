"""A look-up table computed: its points from the cheapest adequate level, one ALE march
per size, its accuracy measured at every build; the shipped table, built on first use where
a source tree lacks it."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from skfsi.cytometry.channel import Channel, make_channel
from skfsi.cytometry.table import (
    DEFAULT_TABLE,
    LUT_SECOND_STRAIN,
    STANDARD_SETTING,
    LookupTable,
    read_table,
)
from skfsi.parallel import Pool
from skfsi.results import package_version

__all__ = ["ACCURACY_ALPHA", "LUT_ALPHA", "LUT_EPS", "LUT_H", "QUICK_ALPHA", "QUICK_EPS", "QUICK_H",
           "LutGrid", "default_table", "lut"]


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


def _rows(alphas, eps, h, pool, progress, flow_index: float = 1.0
          ) -> tuple[list[dict], list[float]]:
    """The table's points (module doc): in a power law (``flow_index`` not 1, where no
    second order applies) every point from the ALE, one march per size ended at the crease
    onset; else every point at the second order, those above
    :data:`LUT_SECOND_STRAIN` replaced by the ALE's (one march per ``alpha``, ended at the
    crease onset: the level ``'ale-to-crease'``; a point past it is flagged whether the
    smooth branch reaches it or not), and, per
    size, the second order's error in ``E`` at its last point: the march also goes through
    it, and ``E ~ deform^(-1/2)`` at one size turns the two deformations into
    ``|D_second / D_ale - 1| / 2``."""
    from skfsi.questions.sweeps import grid, sweep

    if flow_index != 1:
        tasks = [t for a in alphas for t in grid("ale-to-crease", [a], (0.0,), eps, h=h,
                                                 cache=pool.cache, flow_index=flow_index)]
        rows = sweep(tasks, workers=pool.workers, dask=pool.dask, progress=progress)
        return [{**r, "level": "ale", "stop": _past_crease(r)} for r in rows], []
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
             for t in grid("ale-to-crease", [a], (0.0,),
                           sorted({*es, *([last[a]] if a in last else [])}), h=h,
                           cache=pool.cache)]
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
        rows.append({**row, "level": "ale", "stop": _past_crease(row)})
    return rows, switch


def _past_crease(row: dict) -> str:
    """A march's row's stop, ``'past crease'`` beyond the crease onset (where the march
    ends: reached or not)."""
    if math.isfinite(row.get("eps_crease") or math.nan) and row["eps"] >= row["eps_crease"]:
        return "past crease"
    return row["stop"]


def _table(ch, rows, h, seconds=0.0, accuracy=None) -> LookupTable:
    def col(name):
        return np.array([r.get(name) if r["stop"] == "ok" and r.get(name) is not None
                         else np.nan for r in rows], float)

    return LookupTable(channel=ch, alpha=np.array([r["alpha"] for r in rows]),
                       eps=np.array([r["eps"] for r in rows]),
                       level=[r["level"] for r in rows], stop=[str(r["stop"]) for r in rows],
                       V=col("V"), area=col("area_cvx"), deformation=col("deformation_cvx"),
                       accuracy=accuracy or {}, h=h, seconds=seconds, volume=col("volume"),
                       inertia_ratio=col("inertia_ratio_cvx"))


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
        The stiffness ratios ``mu_f U_c / (mu_s rho0)``.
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


def lut(channel: Channel, grid: LutGrid = LutGrid(), accuracy: bool = True,
        pool: Pool = Pool(), progress: bool = False) -> LookupTable:
    """The look-up table of a channel (module doc).

    Parameters
    ----------
    channel
        The :class:`Channel` (:func:`make_channel`; required, as every number of the
        table in physical units depends on it); the table scales to any other
        (:meth:`LookupTable.scaled`).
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
    if not isinstance(channel, Channel):
        raise ValueError("lut: the channel is required (skfsi.cytometry.make_channel(width, "
                         "flow_rate, viscosity))")
    t0 = time.perf_counter()
    ch = channel
    alphas, eps, h = list(grid.alphas), list(grid.eps), grid.h
    n = ch.flow_index
    rows, switch = _rows(alphas, eps, h, pool, progress, n)
    table = _table(ch, rows, h)
    measured = {"second_order_max_rel": max(switch)} if switch else {}
    if accuracy:
        subset = _between(alphas, ACCURACY_ALPHA)
        fine = _table(ch, _rows(subset, eps, h / 1.5, pool, progress, n)[0], h / 1.5)
        ok = fine.ok
        got = table.moduli(ch, fine.area_um, fine.deform)[0]
        rel = np.abs(got / fine.emodulus_kPa - 1)
        rel = rel[np.isfinite(rel)]
        measured |= {"h_fine": h / 1.5, "alpha": subset, "points": int(rel.size),
                     "of": int(ok.sum()),
                     "max_rel": float(rel.max()) if rel.size else math.nan,
                     "rms_rel": float(np.sqrt(np.mean(rel**2))) if rel.size else math.nan}
    name = "skfsi-NH-2D-FEM" + ("" if n == 1 else f"-n{n:.6g}")
    return replace(table, accuracy=measured, seconds=time.perf_counter() - t0, identifier=name)


def default_table(flow_index: float = 1.0, progress: bool = True) -> LookupTable:
    """The shipped table for the standard setting (20 µm, 0.04 µL/s, 15 mPa s;
    :data:`DEFAULT_TABLE`), or, when a source tree lacks it, the table built at the
    defaults into the user cache on first use; in a power-law medium of index
    ``flow_index`` its table (the default grid in the standard channel and flow rate, ``K
    = 1 Pa s^n``: one table per ``n`` serves every channel, flow rate and consistency
    exactly, :meth:`LookupTable.scaled`), from the user cache, else built there once.

    Parameters
    ----------
    flow_index
        The medium's power-law index (1: Newtonian).
    progress
        Show the build's progress bar (when it is built).
    """
    n = float(flow_index)
    if n == 1 and DEFAULT_TABLE.is_file():
        return read_table(DEFAULT_TABLE)
    from skfsi.cache import cached, entry
    from skfsi.rheology import Medium

    name = "lut_skfsi-NH-2D-FEM" + ("" if n == 1 else f"_n{n:.6g}")
    path = entry("tables", f"{name}_{package_version()}.txt")
    table = cached(path, read_table)
    if table is None:                   # the file's digits, as every later call reads them
        width, flow_rate, viscosity = STANDARD_SETTING
        channel = (make_channel(width, flow_rate, viscosity) if n == 1 else
                   make_channel(width, flow_rate, medium=Medium("power law", n, 1.0)))
        table = read_table(lut(channel, progress=progress).write(path))
    return table
