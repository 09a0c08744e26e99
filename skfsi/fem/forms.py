"""Weak forms, written with scikit-fem's decorators and the calculus of :mod:`skfsi.fem.axisym`.

All forms carry the axisymmetric weight ``r`` and omit the ``2 pi``.
"""

from __future__ import annotations

from skfem import BilinearForm
from skfem.helpers import dot

from skfsi.fem.axisym import div, radius, strain_inner

__all__ = ["divergence", "mass", "scalar_mass", "viscous"]


@BilinearForm
def viscous(u, v, w):
    """``a(u, v) = int 2 e(u) : e(v) r dA`` (hoop term included).

    The symmetric-gradient form makes the residual of the Stokes equations the physical
    traction, which the reaction drag relies on.
    """
    r = radius(w)
    return 2.0 * strain_inner(u, v, r) * r


@BilinearForm
def divergence(u, q, w):
    """``b(u, q) = -int q div u r dA`` (trial ``u`` vector, test ``q`` scalar)."""
    r = radius(w)
    return -div(u, r) * q * r


@BilinearForm
def scalar_mass(p, q, w):
    """``int p q r dA`` (a pressure mass matrix)."""
    return p * q * radius(w)


@BilinearForm
def mass(u, v, w):
    """``m(u, v) = int u . v r`` on cells or facets."""
    return dot(u, v) * radius(w)
