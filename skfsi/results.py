"""Result types shared by the solver levels (no finite-element dependency).

:class:`Result` gives every ``*Result`` dataclass of the package the same three methods and
one notion of equality. A result's value is its fields with ``compare=True`` (its inputs,
numbers and surface fields); fields with ``compare=False`` hold the live objects behind it
(operators, meshes, solver states), which are neither saved nor compared. ``load(save(r))``
equals ``r``.
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import math
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path

import numpy as np

__all__ = ["Result", "WallFactors", "package_version", "same", "velocity_from_factors"]

#: The file formats of :meth:`Result.save`, by suffix.
FORMATS = (".npz", ".json")


def _encode(value, arrays: dict | None = None, name: str = ""):
    """``value`` as JSON-ready data: arrays (into ``arrays`` under ``name`` at the top level
    of an ``.npz``, inline otherwise), tuples and dataclasses tagged so :func:`_decode`
    returns the same types."""
    if isinstance(value, np.ndarray):
        if arrays is not None:
            arrays[name] = value
            return {"__npz__": name}
        return {"__array__": value.tolist(), "dtype": value.dtype.str}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        cls = type(value)
        return {"__dataclass__": f"{cls.__module__}:{cls.__qualname__}",
                "fields": {f.name: _encode(getattr(value, f.name))
                           for f in dataclasses.fields(value) if f.init and f.compare}}
    if isinstance(value, Enum):
        cls = type(value)
        return {"__enum__": f"{cls.__module__}:{cls.__qualname__}", "value": value.value}
    if isinstance(value, tuple):
        return {"__tuple__": [_encode(v) for v in value]}
    if isinstance(value, list):
        return [_encode(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _encode(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        return value.item()
    return value


def _decode(value, arrays=None):
    if isinstance(value, list):
        return [_decode(v, arrays) for v in value]
    if not isinstance(value, dict):
        return value
    if "__npz__" in value:
        return arrays[value["__npz__"]]
    if "__array__" in value:
        return np.array(value["__array__"], dtype=value["dtype"])
    if "__tuple__" in value:
        return tuple(_decode(v, arrays) for v in value["__tuple__"])
    if "__dataclass__" in value:
        return _type(value["__dataclass__"])(**{k: _decode(v, arrays)
                                                for k, v in value["fields"].items()})
    if "__enum__" in value:
        return _type(value["__enum__"])(value["value"])
    return {k: _decode(v, arrays) for k, v in value.items()}


def _holds_array(value) -> bool:
    if isinstance(value, np.ndarray):
        return True
    if isinstance(value, list | tuple):
        return any(map(_holds_array, value))
    if isinstance(value, dict):
        return any(map(_holds_array, value.values()))
    return False


def _plain(value):
    """``value`` as plain JSON data (tuples as lists, dataclasses as dicts)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {k: _plain(v) for k, v in dataclasses.asdict(value).items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, np.generic):
        return value.item()
    return value


def package_version() -> str:
    """The installed package's version (the default of every result's ``version``)."""
    from skfsi import __version__

    return __version__


#: Where the modules of version 0.6 went (the layout of docs/architecture.md): a result saved
#: by 0.6 names its types by their old modules, and loads by these.
MOVED = {
    "skfsi.geometry": "skfsi.mesh.tube", "skfsi.params": "skfsi.mesh.params",
    "skfsi.post": "skfsi.fem.post",
    "skfsi.stokes": "skfsi.levels.rigid", "skfsi.reflections": "skfsi.levels.series",
    "skfsi.oneway": "skfsi.levels.oneway", "skfsi.second_order": "skfsi.levels.perturbation",
    "skfsi.elasticity": "skfsi.levels.elasticity", "skfsi.coupled": "skfsi.fsi.system",
    "skfsi.stability": "skfsi.fsi.onsets", "skfsi.ale": "skfsi.fsi.level",
    "skfsi.solvers": "skfsi.continuation", "skfsi.compare": "skfsi.questions.comparison",
    "skfsi.predict": "skfsi.questions.prediction", "skfsi.fit": "skfsi.questions.inverse",
    "skfsi.sweep": "skfsi.questions.sweeps", "skfsi.stability_map": "skfsi.questions.reach",
}


def _type(name: str) -> type:
    """The class ``'module:qualname'`` (of a dataclass or an enum in a saved result; a
    module of 0.6 through :data:`MOVED`)."""
    module, qualname = name.split(":")
    if module.split(".")[0] != "skfsi":
        raise ValueError(f"a saved result names the type {name!r}, not one of skfsi's")
    try:
        return getattr(importlib.import_module(MOVED.get(module, module)), qualname)
    except (ImportError, AttributeError):
        raise ValueError(f"a saved result names the type {name!r}, which this version of "
                         f"skfsi does not have") from None


def same(a, b) -> bool:
    """Whether two values are equal, arrays elementwise with NaN equal to NaN (the
    equality of :class:`Result`)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape
                and bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc")))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return type(a) is type(b) and all(
            same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a)
            if f.compare)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return type(a) is type(b) and len(a) == len(b) and all(map(same, a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    return bool(a == b)


class Result:
    """What every ``*Result`` dataclass can do: ``summary``, ``report``, ``save``, ``load``,
    ``==``.

    A subclass is a frozen dataclass with ``eq=False`` and a ``version`` field; ``_SUFFIX``
    is the format :meth:`save` uses for a path without one of :data:`FORMATS`, and
    :meth:`_restore` rebuilds the live objects a loaded result can have cheaply (default:
    none).

    Attributes
    ----------
    version
        The package version that computed the result.
    seconds
        Wall time of the computation (where the result records one).
    """

    _SUFFIX = ".npz"

    def _values(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.init and f.compare}

    def __eq__(self, other) -> bool:
        return type(self) is type(other) and same(self, other)

    __hash__ = None

    def summary(self) -> dict:
        """The result's inputs and numbers as a JSON-ready dictionary: every field but the
        arrays and what holds them (the surface fields, in :meth:`save`'s file) and the
        fields marked ``metadata={"summary": False}`` (long histories)."""
        skip = {f.name for f in dataclasses.fields(self) if not f.metadata.get("summary", True)}
        return {k: _plain(v) for k, v in self._values().items()
                if k not in skip and not _holds_array(v)}

    def report(self) -> str:
        """The result for a person to read (what ``skfsi COMMAND`` prints): here its
        :meth:`summary`, a ``name = value`` line each; the result types override it with
        their tables."""
        return "\n".join(f"{k} = {v}" for k, v in self.summary().items())

    def save(self, path: str | Path) -> Path:
        """Write the result's value to ``path`` and return the path written: ``.npz``
        (arrays binary, the rest as JSON in it) or ``.json`` (all of it as text); a path
        without one of those suffixes gets the class's own. Written atomically
        (:func:`skfsi.cache.store`), so a cache entry is never read half-written."""
        from skfsi.cache import store

        path = Path(path)
        if path.suffix not in FORMATS:
            path = path.with_name(path.name + self._SUFFIX)
        head = {"type": f"{type(self).__module__}:{type(self).__qualname__}"}
        if path.suffix == ".json":
            fields = _encode(self._values())
            store(path, text=json.dumps({**head, "fields": fields}, indent=1))
        else:
            arrays = {}
            fields = {k: _encode(v, arrays, k) for k, v in self._values().items()}
            store(path, {"fields": json.dumps({**head, "fields": fields}), **arrays})
        return path

    @classmethod
    def load(cls, path: str | Path):
        """Read a result written by :meth:`save` (``path`` with or without its suffix)."""
        path = Path(path)
        if path.suffix not in FORMATS:
            path = path.with_name(path.name + cls._SUFFIX)
        if path.suffix == ".json":
            data, arrays = json.loads(path.read_text()), None
        else:
            from skfsi.cache import read_npz

            arrays = read_npz(path)
            data = json.loads(str(arrays.pop("fields"))) if "fields" in arrays else {}
        if "type" not in data:
            return cls._legacy(path, data, arrays)
        if _type(data["type"]) is not cls:
            raise ValueError(f"{path} holds a {data.get('type')}, not a {cls.__qualname__}")
        return cls._restore({k: _decode(v, arrays) for k, v in data["fields"].items()})

    @classmethod
    def _restore(cls, values: dict):
        return cls(**values)

    @classmethod
    def _legacy(cls, path: Path, data: dict, arrays: dict | None):
        """A file of an earlier format (``data``: its JSON, ``arrays``: its ``.npz``
        entries); the classes that still read one override this."""
        raise ValueError(f"{path} was not written by {cls.__qualname__}.save of this version")



@dataclass(frozen=True, eq=False)
class WallFactors(Result):
    """Leading-order rigid-sphere scalars, whatever method produced them.

    Attributes
    ----------
    alpha, f
        Blockage ratio and body-force density.
    D, K
        Wall-correction factors: ``F_z = 6 pi alpha (D - V K)``.
    V_hat, V_tilde, V0
        ``D/K``, ``2 alpha^2 f / (9 K)`` and their sum, the force-free velocity.
    ndofs
        Unknowns of the discrete problem (FEM unknowns, or ``2N`` series coefficients).
    seconds
        Wall time of the solve.
    version
        The package version that computed it.
    """

    alpha: float
    f: float
    D: float
    K: float
    V_hat: float
    V_tilde: float
    V0: float
    ndofs: int
    seconds: float
    version: str = field(default_factory=package_version, kw_only=True)

    METHOD = "?"

    def summary(self) -> dict:
        """Scalars as a JSON-ready dictionary, with ``method`` (``'fem'`` or
        ``'reflections'``)."""
        return {**super().summary(), "method": self.METHOD}


def velocity_from_factors(D: float, K: float, alpha: float, f: float) -> tuple[float, float]:
    """``(V_hat, V_tilde) = (D/K, 2 alpha^2 f / (9 K))`` from the force balance
    ``6 pi alpha (D - V K) + f (4/3) pi alpha^3 = 0``."""
    return D / K, 2.0 * alpha**2 * f / (9.0 * K)
