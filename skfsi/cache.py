"""One cache for everything skfsi keeps between runs: a keyed get-or-compute.

Every entry lives in a folder of its kind (:data:`KINDS`) under :func:`cache_dir`, named by
the inputs that determine it and :func:`numerics_tag` (the package version, and the
numerics versions of the levels its numbers come from, :data:`NUMERICS`), so that a change
of any never reuses an entry computed before it. Entries are written atomically
(:func:`store`): a reader never sees half a file, and processes writing the same entry at
once leave one whole copy. An entry that cannot be read for any reason -- truncated by a
full disk or a partial copy, garbage, another format -- is rebuilt with one
:class:`CacheWarning`, never an error (:func:`get_or_compute`).
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import threading
import warnings
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

import numpy as np

__all__ = ["KINDS", "NUMERICS", "NUMERICS_INPUTS", "CacheWarning", "cache_dir", "cached",
           "clear_cache", "deferred_interrupt", "digest", "entries", "entry", "get_or_compute",
           "numerics_tag", "read_npz", "store"]

#: The environment variable naming the cache folder (CI and tests point it at a folder of
#: their own).
ENV = "SKFSI_MESH_DIR"

#: Numerics version of the meshing recipe and of each level: part of the key of every entry
#: that level's numbers enter (:func:`numerics_tag`). Bump one when a change moves its
#: numbers, and what is built on it is recomputed.
NUMERICS = {"mesh": 5, "rigid": 1, "one-way": 1, "second-order": 1, "ale": 1}
#: The versions whose numbers enter each level's.
NUMERICS_INPUTS = {"rigid": ("rigid",), "one-way": ("rigid", "one-way"),
                   "second-order": ("rigid", "one-way", "second-order"),
                   "ale": ("rigid", "one-way", "ale")}

#: The kinds of entry, each a folder of :func:`cache_dir`: what it holds.
KINDS = {
    "meshes": "meshes of the tube and its particle",
    "second-order": "second-order coefficients of a size and mesh",
    "leading-order": "the leading order on an ALE mesh: V0 and the surface displacement",
    "ale-tables": "ALE states over eps at one size and drive (the inverse problem's)",
    "points": "sweep and look-up table points, one file each",
    "map-points": "stability-map marches, one file each",
    "tables": "look-up tables built on first use",
}


class CacheWarning(UserWarning):
    """An entry of the cache could not be read and was rebuilt."""


def cache_dir() -> Path:
    """Folder of the cache: ``$SKFSI_MESH_DIR`` if set, else the platform's user cache
    folder (``platformdirs.user_cache_path('skfsi') / 'meshes'``: ``~/.cache/skfsi/meshes``
    on Linux, ``~/Library/Caches/skfsi/meshes`` on macOS) -- never the working folder."""
    if ENV in os.environ:
        return Path(os.environ[ENV])
    import platformdirs

    return platformdirs.user_cache_path("skfsi") / "meshes"


def entry(kind: str, name: str) -> Path:
    """The path of the entry ``name`` of ``kind``.

    Parameters
    ----------
    kind
        One of :data:`KINDS`.
    name
        The entry's file name.
    """
    if kind not in KINDS:
        raise ValueError(f"cache kind must be one of {tuple(KINDS)}, got {kind!r}")
    return cache_dir() / kind / name


def digest(spec: dict, length: int = 16) -> str:
    """A short hash of ``spec`` (JSON with sorted keys): the part of an entry's name that
    identifies its inputs."""
    return hashlib.sha1(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:length]


def numerics_tag(level: str) -> str:
    """Tag of every entry of ``level`` beyond its mesh (second-order coefficients, ALE
    tables, sweep points): the package version, the meshing recipe's and the numerics
    versions of the levels its numbers come from (:data:`NUMERICS_INPUTS`)."""
    from skfsi import __version__

    if level not in NUMERICS_INPUTS:
        raise ValueError(f"level must be one of {tuple(NUMERICS_INPUTS)}, got {level!r}")
    levels = "_".join(f"{k}{NUMERICS[k]}" for k in NUMERICS_INPUTS[level])
    return f"v{__version__}_r{NUMERICS['mesh']}_{levels}"


def store(path: Path, arrays: dict | None = None, text: str | None = None) -> Path:
    """Write a file atomically (a temporary file in the same folder, then renamed):
    ``arrays`` as ``.npz`` or ``text``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with tmp.open("wb" if arrays is not None else "w") as fh:
        if arrays is not None:
            np.savez(fh, **arrays)
        else:
            fh.write(text)
    os.replace(tmp, path)
    return path


def cached(path: Path, read: Callable, accept: Callable | None = None):
    """The value of the entry at ``path`` (``read(path)``), or ``None`` if there is none,
    it does not serve (``accept(value)`` false) or it cannot be read -- whatever ``read``
    raises (a truncated or garbled file, another format, a field it lacks); then one
    :class:`CacheWarning` names it, and the caller computes it again.

    Parameters
    ----------
    path
        The entry (:func:`entry`).
    read
        ``path -> value``; raises for an entry that is not one.
    accept
        ``value -> bool``: whether a value read serves (an entry made for a smaller
        request than this one does not; no warning).
    """
    path = Path(path)
    if not path.is_file():
        return None
    try:
        value = read(path)
    except Exception as err:       # anything unreadable is rebuilt, never an error
        warnings.warn(f"the cache entry {path} could not be read ({type(err).__name__}: "
                      f"{err}); it is computed again", CacheWarning, stacklevel=3)
        return None
    return value if accept is None or accept(value) else None


def get_or_compute(path: Path, compute: Callable, read: Callable, write: Callable,
                   use_cache: bool = True, accept: Callable | None = None):
    """The value of the entry at ``path`` if it serves (:func:`cached`), else
    ``compute()``, written by ``write(path, value)`` (through :func:`store`).

    Parameters
    ----------
    path
        The entry (:func:`entry`).
    compute
        ``() -> value``.
    read
        ``path -> value``; raises for an entry that is not one.
    write
        ``(path, value) -> None``.
    use_cache
        ``False``: compute, neither read nor write.
    accept
        As :func:`cached`.
    """
    if use_cache:
        value = cached(path, read, accept)
        if value is not None:
            return value
    value = compute()
    if use_cache:
        write(Path(path), value)
    return value


def entries(root: Path | None = None) -> dict[str, list[Path]]:
    """The files of the cache by kind (:data:`KINDS`; what lies outside them under
    ``'other'``).

    Parameters
    ----------
    root
        The cache's folder (``None``: :func:`cache_dir`).
    """
    root = cache_dir() if root is None else Path(root)
    out: dict[str, list[Path]] = {k: [] for k in (*KINDS, "other")}
    if not root.is_dir():
        return out
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        kind = path.relative_to(root).parts[0]
        out[kind if kind in KINDS and len(path.relative_to(root).parts) > 1
            else "other"].append(path)
    return out


def clear_cache(kind: str | None = None) -> int:
    """Delete the cache's entries of ``kind``; everything is rebuilt on demand. Returns how
    many files went.

    Parameters
    ----------
    kind
        One of :data:`KINDS`, or ``None``: every entry.
    """
    if kind is not None and kind not in KINDS:
        raise ValueError(f"cache kind must be one of {tuple(KINDS)}, got {kind!r}")
    found = entries()
    files = [p for k, ps in found.items() if kind in (None, k) for p in ps]
    root = cache_dir()
    for folder in ([root / kind] if kind else [root]):
        if folder.is_dir():
            shutil.rmtree(folder)
    return len(files)


@contextmanager
def deferred_interrupt():
    """A Ctrl-C inside the block is raised when it has finished: inside gmsh's callbacks a
    ``KeyboardInterrupt`` cannot be raised (it would print a traceback and be lost), and
    one inside ``np.load`` leaves a half-open archive whose clean-up prints a traceback."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    previous = signal.getsignal(signal.SIGINT)
    ignored = previous == signal.SIG_IGN
    signal.signal(signal.SIGINT, lambda signum, frame: ignored or caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def read_npz(path: Path) -> dict:
    """Every array of the ``.npz`` file ``path``, read whole with a Ctrl-C deferred
    (:func:`deferred_interrupt`)."""
    with deferred_interrupt(), Path(path).open("rb") as fh, np.load(fh) as data:
        return {k: data[k] for k in data.files}
