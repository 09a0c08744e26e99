"""When a cheaper level is enough: the one rule every question uses.

Each level of the expansion in ``eps`` leaves out the next order, and its error is estimated
by that term, relative to the quantity asked for, with ``s0 = eps max|u0| / alpha`` the
leading-order strain on the surface:

==================  ==========================  ================================================
level               velocity ``V``              shape (the displacement; ``E`` read off a
                                                table, ``eps`` fitted to a shape)
==================  ==========================  ================================================
rigid / one-way     ``eps^2 |V2| / scale``      ``s0``
second order        ``s0 eps^2 |V2| / scale``   ``2 s0^2``
ALE                 its mesh's (measured)       its mesh's (measured)
==================  ==========================  ================================================

(``V1 = 0``, so the rigid velocity's error is the second-order term; the second order's is
estimated as one more factor of the strain. The one-way shape ``eps u0`` leaves out
``eps^2 u1``, of relative size ``s0``; the second order's shape leaves out the next term,
measured against the ALE at 0.3 to 1.15 times ``2 s0^2``. A deformation ``1 - circularity`` is
quadratic in the shape's departure from the sphere, so its relative error is twice the
shape's; ``E ~ deform^(-1/2)`` and ``eps ~ deform^(1/2)`` halve it again.) ``scale`` is
the particle's speed ``|V0|``, or the drive's speed scale when the particle is (nearly)
pinned (:func:`skfsi.questions.prediction.choose`), or the centre-line speed.

**The rule.** The cheapest level whose estimate is within the tolerance
(:func:`cheapest`). Every threshold of the package is this rule at a stated tolerance:
:func:`skfsi.predict` and :func:`skfsi.compare` at the user's ``tol`` on ``V``; the one-way
level's small-strain warning at 25 % on the shape (:data:`ONE_WAY_SHAPE_TOL`); the look-up
tables' switch from the second order to the ALE at 0.25 % on ``E``
(:data:`TABLE_TOL`); :func:`skfsi.fit`'s at 2 % on ``eps`` (:data:`FIT_TOL`). The
documentation's accuracy page compares the estimates with the measured errors.
"""

from __future__ import annotations

import math

__all__ = ["FIT_TOL", "LEVELS", "ONE_WAY_SHAPE_TOL", "TABLE_TOL", "cheapest", "eps_bound",
           "shape_estimates", "strain_bound", "velocity_estimates"]

#: The levels the rule chooses between, cheapest first.
LEVELS = ("rigid", "second-order", "ale")

#: The one-way level warns when its shape's estimated error ``s0`` exceeds this.
ONE_WAY_SHAPE_TOL = 0.25

#: A look-up table's points come from the second order while its estimated error in ``E``
#: (``2 s0^2``) is within this, from the ALE beyond.
TABLE_TOL = 2.5e-3

#: :func:`skfsi.fit`'s forward model is the second order while its estimated error in the
#: fitted ``eps`` (``2 s0^2``) is within this, an ALE table beyond.
FIT_TOL = 0.02


def velocity_estimates(eps: float, V2: float, strain: float, scale: float = 1.0) -> dict:
    """The estimated relative errors in ``V`` of the rigid (one-way) and second-order levels:
    ``{"rigid": eps^2 |V2| / scale, "second-order": s0 eps^2 |V2| / scale}``.

    Parameters
    ----------
    eps
        The stiffness ratio.
    V2
        The second-order coefficient of the velocity, ``V = V0 + eps^2 V2 + ...``.
    strain
        The leading-order strain ``s0 = eps max|u0| / alpha``.
    scale
        The speed the error is relative to (default 1: the centre-line speed).
    """
    second = eps**2 * abs(V2) / scale
    return {"rigid": second, "second-order": strain * second}


def shape_estimates(strain: float) -> dict:
    """The estimated relative errors of the one-way and second-order shapes:
    ``{"rigid": s0, "second-order": 2 s0^2}`` (the one-way shape is the rigid level's).

    Parameters
    ----------
    strain
        The leading-order strain ``s0 = eps max|u0| / alpha``.
    """
    return {"rigid": strain, "second-order": 2 * strain**2}


def cheapest(estimates: dict, tol: float) -> str:
    """The first level of :data:`LEVELS` whose estimate is within ``tol`` (``'ale'`` when
    none is).

    Parameters
    ----------
    estimates
        Estimated relative errors by level (:func:`velocity_estimates`,
        :func:`shape_estimates`).
    tol
        The relative tolerance.
    """
    return next((lv for lv in LEVELS[:-1] if estimates[lv] <= tol), LEVELS[-1])


def strain_bound(level: str, tol: float) -> float:
    """The largest leading-order strain at which ``level``'s shape is within ``tol``
    (:func:`shape_estimates` inverted): ``tol`` for the one-way shape (``'rigid'``),
    ``sqrt(tol / 2)`` for the second order.

    Parameters
    ----------
    level
        ``'rigid'`` (the one-way shape) or ``'second-order'``.
    tol
        The relative tolerance on the shape.
    """
    if level == "rigid":
        return float(tol)
    if level == "second-order":
        return math.sqrt(tol / 2)
    raise ValueError(f"strain_bound: level must be 'rigid' or 'second-order', got {level!r}")


def eps_bound(V2: float, tol: float, scale: float = 1.0) -> float:
    """The largest ``eps`` at which the rigid (one-way) velocity is within ``tol`` times
    ``scale`` of the elastic one: ``sqrt(tol scale / |V2|)`` (``inf`` if ``V2 = 0``).

    Parameters
    ----------
    V2
        The second-order coefficient of the velocity.
    tol
        The relative tolerance.
    scale
        The speed it is relative to (default 1: the centre-line speed).
    """
    return math.inf if V2 == 0 else math.sqrt(tol * scale / abs(V2))
