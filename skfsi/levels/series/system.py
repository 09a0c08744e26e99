"""The series' truncated linear system: the sphere modes, their wall reflections, the
direct solve and the paper's iteration, the wall factors and the unbounded sphere."""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.special import eval_legendre, gammaln, ive, kve

from skfsi.checks import check_alpha, check_finite, check_positive
from skfsi.results import WallFactors, velocity_from_factors

__all__ = ["SeriesResult", "SeriesSystem", "TruncationWarning", "build_system", "check_N",
           "direct", "factors_from", "gegenbauer", "initial_modes", "lambda_quadrature",
           "over_sin", "reflections", "unbounded", "wall_data"]

#: Gauss points per panel of the ``lambda`` quadrature.
LAMBDA_POINTS = 12
#: Geometric panels below ``lambda = 1``: ``[2^-k-1, 2^-k]`` for ``k < LAMBDA_OCTAVES``.
LAMBDA_OCTAVES = 44


class TruncationWarning(UserWarning):
    """The requested tolerance was not reached within the largest mode number allowed."""


def gegenbauer(n: int, mu) -> np.ndarray:
    """``J_n(mu) = (P_{n-2}(mu) - P_n(mu)) / (2n - 1)``, the Gegenbauer function of
    order ``-1/2``.

    Parameters
    ----------
    n
        The order, ``n >= 2``.
    mu
        ``cos theta`` (an array).

    Examples
    --------
    >>> import numpy as np
    >>> gegenbauer(2, np.array([0.0, 1.0]))              # (1 - mu^2) / 2
    array([0.5, 0. ])
    """
    return (eval_legendre(n - 2, mu) - eval_legendre(n, mu)) / (2 * n - 1)


def over_sin(J, sin):
    """``J_n / sin theta``, which tends to zero on the axis (``J_n ~ sin^2``)."""
    return np.divide(J, sin, out=np.zeros(np.broadcast(J, sin).shape), where=sin > 1e-8)


def lambda_quadrature(alpha: float, n_max: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights on ``[0, Lambda]``: geometric panels towards 0 (the Stokeslet's
    logarithm), unit panels beyond 1, ``Lambda = (45 + 1.5 n_max) / (2 - alpha) + 10``.

    Parameters
    ----------
    alpha
        The sphere's radius.
    n_max
        The largest mode index the wall integrals must resolve."""
    edges_lo = 2.0 ** -np.arange(LAMBDA_OCTAVES, -1, -1.0)
    top = math.ceil((45 + 1.5 * n_max) / (2 - alpha) + 10)
    edges = np.concatenate([[0.0], edges_lo, np.arange(2.0, top + 1)])
    x, w = np.polynomial.legendre.leggauss(LAMBDA_POINTS)
    a, b = edges[:-1, None], edges[1:, None]
    return ((a + b) / 2 + (b - a) / 2 * x).ravel(), ((b - a) / 2 * w).ravel()


def _signed_power(n, lam, k, log_norm):
    """``(-1)^((n-2)/2) (2/pi) lam^k / exp(log_norm)`` without overflow."""
    sign = -1.0 if ((n - 2) // 2) % 2 else 1.0
    return sign * (2 / np.pi) * np.exp(k * np.log(lam) - log_norm)


def wall_data(n: int, kind: str, alpha: float, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scaled no-slip data ``e^lam (psi_hat, psi_hat_rho)`` at ``rho = 1`` of a unit sphere
    mode ``(r/a)^(1-n) J_n`` (``kind='b'``) or ``(r/a)^(3-n) J_n`` (``kind='d'``).

    From ``r^(1-n) J_n = int c_n rho K1 cos dlam`` and
    ``r^(3-n) J_n = int [delta_n rho^2 K0 + gamma_n rho K1] cos dlam`` (Brenner & Happel
    1958).

    Parameters
    ----------
    n
        The mode index.
    kind
        ``'b'`` or ``'d'``, the mode's family.
    alpha
        The sphere's radius.
    lam
        The transform variable's nodes (:func:`lambda_quadrature`).
    """
    K0, K1 = kve(0, lam), kve(1, lam)
    if kind == "b":
        c = _signed_power(n, lam, n - 1, gammaln(n + 1)) * alpha ** (n - 1)
        return c * K1, -c * lam * K0
    a_n = (2 * n - 3) / (n * (n - 1))
    delta = a_n * _signed_power(n, lam, n - 2, gammaln(n - 1)) * alpha ** (n - 3)
    hat, hat_rho = delta * K0, delta * (2 * K0 - lam * K1)
    if n > 2:
        b_n = (n - 2) * (n - 3) / (n * (n - 1))
        gamma = b_n * _signed_power(n - 2, lam, n - 3, gammaln(n - 1)) * alpha ** (n - 3)
        hat, hat_rho = hat + gamma * K1, hat_rho - gamma * lam * K0
    return hat, hat_rho


@dataclass(frozen=True, eq=False)
class SeriesSystem:
    """The truncated reflection operator at one ``alpha`` and mode count ``N``.

    Coefficient vectors are ``s = (b_2, d_2, b_4, d_4, ..., b_2N, d_2N)``; data vectors
    ``(F_2, G_2, ...)`` hold the ``J_n``-coefficients of ``psi`` and ``a psi_r`` on ``r = a``.

    Attributes
    ----------
    alpha, N
        The sphere's radius and the mode count.
    T
        The reflection operator (sphere to wall and back), ``2N x 2N``.
    s1
        The first reflections of the two unit problems (Poiseuille, translation), by
        problem.
    lam, wlam
        The nodes and weights of the wall integrals in the transform variable.
    PQ
        The scaled no-slip data (:func:`wall_data`) of each unit sphere mode at the nodes,
        shape ``(2N, 2, len(lam))``.
    """

    alpha: float
    N: int
    T: np.ndarray
    s1: dict
    lam: np.ndarray = field(repr=False)
    wlam: np.ndarray = field(repr=False)
    PQ: np.ndarray = field(repr=False)   # scaled (p, q) of each unit mode, shape (2N, 2, L)

    @property
    def n(self) -> np.ndarray:
        return np.arange(2, 2 * self.N + 1, 2)


def _sphere_solve(n: np.ndarray, data: np.ndarray) -> np.ndarray:
    """Coefficients ``(b_n, d_n)`` with ``b + d = F``, ``(1-n) b + (3-n) d = G``."""
    F, G = data[0::2], data[1::2]
    s = np.empty_like(data)
    s[0::2] = ((3 - n) * F - G) / 2
    s[1::2] = (G - (1 - n) * F) / 2
    return s


def _project(n, mu, wmu, values):
    """``J_n``-coefficients of functions of ``mu`` sampled at Gauss points (last axis)."""
    J = np.array([gegenbauer(k, mu) for k in n])                   # (N, M)
    norm = (n * (n - 1) * (2 * n - 1) / 2)[:, None]
    return (norm * J / (1 - mu**2)) @ (wmu * values).T             # (N, ...)


def build_system(alpha: float, N: int) -> SeriesSystem:
    """Assemble ``T = -S R`` and the first reflections ``s1`` of both unit problems.

    Parameters
    ----------
    alpha
        The sphere's radius, in ``(0, 1)``.
    N
        The mode count (modes ``n = 2, 4, ..., 2N``).
    """
    a = alpha
    n = np.arange(2, 2 * N + 1, 2)
    lam, wlam = lambda_quadrature(a, int(n[-1]))
    M = 2 * ((max(64, 3 * n[-1] + 16) + 1) // 2)
    mu, wmu = np.polynomial.legendre.leggauss(M)
    sin = np.sqrt(1 - mu**2)
    rho, z = a * sin, a * mu
    # cancel each unit mode's wall data: [[I1, I2], [lam I0, lam I1]] (P, Q) = -(hat, hat_rho),
    # solved for the scaled (p, q) = e^(2 lam) (P, Q), all Bessel functions scaled
    I0, I1, I2 = (ive(k, lam) for k in range(3))
    det = lam * (I1 * I1 - I0 * I2)
    PQ = np.empty((2 * N, 2, len(lam)))
    for j, (nn, kind) in enumerate((nn, kind) for nn in n for kind in "bd"):
        hat, hat_rho = wall_data(int(nn), kind, a, lam)
        PQ[j, 0] = -(lam * I1 * hat - I2 * hat_rho) / det
        PQ[j, 1] = -(-lam * I0 * hat + I1 * hat_rho) / det
    # psi_c and a d(psi_c)/dr on the sphere: kernels (L, M) with the factor e^(-lam (2 - rho))
    L_, R_ = lam[:, None], rho[None, :]
    decay = np.exp(-L_ * (2 - R_)) * wlam[:, None]
    # rho is symmetric in mu (even Gauss-Legendre count): Bessel functions on one half
    half = L_ * R_[:, : M // 2]
    i0, i1, i2 = (np.hstack([b, b[:, ::-1]]) * decay for b in (ive(k, half) for k in range(3)))
    cz, sz = np.cos(L_ * z[None, :]), np.sin(L_ * z[None, :])
    k_psi = (R_ * i1 * cz, R_**2 * i2 * cz)
    k_dr = (a * (L_ * R_ * i0 * sin * cz - R_ * i1 * mu * L_ * sz),
            a * (L_ * R_**2 * i1 * sin * cz - R_**2 * i2 * mu * L_ * sz))
    psi = PQ[:, 0] @ k_psi[0] + PQ[:, 1] @ k_psi[1]                # (2N, M)
    dpsi = PQ[:, 0] @ k_dr[0] + PQ[:, 1] @ k_dr[1]
    R = np.empty((2 * N, 2 * N))
    R[0::2] = _project(n, mu, wmu, psi)
    R[1::2] = _project(n, mu, wmu, dpsi)
    T = -np.column_stack([_sphere_solve(n, R[:, j]) for j in range(2 * N)])
    # first reflections: fixed sphere in Poiseuille flow (psi = psi_r = 0 on r = a) and
    # translating sphere in fluid at rest (psi = -a^2 J_2, a psi_r = -2 a^2 J_2)
    poiseuille = np.zeros(2 * N)
    poiseuille[:4] = [-a**2 + 0.4 * a**4, -2 * a**2 + 1.6 * a**4, -0.4 * a**4, -1.6 * a**4]
    translate = np.zeros(2 * N)
    translate[:2] = [-a**2, -2 * a**2]
    s1 = {"P": _sphere_solve(n, -poiseuille), "T": _sphere_solve(n, translate)}
    return SeriesSystem(a, N, T, s1, lam, wlam, PQ)


def factors_from(system: SeriesSystem, sP: np.ndarray, sT: np.ndarray) -> tuple[float, float]:
    """``D, K`` from the total ``d_2`` of both problems: ``F_z = 4 pi d_2 / a = 6 pi a D``.

    Parameters
    ----------
    system
        The truncated system (:func:`build_system`).
    sP, sT
        The coefficients of the Poiseuille and the translation problems' solutions.
    """
    a = system.alpha
    return 2 * sP[1] / (3 * a**2), -2 * sT[1] / (3 * a**2)


@dataclass(frozen=True, eq=False)
class SeriesResult(WallFactors):
    """Wall-correction factors from the series: the scalars of :class:`WallFactors`
    (``ndofs = 2N``) plus the series' own.

    Attributes
    ----------
    N
        Mode truncation (``n <= 2N``).
    algorithm
        ``'direct'`` or ``'reflections'``.
    reflections
        Number of reflections summed (0 for the direct solve).
    error_estimate
        Reflections: relative size of the last contribution. Direct: relative change of
        ``D`` and ``K`` from three quarters of the modes to all of them.
    history
        ``(D, K)`` after each reflection, or ``(N, D, K)`` for every truncation up to ``N``
        (direct solve).
    system, s_P, s_T
        The truncated system and the coefficients of the two problems' solutions.
    """

    N: int = 0
    algorithm: str = "direct"
    reflections: int = 0
    error_estimate: float = float("nan")
    history: list = field(default_factory=list, repr=False, metadata={"summary": False})
    system: SeriesSystem | None = field(default=None, repr=False, compare=False)
    s_P: np.ndarray | None = field(default=None, repr=False)
    s_T: np.ndarray | None = field(default=None, repr=False)

    METHOD = "reflections"

    @classmethod
    def _restore(cls, values: dict) -> SeriesResult:
        """The truncated system rebuilt (cheap: no finite elements)."""
        return cls(**values, system=build_system(values["alpha"], values["N"]))

    def report(self) -> str:
        """The wall factors and velocities to twelve digits, the modes and the error
        estimate."""
        return (f"alpha = {self.alpha:g}   f = {self.f:g}   (series, {self.algorithm})\n"
                f"D     = {self.D:.12f}\nK     = {self.K:.12f}\nV_hat = {self.V_hat:.12f}\n"
                f"V_til = {self.V_tilde:.12f}\nV0    = {self.V0:.12f}\n"
                f"modes n <= {2 * self.N}, {self.reflections} reflections, estimated error "
                f"{self.error_estimate:.1e}\ntime  = {self.seconds:.3f} s")


def _result(system, sP, sT, f, algorithm, reflections, err, t0, history):
    D, K = factors_from(system, sP, sT)
    a = system.alpha
    V_hat, V_tilde = velocity_from_factors(D, K, a, f)
    return SeriesResult(alpha=a, f=f, D=D, K=K, V_hat=V_hat, V_tilde=V_tilde,
                        V0=V_hat + V_tilde, ndofs=2 * system.N,
                        seconds=time.perf_counter() - t0, N=system.N, algorithm=algorithm,
                        reflections=reflections, error_estimate=err, history=history,
                        system=system, s_P=sP, s_T=sT)


def check_N(N) -> int:
    """``N`` (the number of sphere modes) as an int, or a one-line ``ValueError``."""
    if not (isinstance(N, int | np.integer) and N >= 1):
        raise ValueError(f"N (number of modes) must be a positive integer, got {N!r}")
    return int(N)


def _solve_block(system: SeriesSystem, N: int) -> tuple[np.ndarray, np.ndarray]:
    """Direct solve of the leading ``2N x 2N`` block of a larger system (``n <= 2N``)."""
    k = 2 * N
    A = np.eye(k) - system.T[:k, :k]
    return np.linalg.solve(A, system.s1["P"][:k]), np.linalg.solve(A, system.s1["T"][:k])


def initial_modes(alpha: float) -> int:
    """A mode count that reaches about 1e-10 (measured: 8 at alpha = 0.6, 17 at 0.9, 45 at 0.99).

    Parameters
    ----------
    alpha
        The sphere's radius.
    """
    return math.ceil(8 + 45 * alpha**8)


def direct(alpha: float, f: float = 0.0, N: int | None = None, tol: float = 1e-10,
           N_max: int = 160) -> SeriesResult:
    """Direct solve ``(I - T) s = s1`` of the truncated system.

    With ``N`` given, that truncation. Otherwise ``N`` starts at :func:`initial_modes` and
    doubles (up to ``N_max``) until ``D`` and ``K`` differ by less than ``tol`` (relative)
    from the solve with three quarters of the modes; :class:`TruncationWarning` (with the
    best result) if they never do. The leading blocks of one system give the solution
    for every smaller ``N`` at no extra cost: ``history`` holds ``(N, D, K)`` for all of them.

    Parameters
    ----------
    alpha, f
        The sphere's radius and the axial body-force density.
    N
        A fixed mode count, or ``None``: grown until converged.
    tol
        Relative tolerance on ``D`` and ``K`` of the growth.
    N_max
        The largest mode count tried.
    """
    t0 = time.perf_counter()
    alpha = check_alpha(alpha)
    f = check_finite("f (body force)", f)
    tol = check_positive("tol", tol)
    fixed = N is not None
    Ncur = check_N(N) if fixed else min(initial_modes(alpha), check_N(N_max))
    while True:
        system = build_system(alpha, Ncur)
        history = [(k, *factors_from(system, *_solve_block(system, k))) for k in
                   range(1, Ncur + 1)]
        sP, sT = _solve_block(system, Ncur)
        _, D_c, K_c = history[max(0, (3 * Ncur) // 4 - 1)]
        D, K = history[-1][1:]
        err = max(abs(D / D_c - 1), abs(K / K_c - 1)) if Ncur > 1 else float("nan")
        if fixed or err < tol:
            break
        if Ncur >= N_max:
            warnings.warn(f"direct series at alpha = {alpha:g}: tolerance {tol:g} not "
                          f"reached with N = {Ncur}; best estimated error {err:.1e}",
                          TruncationWarning, stacklevel=2)
            break
        Ncur = min(2 * Ncur, N_max)
    return _result(system, sP, sT, f, "direct", 0, err, t0, history)


def reflections(alpha: float, f: float = 0.0, N: int = 3, tol: float = 1e-5,
                max_reflections: int = 200_000) -> SeriesResult:
    """The paper's method of reflections: ``s = s1 + T s1 + T^2 s1 + ...``.

    Stops when the latest contribution to both ``d_2`` (i.e. to ``D`` and to ``K``) is
    below ``tol`` of the running total — the paper's rule with ``N = 3``, ``tol = 1e-5``.

    Parameters
    ----------
    alpha, f
        The sphere's radius and the axial body-force density.
    N
        The mode count (the paper's 3: modes 2, 4, 6).
    tol
        The stopping rule's relative tolerance.
    max_reflections
        The most reflections summed (:class:`TruncationWarning` when reached).
    """
    t0 = time.perf_counter()
    alpha = check_alpha(alpha)
    f = check_finite("f (body force)", f)
    tol = check_positive("tol", tol)
    sys_ = build_system(alpha, check_N(N))
    sP, sT = sys_.s1["P"].copy(), sys_.s1["T"].copy()
    tP, tT = sP.copy(), sT.copy()
    history = [factors_from(sys_, sP, sT)]
    k = 0
    while k < max_reflections:
        tP, tT = sys_.T @ tP, sys_.T @ tT
        sP += tP
        sT += tT
        k += 1
        history.append(factors_from(sys_, sP, sT))
        err = max(abs(tP[1] / sP[1]), abs(tT[1] / sT[1]))
        if err < tol:
            break
    else:
        warnings.warn(f"reflections at alpha = {alpha:g} did not reach {tol:g} in "
                      f"{max_reflections} reflections", TruncationWarning, stacklevel=2)
    return _result(sys_, sP, sT, f, "reflections", k, err, t0, history)


def unbounded(alpha: float, f: float = 0.0, N: int = 3) -> SeriesResult:
    """The sphere in unbounded fluid: the first reflection ``s1`` alone, no wall field
    (Murata 1980, 1981; the paper's reflection number ``j = 1``).

    ``K = 1`` and ``D = 1 - 2 alpha^2 / 3`` (Faxen's law), and the fields, tractions and
    solid (:func:`surface_traction`, :func:`series_solid`) of that flow: the sphere's own
    modes in the Poiseuille flow ``1 - rho^2`` continued without the tube. Under a body force
    alone the traction is uniform and the leading-order shape vanishes (Murata 1980).

    Parameters
    ----------
    alpha, f
        The sphere's radius (in units of the Poiseuille flow's radius) and the body force.
    N
        The mode count.
    """
    t0 = time.perf_counter()
    alpha = check_alpha(alpha)
    f = check_finite("f (body force)", f)
    system = build_system(alpha, check_N(N))
    system = replace(system, T=np.zeros_like(system.T), PQ=np.zeros_like(system.PQ))
    sP, sT = system.s1["P"].copy(), system.s1["T"].copy()
    return _result(system, sP, sT, f, "unbounded", 0, 0.0, t0, [factors_from(system, sP, sT)])


