"""skfsi: an elastic particle translating along the axis of a tube in Stokes flow.

The public API is this namespace (``__all__``): one function per level of the model --
the rigid sphere (:func:`rigid_sphere`; the series in :mod:`skfsi.reflections`), the one-way
coupled leading order (:func:`one_way`, :func:`phase_diagram`), the second order
(:func:`second_order`) and the nonlinear ALE problem (:func:`ale`) -- the questions asked of
them (:func:`compare`, :func:`predict`, :func:`fit`, :func:`sweep`, :func:`stability_map`,
with :func:`physical` for dimensional input; deformability cytometry's look-up tables and
moduli, :func:`lut` and :func:`emodulus`) and their ``*Result`` types, each with
``summary()``, ``save(path)`` and ``load(path)``.

Several of these functions share their name with the module that defines them
(``skfsi.ale`` is the function :func:`ale`); the modules' other names are imported from the
module, ``from skfsi.ale import mesh_params``. Each module's ``__all__`` lists its names for
the package's own use; names outside the namespace above may change between versions.
"""

from importlib import metadata as _metadata

#: The installed distribution's version (``pyproject.toml`` is its one source), part of every
#: cache key with the mesh recipe and the levels' numerics versions
#: (:func:`skfsi.geometry.numerics_tag`). Bumped when a level's numbers change (0.2.0: the
#: ALE mesh holds the wall; 0.3.0: the ALE corrector's contraction test and element-validity
#: check, which move reaches, and the crease and wrinkle onsets in its results; 0.3.1: the
#: solid's pressure through the cofactor and branch points passed, which move folds and
#: reaches; 0.3.2: the interface penalty's second-derivative jump and the mesh sliding along
#: the wall, which move reaches and the velocities at large eps; 0.3.3: the ALE level's
#: layered mesh, which moves its every number within the old mesh's error; 0.4.0: the cache
#: keys carry the levels' numerics versions; 0.5.0: one result format and one vocabulary;
#: 0.6.0: the contour's measures in results and sweep rows, one ALE march per sweep size).
#: CHANGELOG.md has the rest.
try:
    __version__ = _metadata.version("skfsi")
except _metadata.PackageNotFoundError:      # a source tree on sys.path, not installed
    __version__ = "0+unknown"

from . import contour, cytometry, plotting, post, reflections
from .ale import AleResult, ale, inflated_particle
from .compare import CompareResult, compare
from .cytometry import LookupTable, ModulusResult, emodulus, lut
from .fit import FitResult, fit
from .geometry import MeshError, TubeMesh, build_mesh, clear_cache
from .oneway import (
    OneWayResult,
    PhaseDiagram,
    leading_order,
    one_way,
    one_way_series,
    phase_diagram,
    phase_diagram_series,
)
from .params import MeshParams
from .predict import PredictResult, predict
from .reflections import SeriesResult
from .results import WallFactors
from .second_order import SecondOrderResult, second_order, second_order_coefficients
from .stability_map import StabilityMap, stability_map
from .stokes import RigidResult, free_particle, rigid_sphere
from .sweep import sweep
from .units import PhysicalProblem, physical, quantity

__all__ = [
    # the levels
    "rigid_sphere", "free_particle", "one_way", "leading_order",
    "one_way_series", "phase_diagram", "phase_diagram_series", "second_order",
    "second_order_coefficients", "ale", "inflated_particle",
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

