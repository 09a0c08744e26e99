"""One drive of the second order: the leading-order flow's data on the sphere, the
``O(eps^2)`` boundary data it transfers, the velocity ``V2`` and the solid ``u1`` it
gives (the package's docstring derives them)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import LinearForm, asm

from skfsi.fem import post
from skfsi.fem.axisym import radius
from skfsi.fem.spaces import facet_basis, interface_nodes
from skfsi.levels.oneway import LeadingOrder, first_order_flow
from skfsi.levels.series import SeriesResult, direct, surface_traction
from skfsi.levels.series import field as series_field
from skfsi.mesh.tube import INTERFACE, SOLID
from skfsi.results import velocity_from_factors

__all__ = ["Context", "DriveSolution", "SphereFlow", "drive_context", "second_order_solid",
           "second_order_velocity", "solve_drive", "unit_flows"]


#: Step of the central differences in ``theta`` of the series traction.
_DTHETA = 1e-4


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


@dataclass(frozen=True, eq=False)
class Context:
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


def drive_context(lo: LeadingOrder, series: SeriesResult | None = None) -> Context:
    series = direct(lo.alpha) if series is None else series
    fs = lo.rigid.spaces
    tube = fs.tube
    theta = interface_nodes(fs.u, fs.tube)[2]
    bI = facet_basis(tube, INTERFACE, tube.elements(SOLID))
    z, r = bI.global_coordinates()
    theta_q = np.arctan2(np.asarray(r), np.asarray(z)).ravel()
    return Context(lo, series, bI, theta, unit_flows(series, theta),
                    unit_flows(series, theta_q))


def second_order_velocity(ctx: Context, u0r, u0t, u1r, flow: SphereFlow, l1):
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


def second_order_solid(ctx: Context, s0: np.ndarray, flow_q: SphereFlow, l1: np.ndarray):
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


def solve_drive(ctx: Context, p: float, f: float) -> DriveSolution:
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
