"""The stability map of the ALE march: how far in ``eps`` each march gets, and why it stops.

For each blockage ``alpha`` and load case the full nonlinear problem is continued from the
stiff limit by three marches — Newton with pseudo-arclength (``'arclength'``), plain
natural-parameter Newton (``'natural'``) and the partitioned Picard iteration
(``'picard'``, within an iteration budget) — and each point records the largest converged
``eps`` and the stop reason (:data:`STOP_REASONS`), and where the surface reached the
crease and wrinkle onsets on the way (``eps_crease``, ``eps_wrinkle``). A fold found by
the arclength march is re-checked on a mesh refined by :data:`skfsi.fsi.level.FOLD_REFINE` and
called ``'genuine fold'`` if its ``eps`` moves by less than :data:`skfsi.fsi.level.FOLD_TOL`
(relative), else ``'spurious fold'`` (:func:`skfsi.fsi.level.classify_folds`); a march that ends
after the wrinkle onset is ``'past the wrinkle onset'``, unchecked.

The map carries the scales that say where the march is needed at all and where the
asymptotics end, per ``alpha`` and load:

* ``eps_1pct``: below it the leading order is within 1 % of the nonlinear velocity,
  ``eps^2 |V2| = 0.01 |V0|`` (:mod:`skfsi.second_order`);
* ``eps_small_strain``: the small-strain bound ``eps max|u0| = 0.25 alpha`` of the one-way
  level (:data:`skfsi.levels.oneway.SMALL_STRAIN_LIMIT`);
* ``lubrication``: ``(1 - alpha)^(5/2)``, the gap's width to the power of the lubrication
  scale, which bounds the regular expansion's range as the gap closes;
* ``series_N3_error``: the relative error of the series' ``V_hat`` with ``N = 3`` sphere
  modes (the paper's truncation) against the converged series.

Points are independent: :func:`stability_map` runs them in a process pool.
"""

from __future__ import annotations

import csv
import json
import os
import sys
import time
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import asdict, dataclass, field, replace
from enum import StrEnum
from pathlib import Path

import numpy as np

from skfsi.cache import digest, entry, get_or_compute, numerics_tag, store
from skfsi.checks import check_alpha
from skfsi.continuation import StopKind
from skfsi.parallel import process_pool
from skfsi.results import Result, package_version
from skfsi.rheology import PowerLaw, law_of

__all__ = ["MapPoint", "MapStop", "ScalesRow", "StabilityMap", "check_fold", "load_case",
           "march_point", "peak_memory_MB", "scales", "stability_map"]

#: Load cases: Poiseuille flow alone, the body force :data:`F_BODY` alone in fluid at
#: rest (the paper's sedimentation case, Fig. 6), and Poiseuille flow with the critical
#: force ``f*(alpha)`` at which the front does not move at leading order.
LOADS = ("poiseuille", "body", "critical")
#: The marches: Newton with pseudo-arclength, natural-parameter Newton, Picard.
MARCHES = ("arclength", "natural", "picard")
#: The marches' default element size: coarser than the ALE level's, every point being a
#: full march (and a fold's check one more on a mesh refined 1.5-fold).
MAP_H = 0.12
F_BODY = 10.0

#: Stop reasons of a point.
class MapStop(StrEnum):
    """Why a march of the map stopped (module doc); the value is the table's text."""

    END_OF_RANGE = "end of range"
    PAST_WRINKLE = "past the wrinkle onset"
    GENUINE_FOLD = "genuine fold"
    SPURIOUS_FOLD = "spurious fold"
    UNCHECKED_FOLD = "fold (not checked)"
    BRANCH_POINT = "branch point"
    NEWTON_FAILURE = "Newton failure"
    INVERTED = "inverted element"
    PICARD_FAILURE = "Picard not converging"
    PICARD_BUDGET = "Picard iteration budget"
    ERROR = "error"


STOP_REASONS = tuple(s.value for s in MapStop)

#: The largest ``eps`` a march is asked for; a point that gets there is ``'end of range'``.
EPS_END = 2.0
#: Picard's budget of iterations over one march.
PICARD_BUDGET = 150


@dataclass(frozen=True)
class MapPoint:
    """One march of the map: its inputs, how far it got and why it stopped."""

    alpha: float
    load: str
    march: str
    f: float
    poiseuille: float
    eps_reached: float
    V: float
    stop: str
    fold_eps: float = float("nan")
    refined_fold_eps: float = float("nan")
    seconds: float = 0.0
    reason: str = ""
    peak_MB: float = float("nan")   #: the task's process peak (pool runs: one per task)
    #: the largest ``l3 / l1`` on the primary branch and where it reached the crease and
    #: wrinkle onsets (:attr:`skfsi.fsi.level.AleResult.eps_crease`; NaN: not reached)
    max_stretch_ratio: float = float("nan")
    eps_crease: float = float("nan")
    eps_wrinkle: float = float("nan")


@dataclass(frozen=True)
class ScalesRow:
    """The asymptotic scales at one ``(alpha, load)`` (module doc)."""

    alpha: float
    load: str
    f: float
    poiseuille: float
    V0: float
    V2: float
    eps_1pct: float
    eps_small_strain: float
    lubrication: float
    series_N3_error: float


@dataclass(frozen=True, eq=False)
class StabilityMap(Result):
    """Points and scales of the map.

    Attributes
    ----------
    points
        One :class:`MapPoint` per ``(alpha, load, march)``.
    scales
        One :class:`ScalesRow` per ``(alpha, load)``: the asymptotic scales.
    h
        The marches' element size.
    workers
        The processes that ran the tasks.
    meta
        What the caller adds (e.g. the command line).
    """

    points: list
    scales: list
    h: float
    seconds: float
    workers: int = 1
    meta: dict = field(default_factory=dict)
    version: str = field(default_factory=package_version, kw_only=True)

    _SUFFIX = ".json"

    def report(self) -> str:
        """Per point the ``eps`` reached, the scales and the stop, as a table."""
        lines = [f"{'alpha':>6} {'load':>10} {'march':>9} {'eps reached':>11} "
                 f"{'eps 1%':>8} {'small strain':>12}  stop"]
        for r in self.table():
            lines.append(f"{r['alpha']:6.3f} {r['load']:>10} {r['march']:>9} "
                         f"{r['eps_reached']:11.4f} {r.get('eps_1pct', np.nan):8.4f} "
                         f"{r.get('eps_small_strain', np.nan):12.4f}  {r['stop']}")
        lines.append(f"{len(self.points)} marches in {self.seconds:.0f} s on {self.workers} "
                     f"processes (h = {self.h:g})")
        return "\n".join(lines)

    def table(self) -> list[dict]:
        """One row per point, its scales joined on ``(alpha, load)``."""
        sc = {(s.alpha, s.load): asdict(s) for s in self.scales}
        return [{**sc.get((p.alpha, p.load), {}), **asdict(p)} for p in self.points]

    def write_csv(self, path: str | Path) -> Path:
        """Write :meth:`table` to ``path`` (``.csv``)."""
        path = Path(path).with_suffix(".csv")
        rows = self.table()
        with path.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["alpha"])
            w.writeheader()
            w.writerows(rows)
        return path

    @classmethod
    def _legacy(cls, path, data, arrays) -> StabilityMap:
        """A map written before 0.5.0 (plain JSON of its fields)."""
        if "points" not in data:
            return super()._legacy(path, data, arrays)
        points = [{("march" if k == "method" else k): v for k, v in p.items()}
                  for p in data["points"]]
        points = [{**p, "stop": MapStop(p["stop"])} for p in points]
        return cls(points=[MapPoint(**p) for p in points],
                   scales=[ScalesRow(**s) for s in data["scales"]], h=data["h"],
                   seconds=data["seconds"], workers=data.get("workers", 1),
                   meta=data.get("meta", {}), version="before 0.5.0")


def load_case(alpha: float, load: str, h: float, f_critical: float | None = None,
              flow_index: float = 1.0) -> tuple[float, float]:
    """``(poiseuille, f)`` of a load case (:data:`LOADS`) at ``alpha``; ``f_critical``
    (computed on the mesh ``h`` if not given, in the power law of ``flow_index`` when it is
    not 1) is used by ``'critical'`` only."""
    if load not in LOADS:
        raise ValueError(f"load must be one of {LOADS}, got {load!r}")
    if load == "poiseuille":
        return 1.0, 0.0
    if load == "body":
        return 0.0, F_BODY
    if f_critical is None:
        from skfsi.levels.oneway import leading_order, one_way

        f_critical = (leading_order(alpha, h=h).f_critical if flow_index == 1 else
                      one_way(alpha, h=h, medium=PowerLaw(flow_index)).f_critical)
    return 1.0, float(f_critical)


def _stop(r, march: str) -> MapStop:
    """The :data:`STOP_REASONS` entry of a march before any fold check. A march that ends
    (short of the range) after its surface passed the wrinkle onset ends ``'past the wrinkle
    onset'``, whatever stopped it: beyond the onset the smooth surface is unstable to short
    waves, the end is the mesh's shortest wave's and no refinement converges it."""
    kind = r.stop_kind
    if kind == StopKind.COMPLETED:
        return MapStop.END_OF_RANGE
    if np.isfinite(r.eps_wrinkle):
        return MapStop.PAST_WRINKLE
    if kind == StopKind.FOLD:
        return MapStop.UNCHECKED_FOLD
    if kind == StopKind.INVERTED:
        return MapStop.INVERTED
    if kind == StopKind.BRANCH_POINT:
        return MapStop.BRANCH_POINT
    if march == "picard":
        return MapStop.PICARD_BUDGET if kind == StopKind.BUDGET else MapStop.PICARD_FAILURE
    return MapStop.NEWTON_FAILURE


def _march_kw(alpha: float, load: str, march: str, h: float,
              flow_index: float = 1.0) -> tuple[float, dict]:
    """The body force and the :func:`skfsi.fsi.level.ale` arguments of a map march (in the
    power law of ``flow_index`` when it is not 1)."""
    if march not in MARCHES:
        raise ValueError(f"march must be one of {MARCHES}, got {march!r}")
    from skfsi.fsi.options import AleMarch, AleMesh

    p, f = load_case(alpha, load, h, flow_index=flow_index)
    options = (AleMarch(iteration="picard", max_iterations=PICARD_BUDGET) if march == "picard"
               else AleMarch(arclength=march == "arclength"))
    return f, dict(eps=[EPS_END], poiseuille=p, mesh=AleMesh(h=h), march=options,
                   **({} if flow_index == 1 else {"medium": PowerLaw(flow_index)}))


def _entry(alpha, load, march, h, checked: bool, flow_index: float = 1.0):
    spec = {"alpha": float(alpha), "load": load, "march": march, "h": float(h),
            "checked": checked, "version": numerics_tag("ale"),
            **({} if flow_index == 1 else {"flow_index": float(flow_index)})}
    return entry("map-points", f"{digest(spec)}.json")


def _read_point(path) -> MapPoint:
    values = json.loads(path.read_text())
    return MapPoint(**{**values, "stop": MapStop(values["stop"])})


def _write_point(path, point: MapPoint) -> None:
    store(path, text=json.dumps(asdict(point)))


def march_point(alpha: float, load: str, march: str, h: float = MAP_H,
                check: bool = True, flow_index: float = 1.0) -> MapPoint:
    """One point: the march of ``march`` at ``(alpha, load)`` to :data:`EPS_END`, and for
    a fold of the arclength march (``check``) :func:`check_fold`. Cached (kind
    ``map-points``), so that an interrupted map resumes from the points it finished.

    Parameters
    ----------
    alpha, load, march
        The size, the load case (:data:`LOADS`) and the march (:data:`MARCHES`).
    h
        The mesh.
    check
        Re-check a fold on the refined mesh.
    flow_index
        The carrier fluid's power-law index (1: Newtonian).
    """
    def run() -> MapPoint:
        from skfsi.fsi.level import ale

        t0 = time.perf_counter()
        f, kw = _march_kw(alpha, load, march, h, flow_index)
        r = ale(alpha, f, **kw)
        back = [fo for fo in r.folds if fo["direction"] < 0]
        return MapPoint(alpha=float(alpha), load=load, march=march, f=float(f),
                        poiseuille=float(kw["poiseuille"]),
                        eps_reached=float(r.eps_max_reached), V=float(r.V_eps_max),
                        stop=_stop(r, march),
                        fold_eps=float(back[0]["eps"]) if back else np.nan,
                        seconds=time.perf_counter() - t0, reason=r.stop_reason,
                        max_stretch_ratio=float(r.max_stretch_ratio),
                        eps_crease=float(r.eps_crease), eps_wrinkle=float(r.eps_wrinkle))

    point = get_or_compute(_entry(alpha, load, march, h, False, flow_index), run, _read_point,
                           _write_point)
    return check_fold(point, h, flow_index) if check else point


def check_fold(point: MapPoint, h: float = MAP_H, flow_index: float = 1.0) -> MapPoint:
    """A point that stopped at an unchecked fold, with the same march on the mesh refined
    :data:`skfsi.fsi.level.FOLD_REFINE`-fold: ``genuine fold`` when the fold stays within
    the tolerance of :func:`skfsi.fsi.level.classify_folds`, ``spurious fold`` otherwise
    (other points unchanged). The map runs it as a task of its own, in a fresh process;
    cached as the march is.

    Parameters
    ----------
    point
        The point of an arclength march.
    h
        Its mesh (the check's is ``h / skfsi.fsi.level.FOLD_REFINE``).
    flow_index
        The carrier fluid's power-law index (1: Newtonian).
    """
    if point.stop != MapStop.UNCHECKED_FOLD:
        return point

    def run() -> MapPoint:
        from skfsi.fsi.level import FOLD_REFINE, FoldVerdict, ale, classify_folds

        t0 = time.perf_counter()
        _, kw = _march_kw(point.alpha, point.load, point.march, h, flow_index)
        fine = ale(point.alpha, point.f, **{**kw, "mesh": replace(kw["mesh"], h=h / FOLD_REFINE)})
        c = classify_folds([{"eps": point.fold_eps, "direction": -1}], fine.folds)[0]
        verdict = (MapStop.GENUINE_FOLD if c["kind"] == FoldVerdict.MODEL
                   else MapStop.SPURIOUS_FOLD)
        return replace(point, stop=verdict,
                       refined_fold_eps=np.nan if c["refined_eps"] is None
                       else c["refined_eps"],
                       seconds=point.seconds + time.perf_counter() - t0)

    return get_or_compute(_entry(point.alpha, point.load, point.march, h, True, flow_index),
                          run, _read_point, _write_point)


def scales(alpha: float, h: float = MAP_H, flow_index: float = 1.0) -> list[ScalesRow]:
    """The asymptotic scales of every load case at ``alpha`` (module doc): one second-order
    solve (four drives), the leading-order shapes and two series solves; in a power law
    (``flow_index`` not 1) the one-way level's ``V0`` and shapes only (``V2``, ``eps_1pct``
    and the series' error NaN: those rest on superposition)."""
    from skfsi.levels.oneway import SMALL_STRAIN_LIMIT

    if flow_index != 1:
        return _scales_in(alpha, h, PowerLaw(flow_index), SMALL_STRAIN_LIMIT)
    from skfsi.levels.perturbation import second_order_coefficients
    from skfsi.levels.series import direct

    so = second_order_coefficients(alpha, h=h)
    lo = so.lo
    exact = direct(alpha).V_hat
    n3 = abs(direct(alpha, N=3).V_hat / exact - 1)
    rows = []
    for load in LOADS:
        p, f = load_case(alpha, load, h, lo.f_critical)
        u0 = lo.surface(f, p)
        ur, ut = u0.u_r, u0.u_theta
        V0, V2 = so.V0(f, p), float(so.V2(f, p))
        rows.append(ScalesRow(
            alpha=float(alpha), load=load, f=f, poiseuille=p, V0=V0, V2=V2,
            eps_1pct=float(np.sqrt(0.01 * abs(V0) / abs(V2))) if V2 else float("inf"),
            eps_small_strain=float(SMALL_STRAIN_LIMIT * alpha / np.hypot(ur, ut).max()),
            lubrication=float((1 - alpha) ** 2.5), series_N3_error=float(n3)))
    return rows


def _scales_in(alpha, h, law, limit) -> list[ScalesRow]:
    """:func:`scales` in a power law: a one-way leading order per load case (the critical
    force found once, with the flow alone)."""
    from skfsi.levels.shear_thinning import power_law_leading_order
    from skfsi.mesh.params import FAR_RESOLVED, MeshParams
    from skfsi.mesh.tube import build_mesh

    tube = build_mesh(MeshParams(alpha, h=h, far=FAR_RESOLVED))
    flow = power_law_leading_order(tube, 0.0, law)
    nan, rows = float("nan"), []
    for load in LOADS:
        p, f = load_case(alpha, load, h, flow["f_critical"], law.flow_index)
        lo = flow if load == "poiseuille" else power_law_leading_order(
            tube, f, law, poiseuille=p, critical=False)
        rows.append(ScalesRow(
            alpha=float(alpha), load=load, f=f, poiseuille=p, V0=lo["V0"], V2=nan,
            eps_1pct=nan,
            eps_small_strain=float(limit * alpha / np.hypot(lo["u0_r"], lo["u0_theta"]).max()),
            lubrication=float((1 - alpha) ** 2.5), series_N3_error=nan))
    return rows


def _run(task, own_process: bool = False):
    """A task's result: ``scales``, a ``point`` (:func:`march_point`) or a ``check``
    (:func:`check_fold`); in a process of its own a point carries the largest peak resident
    memory of the processes that made it (:func:`peak_memory_MB`)."""
    kind, args = task
    if kind == "scales":
        return kind, scales(*args)
    try:
        point = march_point(*args) if kind == "point" else check_fold(*args)
    except Exception as err:    # a bug in one march: the map goes on and names it
        point = _failed(kind, args, err)
    if own_process and np.isfinite(peak := peak_memory_MB()):
        point = replace(point, peak_MB=float(np.nanmax([peak, point.peak_MB])))
    return kind, point


def _failed(kind, args, err: Exception) -> MapPoint:
    """The point of a task that raised ``err``: ``stop = 'error'``, the exception in
    ``reason`` (for a fold check, after the march's own reason; its reach is kept)."""
    why = f"{type(err).__name__}: {err}"
    if kind == "check":
        point = args[0]
        return replace(point, stop=MapStop.ERROR, reason=f"{point.reason}; fold check: {why}")
    alpha, load, march, h = args[:4]
    try:
        f, kw = _march_kw(alpha, load, march, h, *args[5:])
    except Exception:           # the load case itself failed
        f, kw = np.nan, {"poiseuille": np.nan}
    return MapPoint(alpha=float(alpha), load=load, march=march, f=float(f),
                    poiseuille=float(kw["poiseuille"]), eps_reached=np.nan, V=np.nan,
                    stop=MapStop.ERROR, reason=why)


def peak_memory_MB() -> float:
    """This process's peak resident memory: ``VmHWM`` (Linux; ``ru_maxrss`` would also count
    the parent's pages the process had mapped before its ``exec``), else ``ru_maxrss``
    (macOS, in bytes), else NaN."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    try:
        import resource
    except ImportError:                     # Windows
        return float("nan")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1 << 20 if sys.platform == "darwin" else 1024)


def stability_map(alphas, loads=LOADS, marches=MARCHES, h: float = MAP_H,
                  check: bool = True, workers: int | None = None,
                  progress=None, medium=None) -> StabilityMap:
    """The map over ``alphas`` x ``loads`` x ``marches`` (module doc), every march and every
    ``alpha``'s scales a task of a pool of processes.

    Parameters
    ----------
    alphas
        The blockages.
    loads, marches
        Subsets of :data:`LOADS` and :data:`MARCHES`.
    h
        Element size of the marches' meshes.
    check
        Re-run each arclength march that ends at a fold on a refined mesh and with the
        other interface treatment (:func:`check_fold`).
    workers
        Processes of the pool (``None``: the cores; 1 runs the tasks in this process).
    progress
        A callable given a line per finished task, or ``None``.
    medium
        The carrier fluid (:func:`skfsi.rheology.law_of`; ``None``: Newtonian): every march
        in its power law, the scales the one-way level's (:func:`scales`)."""
    t0 = time.perf_counter()
    law = law_of(medium)
    index = 1.0 if law is None else law.flow_index
    alphas = [check_alpha(a) for a in np.atleast_1d(np.asarray(alphas, float))]
    if not alphas:
        raise ValueError("no alpha values given")
    for name, given, allowed in (("loads", loads, LOADS), ("marches", marches, MARCHES)):
        bad = [x for x in given if x not in allowed]
        if bad or not given:
            raise ValueError(f"{name} must be a non-empty subset of {allowed}, got {given}")
    tasks = [("scales", (a, h, index)) for a in alphas]
    tasks += [("point", (a, load, m, h, check, index)) for a in alphas for load in loads
              for m in marches]
    workers = (os.cpu_count() or 1) if workers is None else max(1, int(workers))
    points, rows = [], []

    def take(kind, value, n):
        if kind == "point":
            points.append(value)
            line = (f"alpha = {value.alpha:g}, {value.load}, {value.march}: eps "
                    f"{value.eps_reached:.4f}, {value.stop} ({value.seconds:.1f} s"
                    + (f", {value.peak_MB:.0f} MB)" if np.isfinite(value.peak_MB) else ")"))
        else:
            rows.extend(value)
            line = f"alpha = {value[0].alpha:g}: scales"
        if progress is not None:
            progress(f"[{n}/{len(tasks)}, {time.perf_counter() - t0:.0f} s] {line}")

    if workers == 1:
        for n, task in enumerate(tasks, 1):
            take(*_run(task), n)
    else:
        # marches before the scales, small alpha (long marches to large eps) first; a fold
        # check is a task of its own, submitted when its march ends
        order = sorted(tasks, key=lambda t: (t[0] != "point", t[1][0]))
        order = [(k, a[:4] + (False,) + a[5:]) if k == "point" else (k, a) for k, a in order]
        # one task per process: each march's memory is returned when it ends (a long-lived
        # worker's heap only grows; measured 555 MB after many tasks, 320 MB per task), and
        # a fold check starts from a clean process (the coarse march left 70 MB behind)
        with process_pool(workers, max_tasks_per_child=1) as pool:
            pending = {pool.submit(_run, t, True) for t in order}
            n = 0
            while pending:
                finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in finished:
                    kind, value = fut.result()
                    if kind == "point" and check and value.stop == MapStop.UNCHECKED_FOLD:
                        pending.add(pool.submit(_run, ("check", (value, h, index)), True))
                        continue
                    if kind == "check":
                        kind = "point"
                    n += 1
                    take(kind, value, n)
    key = {(a, load, m): i for i, (a, load, m) in enumerate(
        (a, load, m) for a in alphas for load in loads for m in marches)}
    points.sort(key=lambda p: key[(p.alpha, p.load, p.march)])
    rows.sort(key=lambda s: (s.alpha, LOADS.index(s.load)))
    return StabilityMap(points=points, scales=rows, h=h, seconds=time.perf_counter() - t0,
                        workers=workers, meta={"eps_end": EPS_END, "f_body": F_BODY,
                                               "picard_budget": PICARD_BUDGET,
                                               "check_folds": check,
                                               **({} if index == 1 else
                                                  {"flow_index": index})})
