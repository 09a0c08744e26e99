"""Checks of the inputs every level shares: one-line ``ValueError`` messages for bad
numbers, and the canonical form of a geometric parameter."""

from __future__ import annotations

import math

__all__ = ["canonical", "check_alpha", "check_field", "check_finite", "check_positive"]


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


def check_field(owner, name: str, low: float | None = None, high: float | None = None, *,
                open_low: bool = False, open_high: bool = False) -> float:
    """``getattr(owner, name)`` of an options dataclass as a float, or a one-line
    ``ValueError`` naming ``Type.name`` unless it is finite and within ``[low, high]``
    (``open_low``, ``open_high``: without that end; ``None``: unbounded there)."""
    value = getattr(owner, name)
    where = f"{type(owner).__name__}.{name}"
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{where} must be a number, got {value!r}") from None
    inside = math.isfinite(x) and (low is None or (x > low if open_low else x >= low)) and (
        high is None or (x < high if open_high else x <= high))
    if not inside:
        bounds = ("" if low is None else f" {'>' if open_low else '>='} {low}") + (
            "" if high is None else f"{' and' if low is not None else ''} "
                                    f"{'<' if open_high else '<='} {high}")
        raise ValueError(f"{where} must be finite{bounds}, got {value!r}")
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
