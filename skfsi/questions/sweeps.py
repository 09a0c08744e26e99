"""Parameter sweeps: one tidy table over grids of ``alpha``, ``f`` and ``eps`` at one level.

Every point ``(alpha, f, eps)`` of the grid is a row: its inputs, the level's outputs
(named as the keys of that level's JSON: ``V0``, ``V``, ``V2``, ... ; ``u0_*`` per unit
``eps``, ``u1_*`` per ``eps^2``, ``u_r_front`` and ``u_r_rear`` at the point's ``eps`` at every
level but the rigid one), the
seconds it took, ``stop`` (a :class:`PointStop`: ``"ok"``, ``"not reached"`` by the ALE
march, ``"failed"``: a failed point is a row, not a crash) and ``reason`` (why, in words,
when not ``"ok"``). Rows with a shape (every level but the rigid one) carry the contour's
cytometry measures at the point's ``eps`` (:class:`skfsi.contour.ContourMeasures`: ``area``,
``deformation``, ``aspect``, ``inertia_ratio`` and the convex hull's ``area_cvx``, ...), the
second order's also its leading-order ``strain`` ``eps max|u0| / alpha``. Points are grouped
into tasks by ``alpha`` (one rigid, leading-order or second-order solve serves every ``f``
and ``eps`` there, by superposition) and, for the ALE, by ``(alpha, f)``: one march to all
the task's ``eps`` (the path does not depend on its targets), each row with the march's
``eps_max_reached``, crease and wrinkle onsets. Each point is cached on its own
(:func:`points_dir`, keyed by the level, its parameters and the package version, written
atomically), so an interrupted sweep resumes where it stopped and a repeated one costs nothing.

Tasks run on a local process pool (``workers``, default the cores), in this process
(``workers = 1``), or on a running ``dask.distributed`` scheduler (``dask`` = its address
or a ``Client``; ``pip install 'skfsi[dask]'``).
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
from concurrent.futures import as_completed
from enum import StrEnum
from itertools import product
from pathlib import Path

from skfsi.cache import cached, digest, entry, numerics_tag, store
from skfsi.checks import check_alpha, check_finite
from skfsi.parallel import process_pool
from skfsi.registry import Point, answer, applies, get
from skfsi.rheology import PowerLaw

__all__ = ["PointStop", "grid", "points_dir", "run_task", "sweep", "write_table"]

#: The levels a sweep runs, by the names :func:`skfsi.questions.comparison.compare` and
#: :data:`skfsi.cache.NUMERICS` use.
LEVELS = ("rigid", "one-way", "second-order", "ale", "ale-to-crease")
INPUTS = ("level", "alpha", "f", "eps", "poiseuille", "h")


class PointStop(StrEnum):
    """How a sweep point ended (its row's ``stop``; ``reason`` says why in words)."""

    OK = "ok"
    NOT_REACHED = "not reached"     #: the ALE march stopped before the point's eps
    FAILED = "failed"               #: the level raised (bad parameters for it, say)


def _inputs(point: dict) -> tuple:
    """The point's inputs: :data:`INPUTS`, and ``flow_index`` in a power law (a Newtonian
    point keeps the key and the columns it had)."""
    return INPUTS + (("flow_index",) if "flow_index" in point else ())


def _key(point: dict) -> str:
    return digest({**{k: point[k] for k in _inputs(point)},
                   "version": numerics_tag(get(point["level"]).numerics)})


def points_dir() -> Path:
    """Default folder of the point cache: the cache's ``points`` (:mod:`skfsi.cache`)."""
    return entry("points", "")


def _cache_path(root: str, point: dict) -> Path:
    return Path(root) / point["level"] / f"{_key(point)}.json"


def _read_row(point: dict):
    """The reader of ``point``'s cache entry: a row of the same inputs, else an error."""
    def read(path: Path) -> dict:
        row = json.loads(path.read_text())
        if not isinstance(row, dict) or "stop" not in row or any(
                row.get(k) != point[k] for k in _inputs(point)):
            raise ValueError("not a sweep row of this point")
        if "area_cvx" in row and "volume" not in row:
            raise ValueError("a row from before the contour's volume: solved again")
        return row
    return read


def _write_row(path: Path, row: dict) -> None:
    store(path, text=json.dumps(row))


def _jsonable(d: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in d.items() if isinstance(v, (int, float, str, bool, type(None)))}


def _solve(level: str, alpha: float, h, points: list[dict]) -> list[dict]:
    """The level's outputs at ``points`` (all at ``alpha``), each with ``seconds``: its
    :class:`skfsi.registry.LevelState`'s values (:func:`skfsi.registry.answer`)."""
    n = points[0].get("flow_index", 1.0)
    states = answer(level, alpha, [Point(p["f"], p["poiseuille"], p["eps"]) for p in points], h,
                    medium=None if n == 1 else PowerLaw(n))
    return [{**s.values, "seconds": s.seconds,
             **({} if s.stop == "ok" else {"stop": PointStop(s.stop), "reason": s.reason})}
            for s in states]


def run_task(task: tuple) -> list[dict]:
    """Rows of one task ``(level, alpha, h, points, cache)``: cached ones read, the rest
    solved (a failure becomes each row's ``stop`` and ``reason``) and stored; an entry that
    cannot be read is solved again (:func:`skfsi.cache.cached`)."""
    level, alpha, h, points, root = task
    rows = [cached(_cache_path(root, p), _read_row(p)) for p in points]
    todo = [p for p, r in zip(points, rows, strict=True) if r is None]
    if todo:
        try:
            solved = _solve(level, alpha, h, todo)
        except (ValueError, ArithmeticError, RuntimeError) as err:
            solved = [{"seconds": 0.0, "stop": PointStop.FAILED, "reason": str(err)}
                      for _ in todo]
        fresh = iter(solved)
        for i, r in enumerate(rows):
            if r is None:
                row = _jsonable({**points[i], "stop": PointStop.OK, "reason": "",
                                 **next(fresh)})
                _write_row(_cache_path(root, row), row)
                rows[i] = row
    return rows


def grid(level: str, alphas, fs=(0.0,), eps=(0.1,), poiseuille: float = 1.0,
         h: float | None = None, cache: str | Path | None = None,
         flow_index: float = 1.0) -> list[tuple]:
    """The tasks of a sweep (module doc), in the order of the table's rows; ``cache``: the
    folder of the point cache (default :func:`points_dir`); ``flow_index``: the carrier
    fluid's power-law index in tube units (1: Newtonian; else a column of the rows)."""
    root = str(points_dir() if cache is None else cache)
    if level not in LEVELS:
        raise ValueError(f"level must be one of {LEVELS}, got {level!r}")
    n = PowerLaw(flow_index).flow_index
    if n != 1 and not applies(level, PowerLaw(n)):
        raise ValueError(f"the {level} level needs a Newtonian fluid (flow index 1), got "
                         f"{n:g}")
    if poiseuille not in (0.0, 1.0):
        raise ValueError(f"poiseuille must be 1 (flow) or 0 (no flow), got {poiseuille!r}")
    alphas = [check_alpha(a) for a in alphas]
    fs = [check_finite("f (body force)", f) for f in fs]
    eps = [check_finite("eps", e) for e in eps]
    if not (alphas and fs and eps):
        raise ValueError("empty grid: give at least one alpha, f and eps")
    if any(e <= 0 for e in eps):
        raise ValueError("eps must be positive")
    if poiseuille == 0 and 0.0 in fs:
        raise ValueError("no drive: without Poiseuille flow every f must be nonzero")
    tasks = []
    for a in alphas:
        points = [{"level": level, "alpha": a, "f": f, "eps": e, "poiseuille": poiseuille,
                   "h": h, **({} if n == 1 else {"flow_index": n})}
                  for f, e in product(fs, eps)]
        tasks += [(level, a, h, [p for p in points if p["f"] == f], root) for f in fs] \
            if get(level).per_drive else [(level, a, h, points, root)]
    return tasks


def sweep(tasks: list[tuple], workers: int | None = None, dask=None,
          progress: bool = False) -> list[dict]:
    """Run the tasks of :func:`grid` and return the rows in grid order.

    Parameters
    ----------
    tasks
        The tasks of :func:`grid` (one per size and drive; a task's points share a march).
    workers
        Processes of the pool (``None``: the cores; 1 runs the tasks in this process).
    dask
        A ``distributed.Client`` or a scheduler address to run the tasks on instead of the
        pool (``pip install 'skfsi[dask]'``), or ``None``.
    progress
        Show a progress bar (tqdm, on stderr) counting the points.
    """
    n_points = sum(len(t[3]) for t in tasks)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_points, unit="point", file=sys.stderr)
    results: dict[int, list] = {}

    def done(i, rows):
        results[i] = rows
        if bar is not None:
            bar.update(len(rows))

    workers = (os.cpu_count() or 1) if workers is None else max(1, int(workers))
    try:
        if dask is not None:
            client = _client(dask)
            futures = client.map(run_task, tasks, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            from distributed import as_completed as dask_completed

            for fut in dask_completed(futures):
                done(index[fut.key], fut.result())
        elif workers == 1 or len(tasks) == 1:
            for i, t in enumerate(tasks):
                done(i, run_task(t))
        else:
            with process_pool(min(workers, len(tasks))) as pool:
                futures = {pool.submit(run_task, t): i for i, t in enumerate(tasks)}
                for fut in as_completed(futures):
                    done(futures[fut], fut.result())
    finally:
        if bar is not None:
            bar.close()
    return [row for i in range(len(tasks)) for row in results[i]]


def _client(dask):
    try:
        from distributed import Client
    except ImportError:
        raise ValueError("--dask needs dask.distributed: pip install 'skfsi[dask]'") from None
    return dask if isinstance(dask, Client) else Client(dask)


def write_table(rows: list[dict], path: str | Path) -> Path:
    """CSV (default), or Parquet for a ``.parquet`` path (needs ``pyarrow``); the columns:
    the inputs first, then every output key in order of appearance."""
    path = Path(path)
    columns = list(INPUTS)
    for r in rows:
        columns += [k for k in r if k not in columns]
    if path.suffix == ".parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise ValueError("a .parquet table needs pyarrow: pip install pyarrow") from None
        pq.write_table(pa.Table.from_pylist([{c: r.get(c) for c in columns} for r in rows]),
                       path)
        return path
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=columns)
        w.writeheader()
        w.writerows(rows)
    return path
