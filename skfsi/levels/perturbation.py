"""Second order in ``eps``: ``V2`` and the ``O(eps^2)`` shape by regular perturbation.

Everything is solved on the undeformed geometry (the sphere ``|X| = alpha``) with the
leading-order fluid and solid operators of :mod:`skfsi.levels.rigid` and
:mod:`skfsi.levels.elasticity` (their factorisations reused); nothing of the ALE level
(:mod:`skfsi.fsi.system`) is used.

The hierarchy
-------------
Particle frame (the particle at rest, the wall sliding at ``-V e_z``), material surface
points ``x = X + eps u0(X) + eps^2 u1(X)``, fluid fields ``w = w0 + eps w1 + eps^2 w2``
defined outside the sphere and continued smoothly into it, ``V = V0 + eps^2 V2``
(``V1 = 0``). Taylor expansion of the no-slip condition ``w(x) = 0`` gives on ``|X| = alpha``::

    w1 = -(u0 . grad) w0,
    w2 = -(u1 . grad) w0 - (u0 . grad) w1 - (1/2) u0 u0 : grad grad w0,

with ``w_k = -V_k e_z`` on the wall and far away. On the sphere ``w0 = 0``, so with the
leading-order pressure ``p`` and shear traction ``tau = sigma0_rtheta`` (spherical
components ``(e_r, e_theta)``, ``' = d/dtheta``) continuity and momentum give::

    d_rho w0 = tau e_theta,      d_theta d_rho w0 = tau' e_theta - tau e_r,
    d_rho^2 w0 = -(tau' + cot(theta) tau) / alpha e_r + (p' - 2 tau) / alpha e_theta,

and ``u u : grad grad w0 = u_r^2 d_rho^2 w0 + 2 u_r u_theta / alpha d_theta d_rho w0
+ u_theta^2 / alpha d_rho w0``. With ``w1 = G e_theta``, ``G = -u0_r tau``, on the sphere::

    (u0 . grad) w1 = u0_r [-(G' + cot(theta) G) / alpha e_r + (sigma1_rtheta + G / alpha) e_theta]
                     + u0_theta / alpha [G' e_theta - G e_r].

``p``, ``tau`` and their ``theta``-derivatives come from the series
(:mod:`skfsi.reflections`, analytic, to about 1e-9); ``sigma1_rtheta`` from the FEM
first-order flow (its consistent nodal load projected on the interface); ``u0`` and
``u1`` are the FEM solid displacements. The fluid's force on the particle may be taken on
any surface enclosing it, hence on the sphere for each order: the ``O(eps^2)`` force is the
reaction drag of ``(w2, p2)``, and it vanishes (the body force's total is fixed by the
volume), which gives ``V2 = F_z[g2] / (6 pi alpha K)`` with ``F_z[g2]`` the drag of the
lab-frame Stokes flow with data ``g2`` on the sphere and none elsewhere.

The solid, reference configuration, ``F = I + eps A + eps^2 B`` with ``A = grad u0``,
``B = grad u1`` (axisymmetric, hoop entries ``u_r / R``), ``P = (F - F^-T) / eps - p_s F^-T``::

    P = P0 + eps P1,  P0 = -p0 I + A + A^T,
    P1 = -p1 I + B + B^T + Q,   Q = -(A^T)^2 + p0 A^T,
    det F = 1:  div u1 = (1/2) (tr(A A) - tr(A)^2).

A compressible particle (Poisson ratio ``nu < 1/2``) is the ALE's compressible neo-Hookean
solid, the same ``P`` with ``ln J + eps p_s / kappa = 0``, ``kappa = lambda = 2 nu / (1 -
2 nu)`` (:func:`skfsi.fsi.level.ale`): ``ln J = eps tr A + eps^2 (tr B - tr(A A) / 2) + ...``, so
``div u0 = -p0 / kappa`` at first order (the linear solid of :mod:`skfsi.levels.elasticity`) and::

    ln J + eps p_s / kappa = 0:  div u1 + p1 / kappa = (1/2) tr(A A).

The traction ``P N = sigma_f(x) cof(F) N`` (Nanson, ``cof F = J F^-T``; ``tr A`` is kept,
``O(1)`` for a compressible particle and weakly zero otherwise) at first order is::

    t1 = sigma1 N + ((u0 . grad) sigma0) N - sigma0 (A^T - tr(A) I) N,
    ((u0 . grad) sigma0) e_r = u0_r [-(tau' + cot(theta) tau) e_r + (p' - 3 tau) e_theta] / alpha
                               + u0_theta / alpha [-(p' + 2 tau) e_r + tau' e_theta],

(on the sphere ``sigma0 = -p I + tau (e_r e_theta + e_theta e_r)``). So ``u1`` solves the
leading-order problem (linear elasticity of the same ``nu``, zero mean axial displacement)::

    int (2 e(u1) - p1 I) : grad w R dX = <l1, w> + int_S (t1 - sigma1 N) . w R ds
                                         - int Q : grad w R dX,
    -int q (div u1 + p1 / kappa) R dX = -int q (tr(A A) - [nu = 1/2] tr(A)^2) / 2 R dX,

``<l1, w>`` the consistent nodal load of the first-order flow. Everything is quadratic in
the two drives (Poiseuille flow with weight ``p``, body force ``f``): ``u1`` is a quadratic
and ``V2`` a cubic form in ``(p, f)``, so four solves per ``alpha`` give every ``f``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq
from skfem import LinearForm, asm

from skfsi.cache import entry, get_or_compute, numerics_tag
from skfsi.checks import check_alpha, check_finite
from skfsi.contour import ContourMeasures, outline, shape_summary, surface_measures
from skfsi.fem import post
from skfsi.fem.axisym import radius
from skfsi.fem.spaces import facet_basis
from skfsi.levels.oneway import LeadingOrder, check_eps, first_order_flow, leading_order
from skfsi.levels.series import SeriesResult, direct, surface_traction
from skfsi.levels.series import field as series_field
from skfsi.mesh.params import MeshParams
from skfsi.mesh.tube import INTERFACE, SOLID
from skfsi.results import Result, package_version, velocity_from_factors

__all__ = ["DriveSolution", "SecondOrder", "SecondOrderResult", "SecondOrderTable",
           "SphereFlow", "coefficients", "cubic", "neutral_alpha", "oneway_bound",
           "oneway_eps_limit",
           "quadratic", "second_order", "second_order_V2", "second_order_coefficients",
           "second_order_solid", "second_order_table", "second_order_velocity", "solve_drive",
           "unit_flows"]

#: Step of the central differences in ``theta`` of the series traction.
_DTHETA = 1e-4


# ------------------------------------------------------------------ leading-order flow data

@dataclass(frozen=True)
class SphereFlow:
    """The leading-order flow on the sphere for one drive ``(p, f)``: pressure ``p`` (FEM
    datum, zero at the wall point ``(0, 1)``), shear traction ``tau``, their
    ``theta``-derivatives and ``tau / sin(theta)`` (finite on the axis). All are linear in
    the drive: :meth:`mix` combines the two unit flows."""

    theta: np.ndarray
    p: np.ndarray
    tau: np.ndarray
    dp: np.ndarray
    dtau: np.ndarray
    tau_over_sin: np.ndarray

    _FIELDS = ("p", "tau", "dp", "dtau", "tau_over_sin")

    @staticmethod
    def mix(P: SphereFlow, T: SphereFlow, p: float, V: float) -> SphereFlow:
        """``p P + V T``: Poiseuille weight ``p`` (sphere fixed) plus translation at ``V``."""
        return SphereFlow(P.theta, *(p * getattr(P, k) + V * getattr(T, k) for k in P._FIELDS))


def _series_pt(series: SeriesResult, theta, V, pois):
    """Series ``(p, tau)`` at any ``theta``, continued by symmetry (``p`` even, ``tau`` odd
    about the axis) beyond ``[0, pi]`` and finite on it; ``V``, ``pois`` as in
    :func:`skfsi.reflections.surface_traction` (arrays: several flows at once)."""
    theta = np.asarray(theta, float)
    sign = np.ones_like(theta)
    t = theta.copy()
    low, high = t < 0, t > np.pi
    t[low], sign[low] = -t[low], -1.0
    t[high], sign[high] = 2 * np.pi - t[high], -1.0
    on_axis = np.sin(t) < 1e-12
    srr, srt = surface_traction(series, np.where(on_axis, 0.5, t), V=V, poiseuille=pois)
    with np.errstate(invalid="ignore", divide="ignore"):   # its shear is 0/0 on the axis
        poles = surface_traction(series, [0.0, np.pi], V=V, poiseuille=pois)[0]
    p = np.where(on_axis, -np.where(t < 1, poles[..., :1], poles[..., 1:]), -srr)
    tau = np.where(on_axis, 0.0, sign * srt)
    return p, tau


def unit_flows(series: SeriesResult, theta) -> tuple[SphereFlow, SphereFlow]:
    """The sphere held fixed in Poiseuille flow and the sphere translating at unit speed
    through fluid at rest, at ``theta``, FEM pressure datum (the series evaluated once for
    both and for the central differences)."""
    theta = np.asarray(theta, float)
    V, pois = np.array([0.0, 1.0]), np.array([1.0, 0.0])
    p_wall = [series_field(series, 0.0, 1.0, V=v).p for v in (0.0, 1.0)]
    shift = (p_wall[0], p_wall[1] - p_wall[0])
    p, tau = _series_pt(series, np.concatenate([theta, theta + _DTHETA, theta - _DTHETA]),
                        V, pois)
    sn, c = np.sin(theta), np.cos(theta)
    flows = []
    for k in range(2):
        (pr, pp, pm), (tr, tp, tm) = p[k].reshape(3, -1), tau[k].reshape(3, -1)
        dp, dtau = (pp - pm) / (2 * _DTHETA), (tp - tm) / (2 * _DTHETA)
        tos = np.where(np.abs(sn) > 1e-3, tr / np.where(sn == 0, 1, sn), dtau / np.sign(c))
        flows.append(SphereFlow(theta, pr - float(shift[k]), tr, dp, dtau, tos))
    return tuple(flows)


def _velocity(series: SeriesResult, p: float, f: float) -> float:
    V_hat, V_tilde = velocity_from_factors(series.D, series.K, series.alpha, f)
    return p * V_hat + V_tilde


# --------------------------------------------------------------------- surface helpers

def _dtheta(theta: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``dy/dtheta`` at the interface nodes of the per-facet quadratic interpolant (vertex
    values averaged over the two facets): ``q' = d01 + d012 (2 t - t0 - t1)`` with the
    divided differences of the facet's nodes ``(t0, t1, t2)``."""
    t0, t1, t2 = theta[0:-2:2], theta[1:-1:2], theta[2::2]
    y0, y1, y2 = y[0:-2:2], y[1:-1:2], y[2::2]
    d01, d12 = (y1 - y0) / (t1 - t0), (y2 - y1) / (t2 - t1)
    d012 = (d12 - d01) / (t2 - t0)
    out = np.zeros_like(y)
    count = np.zeros_like(y)
    for i, t in enumerate((t0, t1, t2)):
        out[i:len(y) - 2 + i:2] += d01 + d012 * (2 * t - t0 - t1)
        count[i:len(y) - 2 + i:2] += 1
    return out / count


def _spherical(spaces, vector: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(e_r, e_theta)`` components of a vector field at the interface nodes."""
    s = post.surface_vector(spaces, vector, names=("c_r", "c_theta"))
    return s.c_r, s.c_theta


# ----------------------------------------------------------------------- solid loads

@LinearForm
def _surface_load(v, w):
    return (w["t"][0] * v[0] + w["t"][1] * v[1]) * radius(w)


@LinearForm
def _volume_load(v, w):
    """``-int Q : grad v R`` with ``Q = -(A^T)^2 + p0 A^T`` (hoop entries included)."""
    u, p0, R = w["u0"], w["p0"], radius(w)
    A = u.grad
    AT = np.swapaxes(A, 0, 1)
    Q = -np.einsum("ik...,kj...->ij...", AT, AT) + p0 * AT
    hoop = u[1] / R
    Qtt = -hoop**2 + p0 * hoop
    return -(np.einsum("ij...,ij...->...", Q, v.grad) + Qtt * v[1] / R) * R


@LinearForm
def _volume_constraint(q, w):
    """``-int q (tr(A A) - c tr(A)^2) / 2 R``: the second-order right-hand side of the
    pressure equation, ``c = 1`` from ``det F = 1`` (``tr A = div u0`` vanishes in the
    continuum, only weakly for the discrete ``u0``), ``c = 0`` from ``ln J + eps p / kappa``
    (compressible)."""
    u, R = w["u0"], radius(w)
    A = u.grad
    trAA = np.einsum("ij...,ji...->...", A, A) + (u[1] / R) ** 2
    trA = A[0, 0] + A[1, 1] + u[1] / R
    return -0.5 * (trAA - w["c"] * trA**2) * q * R


# ------------------------------------------------------------------------ the transfer

@dataclass(frozen=True, eq=False)
class _Context:
    """What every drive at one ``alpha`` shares: the leading order, the series, the
    interface facets (solid side), and the two unit flows of the series at the interface
    nodes and at the facet quadrature points (evaluated once)."""

    lo: LeadingOrder
    series: SeriesResult
    bI: object
    theta: np.ndarray
    nodes: tuple     # (P, T) unit SphereFlows at the interface nodes
    quad: tuple      # ... and at the interface quadrature points (raveled)

    @property
    def K(self) -> float:
        return self.lo.rigid.K

    @property
    def tau_T(self) -> np.ndarray:
        """Shear traction of the translating sphere at the nodes."""
        return self.nodes[1].tau

    def flow(self, p: float, f: float, where: str = "nodes") -> SphereFlow:
        """The leading-order flow of drive ``(p, f)`` at the nodes or quadrature points."""
        return SphereFlow.mix(*getattr(self, where), p, _velocity(self.series, p, f))


def _context(lo: LeadingOrder, series: SeriesResult | None = None) -> _Context:
    series = direct(lo.alpha) if series is None else series
    fs = lo.rigid.spaces
    tube = fs.tube
    theta = post.interface_nodes(fs)[2]
    bI = facet_basis(tube, INTERFACE, tube.elements(SOLID))
    z, r = bI.global_coordinates()
    theta_q = np.arctan2(np.asarray(r), np.asarray(z)).ravel()
    return _Context(lo, series, bI, theta, unit_flows(series, theta),
                    unit_flows(series, theta_q))


def second_order_velocity(ctx: _Context, u0r, u0t, u1r, flow: SphereFlow, l1):
    """``V2`` from the transferred no-slip data (module docstring) for the surface
    displacements ``u0 = (u0r, u0t)``, ``u1r`` at the interface nodes and the first-order
    load ``l1``.

    By the (discrete) reciprocal theorem the drag of the flow with data ``g`` is
    ``2 pi int g . t_T r ds``, ``t_T`` the translating sphere's traction. The data term
    ``-u0_r sigma1_rtheta e_theta`` enters as the reaction functional ``-<l1, a>`` with
    ``a = u0_r tau_T e_theta`` (superconvergent, like the drag), the rest through the
    solve. Returns ``(V2, V2_field, x2)``: ``V2_field`` is the drag of the computed field
    ``x2``, whose data take ``sigma1_rtheta`` pointwise from the projected nodal load (an
    error estimate of that projection, about 1e-3 of ``V2``).
    """
    lo = ctx.lo
    rig = lo.rigid
    fs, op = rig.spaces, rig.operator
    a = lo.alpha
    theta = ctx.theta
    dofs = fs.velocity_dofs(INTERFACE)
    t1 = np.zeros(fs.nu)
    t1[dofs] = post.interface_projection(fs, l1[dofs])
    sigma1_rt = _spherical(fs, t1)[1]
    G = -u0r * flow.tau
    cot_tau = np.cos(theta) * flow.tau_over_sin
    dG = -(_dtheta(theta, u0r) * flow.tau + u0r * flow.dtau)
    conv_r = -u0r * (dG - u0r * cot_tau) / a - u0t * G / a        # (u0 . grad) w1, less
    conv_t = u0r * G / a + u0t * dG / a                            # the sigma1 term
    hess_r = -u0r**2 * (flow.dtau + cot_tau) / a - 2 * u0r * u0t / a * flow.tau
    hess_t = (u0r**2 * (flow.dp - 2 * flow.tau) / a + 2 * u0r * u0t / a * flow.dtau
              + u0t**2 / a * flow.tau)
    g_r = -conv_r - 0.5 * hess_r
    g_t = -u1r * flow.tau - conv_t - 0.5 * hess_t
    six = 6 * np.pi * a * ctx.K
    x_g, = op.solve([post.sphere_data(fs, g_r, g_t)])
    weight = post.sphere_data(fs, np.zeros_like(u0r), u0r * ctx.tau_T)[: fs.nu]
    V2 = (op.drag(x_g) - 2 * np.pi * float(l1 @ weight)) / six
    x_s, = op.solve([post.sphere_data(fs, np.zeros_like(u0r), -u0r * sigma1_rt)])
    x2 = x_g + x_s
    V2_field = op.drag(x2) / six
    return V2, V2_field, x2 + V2_field * rig.x_translate


def second_order_solid(ctx: _Context, s0: np.ndarray, flow_q: SphereFlow, l1: np.ndarray):
    """The second-order solid ``(u1, p1)`` and its load imbalance for the leading-order
    solid state ``s0`` (stacked ``(u0, p0)``), the leading-order flow at the interface
    quadrature points ``flow_q`` and the first-order load ``l1`` (module docstring)."""
    sop = ctx.lo.solid
    ss, bI, a = sop.spaces, ctx.bI, ctx.lo.alpha
    u0 = s0[: ss.nu]
    shape = bI.global_coordinates()[0].shape
    th = flow_q.theta.reshape(shape)
    P_, T_, dP, dT = (getattr(flow_q, k).reshape(shape) for k in ("p", "tau", "dp", "dtau"))
    cotT = np.cos(th) * flow_q.tau_over_sin.reshape(shape)
    uq = bI.interpolate(u0)
    c, s = np.cos(th), np.sin(th)
    er, et = np.array([c, s]), np.array([-s, c])
    ur, ut = uq[0] * c + uq[1] * s, -uq[0] * s + uq[1] * c
    conv = ((-ur * (dT + cotT) - ut * (dP + 2 * T_)) / a * er
            + (ur * (dP - 3 * T_) + ut * dT) / a * et)                 # ((u0 . grad) sigma0) N
    # Nanson: cof(F) N = N + eps (div u0 N - A^T N); div u0 = 0 in the continuum, but the
    # discrete u0 is divergence-free only weakly, and with the term the surface load has
    # the exact total of the continuum (the first variation of a surface-independent force)
    grad = np.asarray(uq.grad)
    ATN = np.einsum("ji...,j...->i...", grad, er) - (grad[0, 0] + grad[1, 1]
                                                     + uq[1] / bI.global_coordinates()[1]) * er
    sig_ATN = -P_ * ATN + T_ * (er * np.einsum("i...,i...->...", et, ATN)
                                + et * np.einsum("i...,i...->...", er, ATN))
    u0f, p0f = ss.u.interpolate(u0), ss.p.interpolate(s0[ss.nu:])
    load = (l1[: ss.nu] + asm(_surface_load, bI, t=conv - sig_ATN)
            + asm(_volume_load, ss.u, u0=u0f, p0=p0f))
    mass = asm(_volume_constraint, ss.p, u0=u0f, c=float(ctx.lo.solid.nu == 0.5))
    (s1, lam), = sop.solve([np.concatenate([load, mass])])
    return s1, lam


@dataclass(frozen=True, eq=False)
class DriveSolution:
    """Second order for one drive: Poiseuille weight ``p``, body force ``f``.

    Attributes
    ----------
    V1, V2, V2_field
        First- and second-order velocities (``V2_field``: the drag of ``x2``, see
        :func:`second_order_velocity`).
    x1, x2
        Lab-frame first- and second-order flows ``(v, p)`` on the fluid spaces.
    s1
        Second-order solid ``(u1, p1)`` on the solid spaces.
    imbalance
        Pinning multiplier of the second-order solid (the first-order force, ``~V1``).
    """

    p: float
    f: float
    V1: float
    V2: float
    V2_field: float
    x1: np.ndarray
    x2: np.ndarray
    s1: np.ndarray
    imbalance: float


def solve_drive(ctx: _Context, p: float, f: float) -> DriveSolution:
    """First- and second-order flow, second-order solid and ``V2`` for the drive ``(p, f)``."""
    lo = ctx.lo
    ss = lo.solid.spaces
    s0 = p * lo.x_P + f * lo.x_B
    u0r, u0t = _spherical(ss, s0[: ss.nu])
    flow = ctx.flow(p, f)
    first = first_order_flow(lo.rigid, u0r, flow.tau, f)
    V1, x1, l1 = first.V1, first.x, post.nodal_load_of(lo.rigid.operator, first.x)
    s1, lam = second_order_solid(ctx, s0, ctx.flow(p, f, "quad"), l1)
    u1r = _spherical(ss, s1[: ss.nu])[0]
    V2, V2_field, x2 = second_order_velocity(ctx, u0r, u0t, u1r, flow, l1)
    return DriveSolution(p, f, V1, V2, V2_field, x1, x2, s1, lam)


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

    the coefficients from four drives: ``(1, 0)``, ``(0, s)``, ``(1, s)``, ``(1, -s)`` with
    ``s = 9 K V_hat / (2 alpha^2)`` (the force whose sedimentation speed is ``V_hat``).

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
    ctx: _Context | None = field(default=None, repr=False, compare=False)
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
    alpha
        Blockage, in ``(0, 1)``.
    h, L
        Near-region element size and tube half-length (``None``: the level's defaults,
        :class:`skfsi.mesh.params.MeshParams`).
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
    ctx = _context(lo, series)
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
    return solve_drive(_context(lo), poiseuille, f).V2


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
    the centre-line speed) of the elastic one: ``sqrt(tol / |V2|)`` (``inf`` if ``V2 = 0``)."""
    tol = check_finite("tol", tol)
    if tol <= 0:
        raise ValueError(f"tol must be positive, got {tol!r}")
    return float(np.inf) if V2 == 0 else float(np.sqrt(tol / abs(V2)))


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
