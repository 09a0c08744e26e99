"""The second order's coefficients (four drive solves superposed), its result at one
``(alpha, f, eps)``, its table over ``alpha``, and what it says of the one-way level's range."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from skfsi.cache import entry, get_or_compute, numerics_tag
from skfsi.checks import check_alpha, check_finite
from skfsi.contour import ContourMeasures, outline, shape_summary, surface_measures
from skfsi.fem import post
from skfsi.levels.accuracy import eps_bound
from skfsi.levels.oneway import LeadingOrder, check_eps, leading_order
from skfsi.levels.perturbation.drives import Context, DriveSolution, drive_context, solve_drive
from skfsi.levels.series import SeriesResult
from skfsi.mesh.params import MeshParams
from skfsi.results import Result, package_version, velocity_from_factors

__all__ = ["ONEWAY_TOL", "SecondOrder", "SecondOrderResult", "SecondOrderTable", "coefficients",
           "cubic", "neutral_alpha", "oneway_bound", "oneway_eps_limit", "quadratic",
           "second_order", "second_order_V2", "second_order_coefficients", "second_order_table"]



# ------------------------------------------------------------------------ the transfer


# ------------------------------------------------------------------- coefficients, result

@dataclass(frozen=True, eq=False)
class SecondOrder(Result):
    """The leading and second orders at one ``alpha`` for every drive, by superposition:
    the second-order level's one container.

    With Poiseuille weight ``p`` (1, or 0 for fluid at rest far away) and body force ``f``::

        V0(p, f) = p D / K + 2 alpha^2 f / (9 K),
        V2(p, f) = c0 p^3 + c1 p^2 f + c2 p f^2 + c3 f^3,
        u0(p, f) = p u0_P + f u0_B,
        u1(p, f) = p^2 u1_PP + p f u1_PB + f^2 u1_BB,

    the coefficients from four drives: ``(1, 0)``, ``(0, f_s)``, ``(1, f_s)``, ``(1, -f_s)``
    with ``f_s = 9 K V_hat / (2 alpha^2)`` (the force whose sedimentation speed is ``V_hat``).

    Attributes
    ----------
    alpha, h, L, nu
        The particle, the mesh and the particle's Poisson ratio.
    D, K
        The rigid sphere's wall-correction factors on that mesh.
    V2_coefficients
        ``(c0, c1, c2, c3)``.
    theta
        The interface nodes.
    u0_P, u0_B, u1_PP, u1_PB, u1_BB
        ``(u_r, u_theta)`` there (two rows each): ``u0`` per ``eps`` of the flow and of the
        unit body force, ``u1`` per ``eps^2`` of the three products.
    seconds, version
        Wall time and the package version.
    lo, ctx, drives, solid
        The leading order, the transfer context, the four :class:`DriveSolution` and the
        stacked solid ``(u1, p1)`` coefficients (``PP``, ``PB``, ``BB``) behind the numbers:
        not part of the result's value, absent after :meth:`load` (e.g. from the cache of
        :func:`coefficients`).
    """

    alpha: float
    h: float
    L: float
    nu: float
    D: float
    K: float
    V2_coefficients: np.ndarray
    theta: np.ndarray = field(repr=False)
    u0_P: np.ndarray = field(repr=False)
    u0_B: np.ndarray = field(repr=False)
    u1_PP: np.ndarray = field(repr=False)
    u1_PB: np.ndarray = field(repr=False)
    u1_BB: np.ndarray = field(repr=False)
    seconds: float = 0.0
    lo: LeadingOrder | None = field(default=None, repr=False, compare=False)
    ctx: Context | None = field(default=None, repr=False, compare=False)
    drives: tuple = field(default=(), repr=False, compare=False)
    solid: tuple = field(default=(), repr=False, compare=False)
    version: str = field(default_factory=package_version, kw_only=True)

    @property
    def V_hat(self) -> float:
        """``D / K``: the force-free velocity in the flow."""
        return velocity_from_factors(self.D, self.K, self.alpha, 0.0)[0]

    def V0(self, f: float, poiseuille: float = 1.0) -> float:
        """Leading-order velocity (:func:`skfsi.results.velocity_from_factors`)."""
        V_hat, V_tilde = velocity_from_factors(self.D, self.K, self.alpha, f)
        return poiseuille * V_hat + V_tilde

    def V2(self, f, poiseuille: float = 1.0):
        """``V2`` at body force(s) ``f`` (the cubic; no solve)."""
        out = cubic(self.V2_coefficients, f, poiseuille)
        return float(out) if np.ndim(out) == 0 else out

    def u0(self, f: float, poiseuille: float = 1.0) -> np.ndarray:
        """``(u0_r, u0_theta)`` per ``eps`` at the interface nodes."""
        return poiseuille * self.u0_P + f * self.u0_B

    def u1(self, f: float, poiseuille: float = 1.0) -> np.ndarray:
        """``(u1_r, u1_theta)`` per ``eps^2`` at the interface nodes (the quadratic)."""
        return quadratic((self.u1_PP, self.u1_PB, self.u1_BB), f, poiseuille)

    def surface(self, f: float, poiseuille: float = 1.0) -> post.SurfaceField:
        """``u1_r``, ``u1_theta`` as a :class:`skfsi.post.SurfaceField` (interpolable; needs
        the solid behind the numbers)."""
        ss = self._live().lo.solid.spaces
        u1 = quadratic(self.solid, f, poiseuille)
        return post.surface_vector(ss, u1[: ss.nu], names=("u_r", "u_theta"))

    def _live(self) -> SecondOrder:
        if self.lo is None:
            raise ValueError("this SecondOrder was loaded without its finite-element fields; "
                             "solve it again (second_order_coefficients) for them")
        return self


def cubic(c, f, poiseuille: float = 1.0):
    """``V2 = c0 p^3 + c1 p^2 f + c2 p f^2 + c3 f^3`` (``p``: the Poiseuille drive)."""
    p, f = poiseuille, np.asarray(f, float)
    return c[0] * p**3 + c[1] * p**2 * f + c[2] * p * f**2 + c[3] * f**3


def quadratic(u, f: float, poiseuille: float = 1.0):
    """``u1 = p^2 u_PP + p f u_PB + f^2 u_BB`` from ``u = (u_PP, u_PB, u_BB)``."""
    p = poiseuille
    return p * p * u[0] + p * f * u[1] + f * f * u[2]


def _check_nu(nu: float | None, lo: LeadingOrder) -> None:
    """Refuse a Poisson ratio that is not the one the reused leading order was built with
    (it would be silently ignored)."""
    if nu is not None and nu != lo.solid.nu:
        raise ValueError(f"nu = {nu:g} differs from that of the leading order given "
                         f"({lo.solid.nu:g})")


def second_order_coefficients(alpha: float, h: float | None = None, L: float | None = None,
                              lo: LeadingOrder | None = None,
                              series: SeriesResult | None = None,
                              nu: float | None = None) -> SecondOrder:
    """Solve the second order at ``alpha`` for the four drives and superpose (class doc).

    Parameters
    ----------
    alpha, h, L
        The blockage and the mesh, as :func:`skfsi.levels.oneway.leading_order`.
    lo
        The leading order of the same mesh to reuse (:func:`skfsi.leading_order`).
    series
        The rigid sphere's series to reuse (:func:`skfsi.reflections.direct`), which gives
        the surface derivatives of the rigid flow.
    nu
        The particle's Poisson ratio (module doc; default 1/2 or that of ``lo``, and one
        that differs from ``lo``'s is refused)."""
    t0 = time.perf_counter()
    if lo is None:
        lo = leading_order(alpha, h=h, L=L, nu=0.5 if nu is None else nu)
    _check_nu(nu, lo)
    ctx = drive_context(lo, series)
    s = 9 * lo.rigid.K * lo.rigid.V_hat / (2 * lo.alpha**2)
    d = [solve_drive(ctx, p, f) for p, f in ((1.0, 0.0), (0.0, s), (1.0, s), (1.0, -s))]
    c0, c3 = d[0].V2, d[1].V2 / s**3
    c2 = ((d[2].V2 + d[3].V2) / 2 - c0) / s**2
    c1 = ((d[2].V2 - d[3].V2) / 2 - c3 * s**3) / s
    uPP, uBB = d[0].s1, d[1].s1 / s**2
    uPB = (d[2].s1 - uPP - s**2 * uBB) / s
    ss = lo.solid.spaces

    def pair(x):
        surf = post.surface_vector(ss, x[: ss.nu], names=("u_r", "u_theta"))
        return np.array([surf.u_r, surf.u_theta])

    mesh = lo.rigid.mesh
    return SecondOrder(
        alpha=lo.alpha, h=mesh.h, L=mesh.L, nu=lo.solid.nu, D=lo.rigid.D, K=lo.rigid.K,
        V2_coefficients=np.array([c0, c1, c2, c3]),
        theta=np.asarray(post.surface_vector(ss, lo.x_P[: ss.nu]).theta),
        u0_P=pair(lo.x_P), u0_B=pair(lo.x_B), u1_PP=pair(uPP), u1_PB=pair(uPB),
        u1_BB=pair(uBB), seconds=time.perf_counter() - t0, lo=lo, ctx=ctx, drives=tuple(d),
        solid=(uPP, uPB, uBB))


def _path(alpha: float, h: float):
    return entry("second-order", f"a{alpha:.6g}_h{h:.6g}_{numerics_tag('second-order')}.npz")


def coefficients(alpha: float, h: float | None = None, use_cache: bool = True) -> SecondOrder:
    """The second order at ``(alpha, h)`` (:class:`SecondOrder`, its numbers only) from the
    cache (:func:`skfsi.cache.get_or_compute`, kind ``second-order``, keyed by ``alpha``,
    ``h`` and the numerics tag of the level), else solved
    (:func:`second_order_coefficients`) and stored.

    Parameters
    ----------
    alpha
        Blockage, in ``(0, 1)``.
    h
        Near-region element size (``None``: the level's default,
        :class:`skfsi.mesh.params.MeshParams`).
    use_cache
        ``False``: solve, neither read nor write the cache.
    """
    alpha = check_alpha(alpha)
    h = MeshParams(alpha).h if h is None else MeshParams(alpha, h=h).h
    return get_or_compute(_path(alpha, h), lambda: second_order_coefficients(alpha, h=h),
                          SecondOrder.load,
                          lambda where, so: so.save(where), use_cache=use_cache)


def oneway_bound(lo: LeadingOrder, f: float, tol: float | None = None) -> tuple[float, float]:
    """``(V2, eps_oneway)`` of the leading order ``lo`` at body force ``f`` with the flow:
    the second-order velocity (one drive solve) and the largest ``eps`` for which the
    one-way velocity is within ``tol`` (default :data:`ONEWAY_TOL`) of the elastic one
    (:func:`oneway_eps_limit`)."""
    V2 = second_order_V2(lo, f)
    return V2, oneway_eps_limit(V2, ONEWAY_TOL if tol is None else tol)


def second_order_V2(lo: LeadingOrder, f: float, poiseuille: float = 1.0) -> float:
    """``V2`` of one drive on the leading order ``lo``: one drive solve (the coefficients of
    every ``f``, :func:`second_order_coefficients`, cost four)."""
    return solve_drive(drive_context(lo), poiseuille, f).V2


def neutral_alpha(f: float = 0.0, poiseuille: float = 1.0, h: float | None = None,
                  L: float | None = None, bracket: tuple[float, float] = (0.55, 0.75),
                  xtol: float = 1e-6) -> float:
    """The blockage ratio at which the elastic particle moves as fast as the rigid one to
    second order, the root of ``V2(alpha; f)`` in ``bracket`` (Brent's method, one drive
    solve per trial ``alpha``, each on its own mesh). Raises ``ValueError`` if ``V2`` has
    the same sign at both ends."""
    lo_a, hi_a = (check_finite("alpha", a) for a in bracket)

    def V2(alpha):
        return second_order_V2(leading_order(alpha, h=h, L=L), f, poiseuille)

    V_lo, V_hi = V2(lo_a), V2(hi_a)
    if V_lo * V_hi > 0:
        raise ValueError(f"V2 does not change sign between alpha = {lo_a:g} ({V_lo:+.3e}) "
                         f"and {hi_a:g} ({V_hi:+.3e})")
    return float(brentq(V2, lo_a, hi_a, xtol=xtol))


def oneway_eps_limit(V2: float, tol: float) -> float:
    """Largest ``eps`` for which the leading-order velocity is within ``tol`` (in units of
    the centre-line speed) of the elastic one: ``sqrt(tol / |V2|)`` (``inf`` if ``V2 = 0``;
    :func:`skfsi.levels.accuracy.eps_bound`, the rule every level choice uses)."""
    tol = check_finite("tol", tol)
    if tol <= 0:
        raise ValueError(f"tol must be positive, got {tol!r}")
    return float(eps_bound(V2, tol))


@dataclass(frozen=True, eq=False)
class SecondOrderResult(Result):
    """Second-order answer at one ``(alpha, f)`` (and optionally ``eps``).

    Attributes
    ----------
    alpha, f, poiseuille
        Parameters (``poiseuille = 0``: body force alone, fluid at rest far away).
    V0, V1, V2
        Leading-, first- and second-order velocities (``V1``: computed, theory 0).
    V2_coefficients
        ``(c0, c1, c2, c3)`` of the cubic ``V2 = c0 p^3 + c1 p^2 f + c2 p f^2 + c3 f^3``.
    V2_field
        Drag of the computed second-order field (its pointwise data; an error estimate).
    eps, V_predicted
        ``eps`` (``None`` if not asked) and ``V0 + eps^2 V2``.
    eps_oneway
        Largest ``eps`` for which ``V0`` is within ``tol`` of ``V`` (``tol`` = 1e-3 of the
        centre-line speed): ``sqrt(tol / |V2|)``.
    theta, u0_r, u0_theta, u1_r, u1_theta
        Surface nodes; leading-order (per ``eps``) and second-order (per ``eps^2``)
        displacement there. The shape is ``X + eps u0 + eps^2 u1``.
    imbalance
        Pinning multiplier of the second-order solid (zero when the first-order force is).
    h, L
        The mesh's element size and tube half-length.
    nu
        The particle's Poisson ratio (1/2: incompressible).
    drive
        The drive's solution the fields came from (not part of the result's value).
    version
        The package version that computed it.
    """

    alpha: float
    f: float
    poiseuille: float
    V0: float
    V1: float
    V2: float
    V2_coefficients: list
    V2_field: float
    eps: float | None
    V_predicted: float | None
    eps_oneway: float
    imbalance: float
    h: float
    L: float
    seconds: float
    theta: np.ndarray = field(repr=False)
    u0_r: np.ndarray = field(repr=False)
    u0_theta: np.ndarray = field(repr=False)
    u1_r: np.ndarray = field(repr=False)
    u1_theta: np.ndarray = field(repr=False)
    drive: DriveSolution | None = field(default=None, repr=False, compare=False)
    nu: float = 0.5
    version: str = field(default_factory=package_version, kw_only=True)

    @property
    def u_r_front(self) -> float | None:
        """``eps u0_r + eps^2 u1_r`` at the front (``theta = 0``) at the result's ``eps``
        (``None`` without one)."""
        return None if self.eps is None else float(
            self.eps * self.u0_r[0] + self.eps**2 * self.u1_r[0])

    @property
    def u_r_rear(self) -> float | None:
        """The same at the rear (``theta = pi``)."""
        return None if self.eps is None else float(
            self.eps * self.u0_r[-1] + self.eps**2 * self.u1_r[-1])

    def report(self) -> str:
        """``V0``, ``V1``, ``V2`` and its cubic in ``f``, the ``O(eps^2)`` surface, the range
        of the one-way level and, at ``eps``, the prediction."""
        c = self.V2_coefficients
        lines = [f"alpha = {self.alpha:g}   f = {self.f:g}   "
                 f"{'Poiseuille flow' if self.poiseuille else 'no Poiseuille flow'}   "
                 f"{'' if self.nu == 0.5 else f'nu = {self.nu:g}   '}"
                 f"(h = {self.h:g}, L = {self.L:g})",
                 f"V0 = {self.V0:.8f}   V1 = {self.V1:.2e} (theory: 0)   V2 = {self.V2:.6e}",
                 f"V2(f) = {c[0]:.6e} {c[1]:+.6e} f {c[2]:+.6e} f^2 {c[3]:+.6e} f^3 "
                 f"(with flow; without: {c[3]:.6e} f^3)",
                 f"second-order surface displacement per eps^2: front u1_r = "
                 f"{self.u1_r[0]:+.6f}, rear u1_r = {self.u1_r[-1]:+.6f}   (leading order per "
                 f"eps: {self.u0_r[0]:+.6f}, {self.u0_r[-1]:+.6f})",
                 f"the rigid/one-way velocity is within {ONEWAY_TOL:g} (centre-line speeds) of "
                 f"the elastic one for eps < {self.eps_oneway:.4g}"]
        if self.eps is not None:
            lines.append(f"at eps = {self.eps:g}: V = V0 + eps^2 V2 = {self.V_predicted:.8f}, "
                         f"front {self.u_r_front:+.5f}, rear {self.u_r_rear:+.5f}")
        lines.append(f"solid load imbalance {self.imbalance:.1e}; time {self.seconds:.2f} s")
        return "\n".join(lines)

    def summary(self) -> dict:
        """Scalars as a JSON-ready dictionary, with ``u0_r`` (per ``eps``) and ``u1_r`` (per
        ``eps^2``) at the front and the rear, ``u_r`` there at ``eps`` and the contour's
        ``shape`` measures at ``eps`` (:meth:`measures`; ``None`` without an ``eps`` or for
        a surface that intersects itself)."""
        return {**super().summary(),
                "u0_r_front": float(self.u0_r[0]), "u0_r_rear": float(self.u0_r[-1]),
                "u1_r_front": float(self.u1_r[0]), "u1_r_rear": float(self.u1_r[-1]),
                "u_r_front": self.u_r_front, "u_r_rear": self.u_r_rear,
                "shape": None if self.eps is None else shape_summary(
                    self.alpha, self.theta, *self.displacement(self.eps))}

    def displacement(self, eps: float) -> tuple[np.ndarray, np.ndarray]:
        """``(u_r, u_theta)`` at the surface nodes to second order: ``eps u0 + eps^2 u1``."""
        eps = check_eps(eps)
        return (eps * self.u0_r + eps**2 * self.u1_r,
                eps * self.u0_theta + eps**2 * self.u1_theta)

    def measures(self, eps: float) -> ContourMeasures:
        """The contour's cytometry measures (:mod:`skfsi.contour`) of
        ``X + eps u0 + eps^2 u1``."""
        return surface_measures(self.alpha, self.theta, *self.displacement(eps))

    def shape(self, eps: float) -> tuple[np.ndarray, np.ndarray]:
        """Surface ``(z, r)`` at the nodes to second order: ``X + eps u0 + eps^2 u1``."""
        return outline(self.alpha, self.theta, *self.displacement(eps))


#: Velocity tolerance (centre-line speeds) of the reported one-way validity bound.
ONEWAY_TOL = 1e-3


def second_order(alpha: float, f: float = 0.0, poiseuille: float = 1.0,
                 eps: float | None = None, h: float | None = None, L: float | None = None,
                 so: SecondOrder | None = None, nu: float | None = None) -> SecondOrderResult:
    """``V2``, the second-order shape and fields at ``(alpha, f)``.

    Parameters
    ----------
    alpha, f
        Blockage and axial body-force density.
    poiseuille
        1 (default) or 0 (``--no-flow``: the body force alone).
    eps
        If given, ``V_predicted = V0 + eps^2 V2``.
    so
        Coefficients to reuse (:func:`second_order_coefficients`); the fields of the
        requested drive cost one more drive solve.
    nu
        The particle's Poisson ratio (default 1/2, incompressible, or that of ``so``;
        below 1/2 the compressible neo-Hookean solid of the module doc). One that differs
        from ``so``'s is refused.
    h, L
        Near-region element size and tube half-length (``None``: the level's defaults,
        :class:`skfsi.mesh.params.MeshParams`).
    """
    t0 = time.perf_counter()
    f = check_finite("f (body force)", f)
    poiseuille = check_finite("poiseuille (drive scale)", poiseuille)
    if poiseuille not in (0.0, 1.0):
        raise ValueError(f"poiseuille must be 1 (flow) or 0 (no flow), got {poiseuille!r}")
    if poiseuille == 0.0 and f == 0.0:
        raise ValueError("no drive: without Poiseuille flow the body force f must be nonzero")
    eps = None if eps is None else check_eps(eps)
    if so is None:
        so = second_order_coefficients(alpha, h=h, L=L, nu=nu)
    _check_nu(nu, so._live().lo)
    lo = so.lo
    d = next((d for d in so.drives if (d.p, d.f) == (poiseuille, f)), None) \
        or solve_drive(so.ctx, poiseuille, f)
    V2 = float(so.V2(f, poiseuille))
    ss = lo.solid.spaces
    u0 = post.surface_vector(ss, (poiseuille * lo.x_P + f * lo.x_B)[: ss.nu])
    u1 = post.surface_vector(ss, d.s1[: ss.nu], names=("u_r", "u_theta"))
    V0 = so.V0(f, poiseuille)
    mesh = lo.rigid.mesh
    return SecondOrderResult(
        alpha=lo.alpha, f=f, poiseuille=poiseuille, V0=V0, V1=d.V1, V2=V2,
        V2_coefficients=[float(c) for c in so.V2_coefficients], V2_field=d.V2_field,
        eps=eps, V_predicted=None if eps is None else V0 + eps**2 * V2,
        eps_oneway=oneway_eps_limit(V2, ONEWAY_TOL), imbalance=d.imbalance, h=mesh.h,
        L=mesh.L, seconds=time.perf_counter() - t0,
        theta=u1.theta, u0_r=u0.values["r"], u0_theta=u0.values["theta"], u1_r=u1.u_r,
        u1_theta=u1.u_theta, drive=d, nu=lo.solid.nu)


@dataclass(frozen=True, eq=False)
class SecondOrderTable(Result):
    """``V2(alpha)`` at one drive (:func:`second_order_table`): per ``alpha``, ``V0`` and
    ``V2`` at ``(f, poiseuille)``, ``V2_flow`` (Poiseuille flow, ``f = 0``),
    ``V2_body_unit`` (the unit body force alone) and the cubic's ``V2_coefficients`` (one
    row of four per ``alpha``); the inputs and the wall time."""

    alpha: np.ndarray
    V0: np.ndarray
    V2: np.ndarray
    V2_flow: np.ndarray
    V2_body_unit: np.ndarray
    V2_coefficients: np.ndarray
    f: float
    poiseuille: float
    nu: float
    h: float
    L: float
    seconds: float
    version: str = field(default_factory=package_version, kw_only=True)

    def report(self) -> str:
        """``V0`` and ``V2`` per ``alpha`` (with the flow, and for the unit body force alone),
        as a table."""
        lines = [f"{'alpha':>8} {'V0':>12} {'V2':>13} {'V2 (f=0)':>13} {'V2 (no flow, f=1)':>18}"]
        lines += [f"{r['alpha']:8.4f} {r['V0']:12.8f} {r['V2']:13.6e} {r['V2_flow']:13.6e} "
                  f"{r['V2_body_unit']:18.6e}" for r in self.rows()]
        return "\n".join(lines)

    def rows(self) -> list[dict]:
        """One dict per ``alpha`` (``alpha``, ``V0``, ``V2``, ``V2_flow``, ``V2_body_unit``,
        ``V2_coefficients``)."""
        return [{"alpha": float(a), "V0": float(v0), "V2": float(v2), "V2_flow": float(vf),
                 "V2_body_unit": float(vb), "V2_coefficients": c.tolist()}
                for a, v0, v2, vf, vb, c in zip(self.alpha, self.V0, self.V2, self.V2_flow,
                                                self.V2_body_unit, self.V2_coefficients,
                                                strict=True)]


def second_order_table(alphas, f: float = 0.0, poiseuille: float = 1.0,
                       h: float | None = None, L: float | None = None, nu: float = 0.5,
                       progress=None) -> SecondOrderTable:
    """:func:`second_order_coefficients` at each ``alpha`` (four drive solves each) and the
    ``V2`` cubic read at ``(f, poiseuille)``, at the flow alone and at the unit body force
    alone; ``progress`` (e.g. ``print``) gets a line per ``alpha``."""
    t0 = time.perf_counter()
    alphas = np.atleast_1d(np.asarray(alphas, float))
    if alphas.size == 0:
        raise ValueError("no alpha values given")
    sos = []
    for a in alphas:
        sos.append(second_order_coefficients(a, h=h, L=L, nu=nu))
        if progress is not None:
            progress(f"alpha = {a:.4g}: V2 = {float(sos[-1].V2(f, poiseuille)):.6e} "
                     f"({sos[-1].seconds:.2f} s)")
    mesh = sos[0].lo.rigid.mesh
    return SecondOrderTable(
        alpha=alphas, V0=np.array([so.V0(f, poiseuille) for so in sos]),
        V2=np.array([float(so.V2(f, poiseuille)) for so in sos]),
        V2_flow=np.array([float(so.V2(0.0)) for so in sos]),
        V2_body_unit=np.array([float(so.V2(1.0, 0.0)) for so in sos]),
        V2_coefficients=np.array([np.asarray(so.V2_coefficients, float) for so in sos]),
        f=float(f), poiseuille=float(poiseuille), nu=float(nu), h=mesh.h, L=mesh.L,
        seconds=time.perf_counter() - t0)
