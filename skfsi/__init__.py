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

#: Where each public name lives: ``name: module`` (the name is the module's attribute of the
#: same name), or ``name: (module, None)`` for a module itself.
_HOMES = {
    # the levels
    "rigid_sphere": "skfsi.levels.rigid", "free_particle": "skfsi.levels.rigid",
    "RigidResult": "skfsi.levels.rigid",
    "one_way": "skfsi.levels.oneway", "leading_order": "skfsi.levels.oneway",
    "one_way_series": "skfsi.levels.oneway", "phase_diagram": "skfsi.levels.oneway",
    "phase_diagram_series": "skfsi.levels.oneway", "OneWayResult": "skfsi.levels.oneway",
    "PhaseDiagram": "skfsi.levels.oneway",
    "second_order": "skfsi.levels.perturbation",
    "second_order_coefficients": "skfsi.levels.perturbation",
    "SecondOrderResult": "skfsi.levels.perturbation",
    "SeriesResult": "skfsi.levels.series",
    "ale": "skfsi.fsi.level", "inflated_particle": "skfsi.fsi.level",
    "AleResult": "skfsi.fsi.level", "AleSolid": "skfsi.fsi.options",
    "AleMesh": "skfsi.fsi.options", "AleMarch": "skfsi.fsi.options",
    # the questions asked of them
    "compare": "skfsi.questions.comparison", "CompareResult": "skfsi.questions.comparison",
    "predict": "skfsi.questions.prediction", "PredictResult": "skfsi.questions.prediction",
    "fit": "skfsi.questions.inverse", "FitResult": "skfsi.questions.inverse",
    "sweep": "skfsi.questions.sweeps",
    "stability_map": "skfsi.questions.reach", "StabilityMap": "skfsi.questions.reach",
    "physical": "skfsi.units", "quantity": "skfsi.units", "PhysicalProblem": "skfsi.units",
    "lut": "skfsi.cytometry", "emodulus": "skfsi.cytometry", "LookupTable": "skfsi.cytometry",
    "ModulusResult": "skfsi.cytometry",
    "WallFactors": "skfsi.results",
    # meshes
    "MeshParams": "skfsi.mesh", "TubeMesh": "skfsi.mesh", "MeshError": "skfsi.mesh",
    "build_mesh": "skfsi.mesh", "clear_cache": "skfsi.cache",
    # modules of several public functions: the series, post-processing, contours, figures
    "reflections": ("skfsi.levels.series", None), "post": ("skfsi.fem.post", None),
    "contour": ("skfsi.contour", None), "cytometry": ("skfsi.cytometry", None),
    "plotting": ("skfsi.plotting", None),
}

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
    "RigidResult", "SeriesResult", "WallFactors", "OneWayResult", "PhaseDiagram",
    "SecondOrderResult", "AleResult", "CompareResult", "PredictResult", "FitResult",
    "StabilityMap", "PhysicalProblem", "LookupTable", "ModulusResult",
    # meshes
    "MeshParams", "TubeMesh", "MeshError", "build_mesh", "clear_cache",
    # modules of several public functions: the series, post-processing, contours, figures
    "reflections", "post", "contour", "cytometry", "plotting",
    "__version__",
]


def __getattr__(name: str):
    """Import a public name from its home on first use (:data:`_HOMES`), and keep it."""
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'skfsi' has no attribute {name!r}")
    value = (_import_module(home[0]) if isinstance(home, tuple)
             else getattr(_import_module(home), name))
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
