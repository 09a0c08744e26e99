"""skfsi: an elastic particle translating along the axis of a tube in Stokes flow.

The public API is this namespace (``__all__``): one function per level of the model --
the rigid sphere (:func:`rigid_sphere`; the series in :mod:`skfsi.reflections`), the one-way
coupled leading order (:func:`one_way`, :func:`phase_diagram`), the second order
(:func:`second_order`) and the nonlinear ALE problem (:func:`ale`) -- the questions asked of
them (:func:`compare`, :func:`predict`, :func:`fit`, :func:`sweep`, :func:`stability_map`,
with :func:`physical` for dimensional input; deformability cytometry's look-up tables and
moduli, :func:`lut` and :func:`emodulus`) and their ``*Result`` types, each with
``summary()``, ``report()``, ``save(path)`` and ``load(path)``.

The package's folders are its layers (docs/architecture.md): ``mesh``, ``fem``,
``continuation``, ``levels``, ``fsi`` (the nonlinear level), ``questions``, ``cytometry``,
``cli`` and ``studies``. Each name below is imported from its home on first use (SPEC 1),
so ``import skfsi`` loads no finite-element code.
"""

from importlib import import_module as _import_module
from importlib import metadata as _metadata

#: The installed distribution's version (``pyproject.toml`` is its one source), part of every
#: cache key with the mesh recipe and the levels' numerics versions (:mod:`skfsi.cache`).
try:
    __version__ = _metadata.version("skfsi")
except _metadata.PackageNotFoundError:      # a source tree on sys.path, not installed
    __version__ = "0+unknown"

#: Where each public name lives: the module of which it is the attribute of the same name.
_HOMES = {name: module for module, names in (
    ("skfsi.levels.rigid", ("rigid_sphere", "free_particle", "RigidResult", "RigidFlowResult")),
    ("skfsi.levels.oneway", ("one_way", "leading_order", "one_way_series", "phase_diagram",
                             "phase_diagram_series", "OneWayResult", "PhaseDiagram")),
    ("skfsi.levels.perturbation", ("second_order", "second_order_coefficients",
                                   "SecondOrderResult")),
    ("skfsi.levels.series", ("SeriesResult",)),
    ("skfsi.fsi.level", ("ale", "inflated_particle", "AleResult")),
    ("skfsi.fsi.options", ("AleSolid", "AleMesh", "AleMarch")),
    ("skfsi.questions.comparison", ("compare", "CompareResult")),
    ("skfsi.questions.prediction", ("predict", "PredictResult")),
    ("skfsi.questions.inverse", ("fit", "FitResult")),
    ("skfsi.questions.sweeps", ("sweep",)),
    ("skfsi.questions.reach", ("stability_map", "StabilityMap")),
    ("skfsi.units", ("physical", "quantity", "PhysicalProblem")),
    ("skfsi.cytometry", ("lut", "emodulus", "LookupTable", "ModulusResult")),
    ("skfsi.results", ("WallFactors",)),
    ("skfsi.mesh", ("MeshParams", "TubeMesh", "MeshError", "build_mesh")),
    ("skfsi.cache", ("clear_cache",)),
) for name in names}
#: The public modules: the series, post-processing, contours, cytometry, figures, fluids.
_MODULES = {"reflections": "skfsi.levels.series", "post": "skfsi.fem.post",
            "contour": "skfsi.contour", "cytometry": "skfsi.cytometry",
            "plotting": "skfsi.plotting", "rheology": "skfsi.rheology"}

__all__ = [
    # the levels
    "rigid_sphere", "free_particle", "one_way", "leading_order",
    "one_way_series", "phase_diagram", "phase_diagram_series", "second_order",
    "second_order_coefficients", "ale", "inflated_particle",
    # the ALE level's options
    "AleSolid", "AleMesh", "AleMarch",
    # the questions asked of them
    "compare", "predict", "fit", "sweep", "stability_map", "physical", "quantity",
    "lut", "emodulus",
    # results
    "RigidResult", "RigidFlowResult", "SeriesResult", "WallFactors", "OneWayResult", "PhaseDiagram",
    "SecondOrderResult", "AleResult", "CompareResult", "PredictResult", "FitResult",
    "StabilityMap", "PhysicalProblem", "LookupTable", "ModulusResult",
    # meshes
    "MeshParams", "TubeMesh", "MeshError", "build_mesh", "clear_cache",
    # modules of several public functions: the series, post-processing, contours, figures
    "reflections", "post", "contour", "cytometry", "plotting", "rheology",
    "__version__",
]


def __getattr__(name: str):
    """Import a public name from its home on first use (:data:`_HOMES`, :data:`_MODULES`),
    and keep it."""
    if name in _MODULES:
        value = _import_module(_MODULES[name])
    elif name in _HOMES:
        value = getattr(_import_module(_HOMES[name]), name)
    else:
        raise AttributeError(f"module 'skfsi' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
