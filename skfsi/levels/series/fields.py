"""The series' flow fields: velocity, pressure and stream function at points of the tube,
and the surface traction on the sphere."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import eval_legendre, ive

from skfsi.levels.series.system import SeriesResult, SeriesSystem, gegenbauer, over_sin

__all__ = ['SeriesField', 'field', 'surface_traction']


#: Outputs of :func:`_cylindrical`.
_CYL_KEYS = ("psi", "psi_z", "psi_rho", "psi_zz", "psi_zrho", "psi_rhorho", "u_z", "u_rho", "p")


def _cylindrical(system: SeriesSystem, s: np.ndarray, z: np.ndarray, rho: np.ndarray,
                 chunk: int = 2000, keys: tuple = _CYL_KEYS) -> dict:
    """Wall-reflection field of coefficients ``s`` at points: ``psi``, its first and
    second derivatives in ``(z, rho)``, ``u_z``, ``u_rho`` and ``p`` (those in ``keys``).

    Each is ``int F(rho, lambda) T(lambda z) dlambda`` with ``T`` the cosine or the sine
    (:func:`_cylindrical_terms`). On points that form a grid (few distinct ``z`` and
    ``rho``, a figure's) the quadrature in ``lambda`` is one matrix product of the
    ``rho`` and the ``z`` factors; elsewhere it is summed point by point, in chunks.
    ``s`` may carry trailing axes (several flows at once, sharing the Bessel functions);
    the outputs then have those axes first.
    """
    pq = np.tensordot(np.moveaxis(np.asarray(s), 0, -1), system.PQ, axes=(-1, 0))
    P, Q = pq[..., 0, None, :], pq[..., 1, None, :]               # scaled P, Q (..., 1, L)
    lead = P.shape[:-2]
    L = system.lam[None, :]
    zf, rf = z.ravel(), rho.ravel()
    uz, iz = np.unique(zf, return_inverse=True)
    ur, ir = np.unique(rf, return_inverse=True)
    if uz.size * ur.size <= 4 * zf.size:
        F = _cylindrical_terms(system, P, Q, ur[:, None])
        trig = {"c": np.cos(L * uz[:, None]), "s": np.sin(L * uz[:, None])}
        out = {k: (F[k][0]() @ trig[F[k][1]].T)[..., ir, iz] for k in keys}
        return {k: v.reshape(lead + z.shape) for k, v in out.items()}
    out = {k: np.empty(lead + (zf.size,)) for k in keys}
    for start in range(0, zf.size, chunk):
        sl = slice(start, start + chunk)
        F = _cylindrical_terms(system, P, Q, rf[sl, None])
        trig = {"c": np.cos(L * zf[sl, None]), "s": np.sin(L * zf[sl, None])}
        for k in keys:
            out[k][..., sl] = (F[k][0]() * trig[F[k][1]]).sum(axis=-1)
    return {k: v.reshape(lead + z.shape) for k, v in out.items()}


def _cylindrical_terms(system: SeriesSystem, P, Q, Rr) -> dict:
    """The integrands in ``lambda`` of :func:`_cylindrical` at radii ``Rr`` (a column):
    per output its ``rho`` factor (evaluated on demand) and whether the ``z`` factor is the
    cosine (``'c'``) or the sine (``'s'``) of ``lambda z``; ``I_2 = I_0 - 2 I_1 / x`` where
    that does not cancel."""
    L = system.lam[None, :]
    x = L * Rr
    decay = np.exp(-L * (2 - Rr)) * system.wlam[None, :]
    i0, i1 = ive(0, x), ive(1, x)
    small = x < 1.0                    # the recurrence cancels there, and P, Q are large
    i2 = i0 - 2 * np.divide(i1, x, out=np.zeros_like(x), where=~small)
    i2[small] = ive(2, x[small])
    I0, I1, I2 = i0 * decay, i1 * decay, i2 * decay

    def A():                                                       # psi = int A cos
        return P * Rr * I1 + Q * Rr**2 * I2

    def A_r():                                                     # dA/drho
        return P * L * Rr * I0 + Q * L * Rr**2 * I1

    return {"psi": (A, "c"), "psi_z": (lambda: -L * A(), "s"),
            "psi_rho": (A_r, "c"), "psi_zz": (lambda: -L**2 * A(), "c"),
            "psi_zrho": (lambda: -L * A_r(), "s"),
            "psi_rhorho": (lambda: (P * (L * I0 + L**2 * Rr * I1)
                                    + Q * (L * Rr * I1 + L**2 * Rr**2 * I0)), "c"),
            "u_z": (lambda: -L * (P * I0 + Q * Rr * I1), "c"),
            "u_rho": (lambda: -L * (P * I1 + Q * Rr * I2), "s"),
            "p": (lambda: -2 * L * Q * I0, "s")}


def _sphere_modes(system: SeriesSystem, s: np.ndarray, z, rho) -> dict:
    """Sphere-mode field of coefficients ``s``: ``psi``, ``psi_r``, ``psi_rr``, ``u_z``,
    ``u_rho`` and ``p`` (spherical mode sums turned into cylindrical components). Trailing
    axes of ``s`` become leading axes of the outputs, as in :func:`_cylindrical`."""
    a = system.alpha
    r = np.hypot(z, rho)
    mu = z / r
    sin = rho / r
    s = np.asarray(s)
    s = s.reshape(s.shape + (1,) * np.ndim(z))
    shape = s.shape[1:s.ndim - np.ndim(z)] + np.shape(z)
    out = {k: np.zeros(shape) for k in ("psi", "psi_r", "psi_rr", "u_r", "u_theta", "p")}
    for k, n in enumerate(system.n):
        b, d = s[2 * k], s[2 * k + 1]
        J, Pn1 = gegenbauer(n, mu), eval_legendre(n - 1, mu)
        x = r / a
        f = b * x ** (1 - n) + d * x ** (3 - n)
        f_r = (b * (1 - n) * x ** (-n) + d * (3 - n) * x ** (2 - n)) / a
        f_rr = (b * (1 - n) * (-n) * x ** (-n - 1) + d * (3 - n) * (2 - n) * x ** (1 - n)) / a**2
        out["psi"] += f * J
        out["psi_r"] += f_r * J
        out["psi_rr"] += f_rr * J
        out["u_r"] += -f * Pn1 / r**2                              # J_n' = -P_{n-1}
        # J_n vanishes like sin^2 on the axis
        out["u_theta"] += f_r * over_sin(J, sin) / r
        out["p"] += -(2 * (2 * n - 3) / n) * d * a ** (n - 3) * r ** (-n) * Pn1
    out["u_z"] = out["u_r"] * mu - out["u_theta"] * sin
    out["u_rho"] = out["u_r"] * sin + out["u_theta"] * mu
    return out


@dataclass(frozen=True, eq=False)
class SeriesField:
    """Lab-frame stream function, velocity ``(u_z, u_rho)`` and pressure at points, for
    the sphere moving at ``V`` in Poiseuille flow (see :func:`field`).

    Attributes
    ----------
    psi, u_z, u_rho, p
        Stream function, axial and radial velocity and pressure, of the points' shape."""

    psi: np.ndarray
    u_z: np.ndarray
    u_rho: np.ndarray
    p: np.ndarray


def _problem_coefficients(result: SeriesResult, V: float) -> np.ndarray:
    return result.s_P + V * result.s_T


def field(result: SeriesResult, z, rho, V: float | None = None) -> SeriesField:
    """Lab-frame stream function, velocity and pressure of the particle moving at ``V``
    (default ``V0``) in Poiseuille flow, at points ``(z, rho)`` of the fluid.

    The pressure is the Poiseuille ``-4 z`` plus disturbances that vanish far from the
    sphere on the axis side; it differs from the FEM level's (pinned at the wall point
    ``(0, 1)``) by a constant.

    Parameters
    ----------
    result
        The series (:func:`direct` or :func:`reflections`).
    z, rho
        The points (arrays of one shape), outside the sphere.
    V
        The sphere's velocity (``None``: ``result.V0``).
    """
    V = result.V0 if V is None else V
    z, rho = np.broadcast_arrays(np.asarray(z, float), np.asarray(rho, float))
    inside = np.hypot(z, rho) < result.alpha * (1 - 1e-12)
    if np.any(rho < 0) or np.any(rho > 1) or np.any(inside):
        raise ValueError("points must lie in the fluid: 0 <= rho <= 1, r >= alpha")
    s = _problem_coefficients(result, V)
    cyl = _cylindrical(result.system, s, z, rho)
    sph = _sphere_modes(result.system, s, z, rho)
    psi = -rho**2 / 2 + rho**4 / 4 + sph["psi"] + cyl["psi"]
    return SeriesField(psi, 1 - rho**2 + sph["u_z"] + cyl["u_z"], sph["u_rho"] + cyl["u_rho"],
                       -4 * z + sph["p"] + cyl["p"])


def surface_traction(result: SeriesResult, theta, V=None, poiseuille=1.0) -> tuple:
    """``(sigma_rr, sigma_rtheta)`` of the fluid on the sphere at polar angles ``theta``.

    The flow is ``poiseuille`` times the Poiseuille drive (sphere held fixed) plus the
    sphere translating at ``V`` (default ``V0``). On the rigid no-slip sphere
    ``sigma_rr = -p`` and ``sigma_rtheta = psi'_rr / (a sin theta)`` with
    ``psi' = psi + V rho^2 / 2`` the particle-frame stream function (at rest on the sphere).
    ``V`` and ``poiseuille`` may be arrays (several flows, one evaluation of the series'
    Bessel functions); the outputs then have their shape first.

    Parameters
    ----------
    result
        The series.
    theta
        Polar angles on the sphere.
    V
        The sphere's velocity (``None``: ``result.V0``).
    poiseuille
        The Poiseuille drive's scale (1: the flow, 0: fluid at rest far away).
    """
    V = result.V0 if V is None else V
    V, pois = np.broadcast_arrays(np.asarray(V, float), np.asarray(poiseuille, float))
    theta = np.asarray(theta, float)
    a = result.alpha
    z, rho = a * np.cos(theta), a * np.sin(theta)
    s = np.moveaxis(pois[..., None] * result.s_P + V[..., None] * result.s_T, -1, 0)
    cyl = _cylindrical(result.system, s, z, rho, keys=("psi_zz", "psi_zrho", "psi_rhorho", "p"))
    sph = _sphere_modes(result.system, s, z, rho)
    V, pois = (v.reshape(v.shape + (1,) * theta.ndim) for v in (V, pois))
    c, sn = np.cos(theta), np.sin(theta)
    J2, J4 = gegenbauer(2, c), gegenbauer(4, c)
    psi_rr = (pois * (-2 * J2 + 24 / 5 * a**2 * (J2 - J4)) + V * sn**2 + sph["psi_rr"]
              + sn**2 * cyl["psi_rhorho"] + 2 * sn * c * cyl["psi_zrho"] + c**2 * cyl["psi_zz"])
    p = -4 * pois * z + sph["p"] + cyl["p"]
    return -p, psi_rr / (a * sn)
