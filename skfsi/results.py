"""Result types shared by the solver levels (no finite-element dependency)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["WallFactors", "velocity_from_factors"]


@dataclass(frozen=True, eq=False)
class WallFactors:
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

    METHOD = "?"
    _KEYS = ("alpha", "f", "D", "K", "V_hat", "V_tilde", "V0", "ndofs", "seconds")

    def summary(self) -> dict:
        """Scalars as a JSON-ready dictionary (the same keys for every method)."""
        out = {k: getattr(self, k) for k in self._KEYS}
        out["method"] = self.METHOD
        return out


def velocity_from_factors(D: float, K: float, alpha: float, f: float) -> tuple[float, float]:
    """``(V_hat, V_tilde) = (D/K, 2 alpha^2 f / (9 K))`` from the force balance
    ``6 pi alpha (D - V K) + f (4/3) pi alpha^3 = 0``."""
    return D / K, 2.0 * alpha**2 * f / (9.0 * K)
