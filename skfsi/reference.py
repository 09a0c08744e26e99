"""Closed forms and published values the solvers are checked against.

Each function cites its source; none is used by a solver.
"""

from __future__ import annotations

import math

__all__ = ["faxen_V_hat", "haberman_sayre_K", "lubrication_K", "lubrication_V_hat", "stokes_drag"]

#: Published values at ``alpha = 0.6`` (the paper, Figs. 2, 8-10): ``V_hat``, ``K`` and the
#: body forces that give the listed leading-order velocities ``V0``.
PUBLISHED_ALPHA_06 = {
    "V_hat": 0.777,
    "K": 11.09,
    "f_to_V0": {-107.7: 0.0, -39.3: 0.493, 31.0: 1.0, 100.3: 1.5},
}

#: Lubrication limit of the translation factor (Bungay & Brenner 1973):
#: ``K (1 - alpha)^(5/2) -> 9 pi sqrt(2) / 24`` as ``alpha -> 1``.
BUNGAY_BRENNER_K = 9.0 * math.pi * math.sqrt(2.0) / 24.0


def haberman_sayre_K(alpha: float) -> float:
    """Translation factor of a sphere on the tube axis, Haberman & Sayre (1958).

    ``K = (1 - 0.75857 a^5) / (1 - 2.1050 a + 2.0865 a^3 - 1.7068 a^5 + 0.72603 a^6)``;
    accurate to about 0.05 % for ``alpha <= 0.3``, badly wrong beyond 0.5.
    """
    a = alpha
    return (1 - 0.75857 * a**5) / (1 - 2.1050 * a + 2.0865 * a**3 - 1.7068 * a**5
                                   + 0.72603 * a**6)


def faxen_V_hat(alpha: float) -> float:
    """Small-sphere velocity in Poiseuille flow from Faxen's law, ``1 - 2 alpha^2 / 3``.

    It is also the limit of ``D`` as ``alpha -> 0`` (where ``K -> 1``).
    """
    return 1.0 - 2.0 * alpha**2 / 3.0


def stokes_drag(alpha: float, U: float = 1.0) -> float:
    """Stokes' drag ``-6 pi alpha U`` on a sphere translating at ``U`` in unbounded fluid."""
    return -6.0 * math.pi * alpha * U


def lubrication_K(alpha: float) -> float:
    """Leading lubrication term ``(9 pi sqrt(2) / 24) (1 - alpha)^(-5/2)`` (Bungay & Brenner)."""
    return BUNGAY_BRENNER_K * (1.0 - alpha) ** -2.5


def lubrication_V_hat(alpha: float) -> float:
    """Tight-fit limit of ``V_hat`` (the lubrication theory of Bungay & Brenner 1973):
    ``V_hat -> (1 + 4 h0 / 3) / 2`` with the gap ``h0 = 1 - alpha``.

    The sphere leaks the flux ``Q = pi / 2`` of the Poiseuille flow ``1 - r^2`` through
    the gap ``h = h0 + z^2 / (2 alpha)``: there ``dp/dz = 12 (pi V - Q) / (2 pi h^3) - 6 V /
    h^2`` (moving sphere, fixed wall), and the force, ``-pi`` times the pressure drop at
    ``O(h0^-5/2)`` and ``O(h0^-3/2)``, vanishes when ``pi V - Q = (4 pi / 3) V h0`` (the
    integrals of ``h^-3`` and ``h^-2`` are ``3 pi / 8`` and ``pi / 2`` times ``sqrt(2
    alpha) h0^-5/2``, ``h0^-3/2``): the mean speed 1/2 plus ``2 h0 / 3``. Same integrals
    as :func:`lubrication_K`; against the converged series the error is ``0.11 h0^2``.
    """
    return 0.5 + 2.0 * (1.0 - alpha) / 3.0
