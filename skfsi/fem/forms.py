"""Weak forms, written with scikit-fem's decorators and the calculus of :mod:`skfsi.fem.axisym`.

All forms carry the axisymmetric weight ``r`` and omit the ``2 pi``.
"""

from __future__ import annotations

from skfem import BilinearForm, LinearForm
from skfem.helpers import dot

from skfsi.fem.axisym import div, radius, strain_inner

__all__ = ["divergence", "mass", "scalar_mass", "viscous", "viscous_law", "viscous_law_tangent",
           "viscous_weighted"]


@BilinearForm
def viscous(u, v, w):
    """``a(u, v) = int 2 e(u) : e(v) r dA`` (hoop term included).

    The symmetric-gradient form makes the residual of the Stokes equations the physical
    traction, which the reaction drag relies on.
    """
    r = radius(w)
    return 2.0 * strain_inner(u, v, r) * r


@LinearForm
def viscous_law(v, w):
    """The generalized Newtonian viscous residual at the velocity ``U = w['U']``,
    ``int 2 eta(g2) e(U) : e(v) r dA`` with ``eta = w['eta']`` the viscosity at the squared
    shear rate ``g2 = 2 e(U) : e(U)`` (hoop term included) at the quadrature points."""
    r = radius(w)
    return 2.0 * w["eta"] * strain_inner(w["U"], v, r) * r


@BilinearForm
def viscous_law_tangent(u, v, w):
    """The derivative of :func:`viscous_law` in ``U`` beyond the frozen-viscosity part
    (which is :func:`viscous` weighted by ``eta``): ``int 8 eta'(g2) (e(U) : e(u))
    (e(U) : e(v)) r dA``, ``eta' = w['deta'] = d eta / d g2``, since ``d g2 = 4 e(U) : e(u)``.
    Symmetric in ``u, v``."""
    r = radius(w)
    U = w["U"]
    return 8.0 * w["deta"] * strain_inner(U, u, r) * strain_inner(U, v, r) * r


@BilinearForm
def viscous_weighted(u, v, w):
    """``int 2 eta e(u) : e(v) r dA`` with ``eta = w['eta']`` at the quadrature points."""
    r = radius(w)
    return 2.0 * w["eta"] * strain_inner(u, v, r) * r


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
