"""Studies: one per result of the paper, each ``run(quick=False)`` (computes, prints its key
numbers) and ``plot(data, ax=None)`` (draws); ``skfsi study NAME`` runs one and writes its
figure and data.

They sit on top of the package: only :mod:`skfsi.cli` imports them.
"""

from __future__ import annotations

import dataclasses
from importlib import import_module

import numpy as np

__all__ = ["FIGURES", "MODULES", "describe", "jsonable", "load"]

#: Each study and the figure(s) of the paper it reproduces.
FIGURES = {
    "wall_factors": "Fig. 2",
    "velocity_alpha": "Figs. 3a, 6a",
    "rigid_convergence": "cf. Fig. B.2",
    "phase_diagram": "Fig. 8",
    "stress_range": "Fig. 9",
    "first_order_flow": "Fig. 10",
    "ale_departure": "Figs. 3b, 5, 6b",
    "surface_shapes": "Figs. 4, 7",
    "reflection_convergence": "Fig. A.1",
    "sphere_modes": "Fig. A.2",
    "verification": "Figs. B.1, B.2",
    "compressibility": "outlook (Murata 1980)",
    "rtdc": "RT-DC look-up table against dclab's LE-2D-FEM-19",
    "he_table": "RT-DC table in a power law against dclab's HE-2D-FEM-22",
    "scaling_cost": "what dclab's effective-viscosity scaling of HE-2D-FEM-22 costs",
}


#: The studies whose module is named otherwise (no module shares a name with a function).
MODULES = {"phase_diagram": "critical_force", "first_order_flow": "flows"}


def load(name: str):
    """The study module ``name`` (one of :data:`FIGURES`)."""
    if name not in FIGURES:
        raise ValueError(f"unknown study {name!r}; choose one of {', '.join(FIGURES)} or 'all'")
    return import_module(f"{__name__}.{MODULES.get(name, name)}")


def describe(name: str) -> str:
    """The first line of the study's docstring."""
    return (load(name).__doc__ or "").strip().splitlines()[0]


def jsonable(data):
    """A study's data as JSON-ready values: arrays as lists, results by their ``summary()``,
    dataclasses by their fields; what has neither (a solver's spaces, say) is left out."""
    if isinstance(data, dict):
        out = {str(k): jsonable(v) for k, v in data.items()}
        return {k: v for k, v in out.items() if v is not _SKIP}
    if isinstance(data, (list, tuple)):
        return [v for v in map(jsonable, data) if v is not _SKIP]
    if isinstance(data, np.ndarray):
        return data.tolist()
    if isinstance(data, np.generic):
        return data.item()
    if data is None or isinstance(data, (bool, int, float, str)):
        return data
    if callable(getattr(data, "summary", None)):
        return jsonable(data.summary())
    if dataclasses.is_dataclass(data):
        return jsonable({f.name: getattr(data, f.name) for f in dataclasses.fields(data)})
    return _SKIP


_SKIP = object()
