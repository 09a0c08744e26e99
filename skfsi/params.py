"""Parameters of the tube-and-particle problem, as frozen dataclasses.

Lengths are in tube radii, velocities in centre-line Poiseuille speeds, stresses in
``mu_f U_c / rho0`` (docs/model.md). Every dataclass validates itself on
construction and raises :class:`ValueError` with a one-line message.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["MeshParams", "canonical", "check_alpha", "check_finite", "check_positive"]

#: Smallest tube half-length allowed beyond the particle (tube radii). The disturbance of the
#: Poiseuille profile decays like ``exp(-4.47 |z|)``; a tube ending closer than this to the
#: particle changes the drag at the per-cent level.
MIN_CLEARANCE = 1.0

#: Half-length beyond which the tube truncation changes the drag by less than about 1e-7.
SAFE_HALF_LENGTH = 2.5

#: Default element size of the ALE level (``ale(h=None)``, ``skfsi ale``, ``skfsi compare``):
#: V within 2e-6 of its converged value at alpha = 0.6, 1-2.3 s per continuation step to
#: eps = 0.4 (benchmarks/README.md).
ALE_H = 0.08
#: Default targets in ``eps`` of an ALE march (``ale(eps=...)``, ``skfsi ale --eps``).
ALE_EPS = (0.05, 0.1, 0.2)
#: Default weight of the ALE level's interface penalty: ``PENALTY eps^2`` relative to the
#: shear modulus (:func:`skfsi.fsi.system.interface_penalty`; docs/research.md, "Where the ALE march
#: stops").
PENALTY = 5.0

#: Stability map (:mod:`skfsi.stability_map`): its load cases, marches and
#: default element size (coarser than the ALE level's 0.08: every point is a full march,
#: and the check of a fold repeats it on a mesh refined 1.5-fold).
MAP_LOADS = ("poiseuille", "body", "critical")
MAP_MARCHES = ("arclength", "natural", "picard")
MAP_H = 0.12


def check_finite(name: str, value: float) -> float:
    """Return ``float(value)`` or raise ``ValueError`` if it is not a finite number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return x


def check_positive(name: str, value: float) -> float:
    """Return ``float(value)`` or raise ``ValueError`` unless it is finite and > 0."""
    x = check_finite(name, value)
    if x <= 0:
        raise ValueError(f"{name} must be positive, got {value!r}")
    return x


def canonical(x: float) -> float:
    """``x`` to 12 significant digits: a geometric parameter that differs in the last bits
    (``np.linspace(0.1, 0.9, 9)[6]`` is 0.7000000000000001, ``0.12 / 1.5`` is
    0.07999999999999999) names the same mesh. (gmsh meshes a sphere of radius 0.7 and one
    1e-16 larger differently: 2979 and 2975 nodes at h = 0.12, and the coarse-mesh fold at
    that alpha moved from 0.25290 to 0.25416.)"""
    return float(f"{x:.12g}")


def check_alpha(alpha: float) -> float:
    """Return the blockage ratio ``alpha`` (:func:`canonical`) or raise ``ValueError``
    unless ``0 < alpha < 1``."""
    a = canonical(check_finite("alpha", alpha))
    if not 0.0 < a < 1.0:
        raise ValueError(f"alpha (particle radius / tube radius) must lie in (0, 1), got {alpha!r}")
    return a


@dataclass(frozen=True)
class MeshParams:
    """Geometry and resolution of the meridian mesh.

    Parameters
    ----------
    alpha
        Particle radius over tube radius, ``0 < alpha < 1``.
    h
        Element size in the near region ``|z| <= alpha + 1`` (the one resolution
        parameter). The sphere surface of a small particle, the sphere-wall gap and the
        far field derive their sizes from it (see :func:`skfsi.mesh.tube.size_field`).
    L
        Tube half-length: the tube is ``-L <= z <= L``.
    layered
        The ALE level's mesh (:func:`skfsi.mesh.tube.size_field`): a layer of small elements
        on the sphere surface, graded into both sides; the half ``z >= 0`` meshed and
        mirrored, so that the discrete problems keep the fore-aft symmetry of the continuous
        ones; the block ``|z| <= alpha + BLOCK`` meshed as a surface of its own. ``False``
        (the other levels): the surface elements half the near-field size, one surface.
    """

    alpha: float
    h: float = 0.05
    L: float = 3.0
    layered: bool = False

    def __post_init__(self):
        object.__setattr__(self, "alpha", check_alpha(self.alpha))
        h = canonical(check_positive("h (mesh size)", self.h))
        if h > 0.5:
            raise ValueError(f"h (mesh size) must be at most 0.5 tube radii, got {self.h!r}")
        if h < 2e-3:
            raise ValueError(f"h (mesh size) below 2e-3 would need millions of elements, got {h!r}")
        object.__setattr__(self, "h", h)
        L = canonical(check_positive("L (tube half-length)", self.L))
        if L < self.alpha + MIN_CLEARANCE:
            raise ValueError(
                f"tube too short: L = {L:g} must be at least alpha + {MIN_CLEARANCE:g} = "
                f"{self.alpha + MIN_CLEARANCE:g} for the far-field Poiseuille condition to hold"
            )
        object.__setattr__(self, "L", L)
        if not isinstance(self.layered, bool):
            raise ValueError(f"layered must be True or False, got {self.layered!r}")
