"""The ALE level's choices and defaults, beside the level (and cheap to import: the command
line reads them for its help)."""

from __future__ import annotations

__all__ = ["ALE_EPS", "ALE_H", "EPS_START", "ITERATIONS", "MESH_MODELS", "PENALTY",
           "SOLID_LAWS"]

#: Default element size of the ALE level's layered mesh: ``V`` within 2e-6 of its converged
#: value at ``alpha = 0.6`` (docs/ale.md).
ALE_H = 0.08
#: Default targets in ``eps`` of an ALE march.
ALE_EPS = (0.05, 0.1, 0.2)
#: Default weight of the interface penalty: ``PENALTY eps^2`` relative to the shear modulus
#: (:func:`skfsi.fsi.system.interface_penalty`; docs/research.md, "Where the ALE march
#: stops").
PENALTY = 5.0
#: Where every march starts (Newton from the rigid state); a fixed value, so that the path
#: does not depend on the targets.
EPS_START = 1e-4
#: The nonlinear iterations: monolithic Newton, or partitioned Picard.
ITERATIONS = ("newton", "picard")
#: The mesh-motion equations.
MESH_MODELS = ("elastic", "harmonic")
#: The particle's constitutive laws (:func:`skfsi.fsi.system.solid_flux`).
SOLID_LAWS = ("neo-hookean", "linear")
