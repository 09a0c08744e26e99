"""The constitutive fluxes of the ALE system at the quadrature points, and their exact
derivatives: the Newtonian or generalized Newtonian fluid on the moving mesh (Piola), the
neo-Hookean solid
(incompressible and compressible) and Hooke's law in the current configuration
(:mod:`skfsi.fsi.system` states the weak forms)."""

from __future__ import annotations

import numpy as np

from skfsi.fem.axisym import det2, identity_like, inv2, mat, tr, transpose
from skfsi.fsi.options import SOLID_LAWS

__all__ = ["check_law", "fluid_flux", "fluid_flux_derivative", "fluid_state", "solid_flux",
           "solid_flux_derivative", "solid_state"]


def fluid_state(Gd, dr, Gv, vr, p, R, viscosity=None):
    """Pointwise fluid quantities: returns a dict used by the residual and its derivative.

    The stress is ``-p I + eta (G + G^T)`` in the meridian plane and ``-p + 2 eta v_r / r``
    around the hoop, ``G = Grad v F^-1``; ``viscosity`` (a law of :mod:`skfsi.rheology`:
    ``eta`` and ``d eta / d g2`` of the squared shear rate ``g2 = 2 D : D = |G + G^T|^2 / 2
    + 2 (v_r / r)^2``), or ``None``: the Newtonian ``eta = 1``, computed without it (as is a
    law of flow index 1)."""
    F2 = identity_like(Gd) + Gd
    Ftt = 1.0 + dr / R
    Fi = inv2(F2)
    J = det2(F2) * Ftt
    r = R + dr
    G = mat(Gv, Fi)
    h = vr / r
    S = eta = deta = None
    if viscosity is not None and viscosity.flow_index != 1:
        S = G + transpose(G)
        g2 = 0.5 * tr(mat(S, S)) + 2 * h * h
        eta, deta = viscosity.viscosity(g2), viscosity.dviscosity(g2)
        sigma = -p * identity_like(Gd) + eta * S
        stt = -p + 2 * eta * h
    else:                           # the Newtonian stress, in its own order of operations
        sigma = -p * identity_like(Gd) + G + transpose(G)
        stt = -p + 2 * h
    return dict(F2=F2, Ftt=Ftt, Fi=Fi, J=J, r=r, G=G, h=h, sigma=sigma, stt=stt, R=R, Gv=Gv,
                S=S, eta=eta, deta=deta)


def fluid_flux(s):
    """``(A, a_tt, m)``: momentum ``A : Grad w + a_tt w_r``, mass ``m q`` (all times R)."""
    R = s["R"]
    A = s["J"] * mat(s["sigma"], transpose(s["Fi"])) * R
    att = s["J"] * s["stt"] / s["r"] * R
    m = s["J"] * (tr(s["G"]) + s["h"]) * R
    return A, att, m


def fluid_flux_derivative(s, Gv, Gd_, dr_, Gv_, vr_, p_):
    """Directional derivative of :func:`fluid_flux` for increments ``(d_, v_, p_)``."""
    R, J, Fi, r = s["R"], s["J"], s["Fi"], s["r"]
    dFi = -mat(mat(Fi, Gd_), Fi)
    dJ = J * (tr(mat(Fi, Gd_)) + (dr_ / R) / s["Ftt"])
    dG = mat(Gv_, Fi) + mat(Gv, dFi)
    dh = vr_ / r - s["h"] * dr_ / r
    if s["eta"] is not None:
        eta, S, h, dS = s["eta"], s["S"], s["h"], dG + transpose(dG)
        deta = s["deta"] * (tr(mat(S, dS)) + 4 * h * dh)
        dsigma = -p_ * identity_like(Gd_) + eta * dS + deta * S
        dstt = -p_ + 2 * (eta * dh + deta * h)
    else:
        dsigma = -p_ * identity_like(Gd_) + dG + transpose(dG)
        dstt = -p_ + 2 * dh
    FiT = transpose(Fi)
    dA = (dJ * mat(s["sigma"], FiT) + J * mat(dsigma, FiT)
          + J * mat(s["sigma"], transpose(dFi))) * R
    datt = (dJ * s["stt"] / r + J * dstt / r - J * s["stt"] * dr_ / r**2) * R
    dm = (dJ * (tr(s["G"]) + s["h"]) + J * (tr(dG) + dh)) * R
    return dA, datt, dm


def check_law(law: str, bulk: float | None = None) -> str:
    """``law`` if it is one of :data:`SOLID_LAWS` and fits ``bulk`` (the linear law is
    incompressible: no bulk parameter, Poisson ratio 1/2); a one-line ``ValueError``
    otherwise."""
    if law not in SOLID_LAWS:
        raise ValueError(f"law must be one of {SOLID_LAWS}, got {law!r}")
    if law == "linear" and bulk is not None:
        raise ValueError("the linear law is incompressible: nu must be 1/2 (no bulk parameter)")
    return law


def solid_state(Gd, dr, p, R, eps, bulk=None, law="neo-hookean"):
    """Pointwise solid quantities; ``bulk`` (``kappa``) selects the compressible variant,
    ``law`` the constitutive law (:data:`SOLID_LAWS`)."""
    F2 = identity_like(Gd) + Gd
    Ftt = 1.0 + dr / R
    Fi = inv2(F2)
    return dict(F2=F2, Ftt=Ftt, Fi=Fi, FiT=transpose(Fi), det=det2(F2), p=p, R=R, eps=eps,
                bulk=bulk, law=law)


def solid_flux(s):
    """``(P2 R, P_tt, c R)``: momentum ``P2 : Grad w R + P_tt w_r`` (``w_r / R`` times ``R``)
    and the pressure equation ``c``: ``det F2 F_tt - 1`` (incompressible) or, with a bulk
    parameter ``kappa``, ``ln J + eps p / kappa`` — the compressible neo-Hookean solid
    ``P = (F - F^-T) / eps + (kappa / eps) ln J F^-T`` in mixed form. The incompressible
    solid's pressure enters through the cofactor, ``-p J F^-T`` (the module docstring).

    ``law = 'linear'``: Hooke's law written in the current configuration, as Eulerian and
    ALE codes of a linear-elastic particle write it: the Cauchy stress ``sigma = (grad u +
    grad u^T) / eps - p I`` with ``grad u = I - F^-1`` the displacement gradient in the
    current coordinates (hoop ``2 u_r / (eps r) - p``), ``P = J sigma F^-T``, and ``J = 1``.
    Its small-strain limit is the neo-Hookean solid's (both are the leading order's); at
    finite strain they part."""
    if s["law"] == "linear":
        return _linear_flux(s)
    R, e = s["R"], s["eps"]
    J = s["det"] * s["Ftt"]
    g = J if s["bulk"] is None else 1.0
    P2 = (s["F2"] - s["FiT"]) / e - s["p"] * g * s["FiT"]
    Ptt = (s["Ftt"] - 1 / s["Ftt"]) / e - s["p"] * g / s["Ftt"]
    c = J - 1 if s["bulk"] is None else np.log(J) + e * s["p"] / s["bulk"]
    return P2 * R, Ptt, c * R


def _linear_cauchy(s):
    """Hooke's law in the current configuration (:func:`solid_flux`): the in-plane and hoop
    Cauchy stresses ``(2 I - F^-1 - F^-T) / eps - p I`` and ``2 (1 - 1/F_tt) / eps - p``."""
    Fi, e = s["Fi"], s["eps"]
    eye = identity_like(Fi)
    return (2 * eye - Fi - s["FiT"]) / e - s["p"] * eye, 2 * (1 - 1 / s["Ftt"]) / e - s["p"]


def _linear_flux(s):
    J = s["det"] * s["Ftt"]
    sigma, stt = _linear_cauchy(s)
    return J * mat(sigma, s["FiT"]) * s["R"], s["det"] * stt, (J - 1) * s["R"]


def _linear_flux_derivative(s, Gd_, dr_, p_):
    R, e, Fi, FiT, Ftt, det = s["R"], s["eps"], s["Fi"], s["FiT"], s["Ftt"], s["det"]
    J = det * Ftt
    sigma, stt = _linear_cauchy(s)
    dFi = -mat(mat(Fi, Gd_), Fi)
    dFtt = dr_ / R
    ddet = det * tr(mat(Fi, Gd_))
    dJ = ddet * Ftt + det * dFtt
    dsigma = -(dFi + transpose(dFi)) / e - p_ * identity_like(Fi)
    dstt = 2 * dFtt / Ftt**2 / e - p_
    dP2 = dJ * mat(sigma, FiT) + J * mat(dsigma, FiT) + J * mat(sigma, transpose(dFi))
    return dP2 * R, ddet * stt + det * dstt, dJ * R


def solid_flux_derivative(s, Gd_, dr_, p_):
    """Directional derivative of :func:`solid_flux` for increments ``(d_, p_)``."""
    if s["law"] == "linear":
        return _linear_flux_derivative(s, Gd_, dr_, p_)
    R, e, FiT, Ftt = s["R"], s["eps"], s["FiT"], s["Ftt"]
    dFtt = dr_ / R
    dFiT = -mat(mat(FiT, transpose(Gd_)), FiT)
    dlogJ = tr(mat(s["Fi"], Gd_)) + dFtt / Ftt
    if s["bulk"] is None:
        J = s["det"] * Ftt
        dP2 = (Gd_ - dFiT) / e - J * (p_ * FiT + s["p"] * (dFiT + dlogJ * FiT))
        dPtt = (1 + 1 / Ftt**2) * dFtt / e - s["det"] * (p_ + s["p"] * tr(mat(s["Fi"], Gd_)))
        dc = J * dlogJ
    else:
        dP2 = (Gd_ - dFiT) / e - p_ * FiT - s["p"] * dFiT
        dPtt = (1 + 1 / Ftt**2) * dFtt / e - p_ / Ftt + s["p"] * dFtt / Ftt**2
        dc = dlogJ + e * p_ / s["bulk"]
    return dP2 * R, dPtt, dc * R
