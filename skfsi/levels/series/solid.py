"""The leading-order solid by the series: the incompressible sphere's displacement and
stress in spherical harmonics, loaded by the series' surface traction."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import eval_legendre

from skfsi.levels.series.fields import surface_traction
from skfsi.levels.series.system import SeriesResult, check_N, gegenbauer, over_sin
from skfsi.results import velocity_from_factors

__all__ = ['SeriesSolid', 'series_solid']


@dataclass(frozen=True, eq=False)
class SeriesSolid:
    """Leading-order solid displacement from the series (regular interior modes).

    Inside the particle ``psi_s = sum_n [C_n r^n + D_n r^(n+2)] J_n(mu)`` (displacement as
    the Stokes velocity of ``psi_s``), pressure ``p_s = -sum_n 2 (2n+1)/(n-1) D_n r^(n-1)
    P_{n-1} + f z``; ``C_2 r^2 J_2`` is the rigid translation, pinned by zero mean axial
    displacement (``C_2 = -alpha^2 D_2``). For each ``n`` the normal and shear tractions on
    ``r = alpha`` match the projections of the fluid traction onto ``P_{n-1}`` and
    ``J_n / sin theta``; at ``n = 2`` the two equations for ``D_2`` agree only when the force
    balance holds, and their mismatch is the imbalance.

    ``C[drive], D[drive]`` for the drives ``'P'`` (Poiseuille, ``f = 0``) and ``'B'`` (unit
    body force, ``V = 2 alpha^2 / 9K``); a body force ``f`` superposes ``P + f B``.

    Attributes
    ----------
    alpha
        The sphere's radius.
    n
        The interior modes' indices.
    C, D
        Per drive (``'P'``, ``'B'``), the modes' coefficients.
    imbalance
        Per drive, the mismatch of the two ``n = 2`` equations (zero when the force
        balance holds).
    """

    alpha: float
    n: np.ndarray
    C: dict
    D: dict
    imbalance: dict

    def coefficients(self, f: float) -> tuple[np.ndarray, np.ndarray]:
        return self.C["P"] + f * self.C["B"], self.D["P"] + f * self.D["B"]

    def _radial(self, f, r):
        C, D = self.coefficients(f)
        n = self.n[:, None]
        r = np.asarray(r, float)[None, :]
        g = C[:, None] * r**n + D[:, None] * r ** (n + 2)
        g1 = n * C[:, None] * r ** (n - 1) + (n + 2) * D[:, None] * r ** (n + 1)
        shear = (2 * n * (n - 2) * C[:, None] * r ** (n - 3)
                 + 2 * (n - 1) * (n + 1) * D[:, None] * r ** (n - 1))
        return g, g1, shear

    def surface(self, f: float, theta) -> tuple[np.ndarray, np.ndarray]:
        """``(u0_r, u0_theta)`` on ``r = alpha`` at polar angles ``theta``."""
        theta = np.asarray(theta, float)
        a, mu, sn = self.alpha, np.cos(theta), np.sin(theta)
        g, g1, _ = self._radial(f, np.full(theta.shape, a))
        Pn1 = np.array([eval_legendre(k - 1, mu) for k in self.n])
        Jn = np.array([gegenbauer(k, mu) for k in self.n])
        ur = -(g * Pn1).sum(axis=0) / a**2
        ut = (g1 * over_sin(Jn, sn)).sum(axis=0) / a
        return ur, ut

    def front_rear(self, f: float) -> tuple[float, float]:
        ur, _ = self.surface(f, np.array([0.0, np.pi]))
        return float(ur[0]), float(ur[1])

    @property
    def f_critical(self) -> float:
        """Body force at which the front displacement ``u0_r(alpha, 0)`` vanishes."""
        front_P = self.front_rear(0.0)[0]
        return float(-front_P / (self.front_rear(1.0)[0] - front_P))

    def sigma_rtheta(self, f: float, r, theta) -> np.ndarray:
        """Solid shear stress ``e_r . sigma e_theta`` at points ``(r, theta)`` inside."""
        r, theta = np.broadcast_arrays(np.asarray(r, float), np.asarray(theta, float))
        _, _, shear = self._radial(f, r.ravel())
        sn = np.sin(theta.ravel())
        Jn = np.array([gegenbauer(k, np.cos(theta.ravel())) for k in self.n])
        return (shear * over_sin(Jn, sn)).sum(axis=0).reshape(r.shape)


def series_solid(result: SeriesResult, n_modes: int | None = None) -> SeriesSolid:
    """Leading-order solid from the series traction of ``result`` (both drives).

    Parameters
    ----------
    result
        The fluid series (:func:`direct`, :func:`reflections` or :func:`unbounded`).
    n_modes
        Interior modes (``None``: as many as the fluid series has).
    """
    a = result.alpha
    N = result.N if n_modes is None else check_N(n_modes)
    n = np.arange(2, 2 * N + 1, 2)
    mu, w = np.polynomial.legendre.leggauss(max(64, 4 * n[-1] + 16))
    theta = np.arccos(mu)
    sn = np.sqrt(1 - mu**2)
    V_B = velocity_from_factors(result.D, result.K, a, 1.0)[1]
    Pn1 = np.array([eval_legendre(k - 1, mu) for k in n])
    Jn = np.array([gegenbauer(k, mu) for k in n])
    C, D, imbalance = {}, {}, {}
    for drive, (V, pois, f) in {"P": (result.V_hat, 1.0, 0.0), "B": (V_B, 0.0, 1.0)}.items():
        srr, srt = surface_traction(result, theta, V=V, poiseuille=pois)
        A = (2 * n - 1) / 2 * (Pn1 @ (w * srr))
        B = n * (n - 1) * (2 * n - 1) / 2 * ((Jn / (1 - mu**2)) @ (w * srt * sn))
        Cd, Dd = np.zeros(N), np.zeros(N)
        Dd[0] = B[0] / (6 * a)
        imbalance[drive] = float(6 * a * Dd[0] - f * a - A[0])
        Cd[0] = -a**2 * Dd[0]
        for k in range(1, N):
            m = n[k]
            M = np.array([[2 * m * (m - 2) * a ** (m - 3), 2 * (m - 1) * (m + 1) * a ** (m - 1)],
                          [-2 * (m - 2) * a ** (m - 3),
                           (2 * (2 * m + 1) / (m - 1) - 2 * m) * a ** (m - 1)]])
            Cd[k], Dd[k] = np.linalg.solve(M, [B[k], A[k]])
        C[drive], D[drive] = Cd, Dd
    return SeriesSolid(a, n, C, D, imbalance)
