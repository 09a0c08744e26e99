"""The one-way coupled leading order in a power-law fluid.

At leading order in ``eps`` the particle is the rigid sphere, so its flow is the rigid
level's in the power law (:class:`skfsi.levels.rigid.FlowOperator`), now nonlinear in the
drives: nothing superposes in ``f``, and each body force is a flow solve of its own. The
solid stays linear in its load: ``u0`` solves the leading-order elasticity problem
(:mod:`skfsi.levels.elasticity`) loaded by that flow's consistent nodal load and the body
force ``f int w_z r dA``. The first-order flow is the linearisation of the power law about
the leading-order flow (its Jacobian ``J``, :meth:`FlowOperator.jacobian`): the no-slip
data moved from the displaced surface to the sphere, ``v1 = -u0_r dv0_theta/dR e_theta``
with ``dv0_theta/dR`` the shear rate at the wall, ``sign(t) |t|^(1/n)`` from the shear
traction ``t``, which is ``eta dv0_theta/dR`` (the wall's strain is a pure shear there), and
``V1`` from the linearised force balance ``F(J; x_g) + V1 F(J; x_t) = 0``.
"""

from __future__ import annotations

import numpy as np

from skfsi.continuation import newton
from skfsi.fem import post
from skfsi.fem.axisym import TWO_PI
from skfsi.fem.spaces import fluid_spaces, solid_spaces
from skfsi.levels.elasticity import solid_operator, stress
from skfsi.levels.rigid import (
    RIGID_NEWTON,
    RigidFlowResult,
    _dirichlet,
    _RigidFlow,
    flow_operator,
    translation_data,
)
from skfsi.linalg import factorize
from skfsi.mesh.tube import INTERFACE, TubeMesh
from skfsi.rheology import PowerLaw

__all__ = ["power_law_leading_order"]


class _Drives:
    """The free particle's power-law flow for any body force ``f``, each solve started from
    the last one's state (Newton at the law's index, no continuation in ``n`` after the
    first), and the solid's response to it."""

    def __init__(self, tube: TubeMesh, law: PowerLaw, solver: str, nu: float,
                 poiseuille: float = 1.0):
        self.poiseuille = poiseuille
        self.op = flow_operator(fluid_spaces(tube), law)
        self.solid = solid_operator(solid_spaces(tube), solver, nu=nu)
        self._last = None

    def flow(self, f: float) -> tuple[np.ndarray, float]:
        """The stacked lab-frame flow and ``V0`` of the free particle at ``f``."""
        problem = _RigidFlow(self.op, self.poiseuille, None, f)
        if self._last is None:
            x = problem.solve(RIGID_NEWTON)
        else:
            sol = newton(problem, self._last, self.op.law.flow_index, RIGID_NEWTON)
            if not sol.converged:
                raise ValueError(f"the power-law flow at f = {f:g} did not converge "
                                 f"({sol.reason})")
            x = problem.state(sol.y, self.op.law.flow_index)
        self._last = np.concatenate([x[problem.free], [x[problem.e > 0][0]]])
        return x, float(x[problem.e > 0][0])

    def response(self, x: np.ndarray, f: float) -> tuple[np.ndarray, float]:
        """The solid ``(u0, p0)`` loaded by the flow ``x`` and the body force ``f``, and the
        pinning multiplier (the load's imbalance)."""
        nu = self.solid.spaces.nu
        load = post.nodal_load_of(self.op, x) + f * self.solid.body[:nu]
        ((xs, lam),) = self.solid.solve([load])
        return xs, lam

    def front(self, f: float) -> float:
        """``u0_r`` at the front (``theta = 0``) at ``f``."""
        xs, _ = self.response(self.flow(f)[0], f)
        return float(self.surface(xs).u_r[0])

    def surface(self, xs: np.ndarray) -> post.SurfaceField:
        return post.surface_vector(self.solid.spaces, xs[: self.solid.spaces.nu],
                                   names=("u_r", "u_theta"))


def _first_order_V(op, x0: np.ndarray, u0_r: np.ndarray, traction: np.ndarray) -> float:
    """``V1`` of the linearised first-order flow (module doc)."""
    spaces = op.spaces
    n = op.law.flow_index
    shear = np.sign(traction) * np.abs(traction) ** (1.0 / n)
    J = op.jacobian(x0).tocsr()
    D = _dirichlet(spaces)
    free = np.setdiff1d(spaces.active, D)
    solve = factorize(J[free][:, free])
    sz = spaces.velocity_dofs(INTERFACE, "z")

    def linear_flow(G):
        x = G.copy()
        x[free] = solve(-(J[free] @ G))
        return -TWO_PI * float((J @ x)[sz].sum())

    F_g = linear_flow(post.sphere_data(spaces, np.zeros_like(shear), -u0_r * shear))
    F_t = linear_flow(translation_data(spaces))
    return -F_g / F_t


def power_law_leading_order(tube: TubeMesh, f: float, law: PowerLaw, solver: str = "superlu",
                            nu: float = 0.5, poiseuille: float = 1.0,
                            critical: bool = True) -> dict:
    """The one-way level's leading order in the power law ``law`` on ``tube`` (module doc):
    ``V0`` the free particle's root, ``u0`` the solid's response to its flow (at the
    interface nodes, per unit ``eps``), the solid's shear-stress extremes, ``f_critical`` the
    root in ``f`` of the front displacement (secant, each flow solve started from the
    last), ``V1`` from the linearised flow: the fields of
    :class:`skfsi.levels.oneway.OneWayResult` that do not depend on ``eps``.

    Parameters
    ----------
    tube
        The mesh (its far field resolved: :data:`skfsi.mesh.params.FAR_RESOLVED`).
    f
        Body force.
    law
        The :class:`skfsi.rheology.PowerLaw`.
    solver
        The solid's linear solver.
    nu
        The particle's Poisson ratio.
    poiseuille
        The flow's amplitude (1: the flow; 0: the body force alone).
    critical
        Whether to find ``f_critical`` (several flow solves; ``False``: NaN).
    """
    drives = _Drives(tube, law, solver, nu, poiseuille)
    x, V0 = drives.flow(f)
    xs, lam = drives.response(x, f)
    surf = drives.surface(xs)
    ext = stress(drives.solid.spaces, xs).extremes("sigma_rtheta")
    alpha = tube.params.alpha
    rigid = RigidFlowResult(alpha=alpha, f=f, D=np.nan, K=np.nan, V_hat=np.nan,
                            V_tilde=np.nan, V0=V0, ndofs=0, seconds=0.0, operator=drives.op,
                            x=x, mesh=tube.params)
    traction = post.recovered_traction(rigid).sigma_rtheta
    return dict(
        alpha=alpha, f=f, V0=V0, V1=_first_order_V(drives.op, x, surf.u_r, traction),
        u0_r_front=float(surf.u_r[0]), u0_r_rear=float(surf.u_r[-1]),
        f_critical=_secant(drives.front, f, float(surf.u_r[0])) if critical else np.nan,
        sigma_rtheta_min=ext["min"],
        sigma_rtheta_max=ext["max"], sigma_rtheta_min_at=ext["min_at"],
        sigma_rtheta_max_at=ext["max_at"], imbalance=lam, theta=surf.theta, u0_r=surf.u_r,
        u0_theta=surf.u_theta, h=tube.params.h, L=tube.params.L, nu=nu,
        medium={"flow_index": law.flow_index, "delta": law.delta})


def _secant(front, f0: float, u0: float, tol: float = 1e-9, max_iter: int = 30) -> float:
    """The body force where ``front(f)`` vanishes, by the secant method from ``(f0, u0)``
    and ``f0 + 10`` (the front displacement is smooth and monotone in ``f``), until a step
    moves ``f`` by less than ``tol max(1, |f|)`` (each ``front`` is a Newton solve, to
    about 1e-9)."""
    f1 = f0 + 10.0
    u1 = front(f1)
    for _ in range(max_iter):
        if u1 == u0:
            return f1
        step = u1 * (f1 - f0) / (u1 - u0)
        f0, u0, f1 = f1, u1, f1 - step
        if abs(step) <= tol * max(1.0, abs(f1)):
            return f1
        u1 = front(f1)
    raise ValueError(f"the critical body force did not converge (front u0_r = {u1:.2e})")
