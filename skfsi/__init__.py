"""skfsi: an elastic particle translating along the axis of a tube in Stokes flow.

Levels of the model (see ``docs/guide.md``): the rigid sphere (:func:`rigid_sphere`), the
one-way coupled leading order (:mod:`skfsi.oneway`), the method of reflections
(:mod:`skfsi.reflections`) and the nonlinear ALE problem.
"""

from importlib import metadata as _metadata

from .geometry import MeshError, TubeMesh, build_mesh
from .params import MeshParams
from .results import WallFactors
from .stokes import RigidResult, free_particle, rigid_sphere

__all__ = ["MeshError", "MeshParams", "RigidResult", "TubeMesh", "WallFactors", "build_mesh",
           "free_particle", "rigid_sphere"]
#: The installed distribution's version (``pyproject.toml`` is its one source), part of every
#: cache key with the mesh recipe and the levels' numerics versions
#: (:func:`skfsi.geometry.numerics_tag`). Bumped when a level's numbers change (0.2.0: the
#: ALE mesh holds the wall; 0.3.0: the ALE corrector's contraction test and element-validity
#: check, which move reaches, and the crease and wrinkle onsets in its results; 0.3.1: the
#: solid's pressure through the cofactor and branch points passed, which move folds and
#: reaches; 0.3.2: the interface penalty's second-derivative jump and the mesh sliding along
#: the wall, which move reaches and the velocities at large eps; 0.3.3: the ALE level's
#: layered mesh, which moves its every number within the old mesh's error; 0.4.0: the cache
#: keys carry the levels' numerics versions). CHANGELOG.md has the rest.
try:
    __version__ = _metadata.version("skfsi")
except _metadata.PackageNotFoundError:      # a source tree on sys.path, not installed
    __version__ = "0+unknown"
