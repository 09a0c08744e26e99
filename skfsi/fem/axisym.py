"""Axisymmetric calculus in the meridian plane ``(z, r)``.

Every integral of the package carries the weight ``r`` (the ``2 pi`` of a physical volume
or force is added where a physical quantity is reported). A vector field ``u`` has
components ``(u_z, u_r)`` and no swirl; its gradient is the 3x3 tensor

::

    grad u = [[du_z/dz, du_z/dr, 0      ],
              [du_r/dz, du_r/dr, 0      ],
              [0,       0,       u_r / r]]

so the divergence and the strain pick up the hoop term ``u_r / r``. The functions take
scikit-fem :class:`~skfem.element.DiscreteField` objects (``u[i]``, ``u.grad``) at
quadrature points and the radius ``r = w.x[1]``.
"""

from __future__ import annotations

import numpy as np
from skfem.helpers import ddot, sym_grad

__all__ = ["deformation", "det2", "div", "hoop", "identity_like", "inv2", "mat", "radius",
           "spherical_components", "spherical_stress", "strain", "strain_inner", "stress_inner",
           "tr", "transpose"]

TWO_PI = 2.0 * np.pi


def radius(w) -> np.ndarray:
    """The radius ``r`` at the quadrature points of the form's ``w``."""
    return w.x[1]


def hoop(u, r) -> np.ndarray:
    """Hoop component ``e_tt = u_r / r`` of the gradient of a vector field."""
    return u[1] / r


def div(u, r) -> np.ndarray:
    """Axisymmetric divergence ``du_z/dz + du_r/dr + u_r/r``."""
    return u.grad[0][0] + u.grad[1][1] + hoop(u, r)


def strain(u) -> np.ndarray:
    """In-plane block of the symmetric gradient ``e(u) = (grad u + grad u^T) / 2``."""
    return sym_grad(u)


def strain_inner(u, v, r) -> np.ndarray:
    """Full contraction ``e(u) : e(v)`` including the hoop product ``(u_r/r)(v_r/r)``."""
    return ddot(strain(u), strain(v)) + hoop(u, r) * hoop(v, r)


def stress_inner(sigma_2, sigma_tt, v, r) -> np.ndarray:
    """``sigma : grad v`` for a stress with in-plane block ``sigma_2`` and hoop ``sigma_tt``."""
    return ddot(sigma_2, v.grad) + sigma_tt * hoop(v, r)


def spherical_components(vz, vr, z, r):
    """Spherical components ``(v . e_r, v . e_theta)`` of a meridian vector at ``(z, r)``.

    ``theta`` is measured from ``+z``: ``e_r = (cos t, sin t)``, ``e_theta = (-sin t, cos t)``.
    """
    rho = np.hypot(z, r)
    c, s = z / rho, r / rho
    return vz * c + vr * s, -vz * s + vr * c


def spherical_stress(szz, szr, srr, z, r):
    """Meridian components of a symmetric stress in spherical axes about the origin.

    From the cylindrical ``sigma_zz, sigma_zr, sigma_rr`` at ``(z, r)`` returns the spherical
    ``(sigma_RR, sigma_Rtheta, sigma_thetatheta)`` with ``e_R = (cos theta, sin theta)``,
    ``e_theta = (-sin theta, cos theta)`` in ``(z, r)`` components. (The hoop component
    ``sigma_phiphi`` is the same in both systems.)
    """
    rho = np.hypot(z, r)
    c, s = z / rho, r / rho
    s_rr = c * c * szz + 2 * c * s * szr + s * s * srr
    s_rt = -c * s * szz + (c * c - s * s) * szr + c * s * srr
    s_tt = s * s * szz - 2 * c * s * szr + c * c * srr
    return s_rr, s_rt, s_tt


# --- 2x2 tensor fields at quadrature points (shape (2, 2, nelems, nqp)) and the ALE map ---

def mat(a, b):
    """Pointwise product ``a b`` of 2x2 tensor fields."""
    return np.einsum("ik...,kj...->ij...", a, b)


def tr(a):
    """Pointwise trace."""
    return a[0, 0] + a[1, 1]


def transpose(a):
    return np.swapaxes(a, 0, 1)


def det2(a):
    return a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]


def inv2(a):
    """Pointwise inverse of a 2x2 tensor field."""
    d = det2(a)
    return np.array([[a[1, 1], -a[0, 1]], [-a[1, 0], a[0, 0]]]) / d


def identity_like(a):
    """The 2x2 identity broadcast to the shape of the tensor field ``a``."""
    eye = np.zeros_like(a)
    eye[0, 0] = eye[1, 1] = 1.0
    return eye


def deformation(d, R):
    """In-plane deformation gradient ``F2 = I + Grad d`` and hoop stretch ``F_tt = 1 + d_r / R``
    of a displacement field ``d`` (``(z, r)`` components) at reference radius ``R``."""
    G = np.asarray(d.grad)
    return identity_like(G) + G, 1.0 + d[1] / R
