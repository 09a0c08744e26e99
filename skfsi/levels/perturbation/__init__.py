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
leading-order pressure ``p`` and shear traction ``tau = e_R . sigma0 e_theta`` (spherical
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

from skfsi.levels.perturbation.drives import (
    DriveSolution,
    SphereFlow,
    second_order_solid,
    second_order_velocity,
    solve_drive,
    unit_flows,
)
from skfsi.levels.perturbation.expansion import (
    ONEWAY_TOL,
    SecondOrder,
    SecondOrderResult,
    SecondOrderTable,
    coefficients,
    cubic,
    neutral_alpha,
    oneway_bound,
    oneway_eps_limit,
    quadratic,
    second_order,
    second_order_coefficients,
    second_order_table,
    second_order_V2,
)

__all__ = ["ONEWAY_TOL", "DriveSolution", "SecondOrder", "SecondOrderResult", "SecondOrderTable",
           "SphereFlow", "coefficients", "cubic", "neutral_alpha", "oneway_bound",
           "oneway_eps_limit", "quadratic", "second_order", "second_order_V2",
           "second_order_coefficients", "second_order_solid", "second_order_table",
           "second_order_velocity", "solve_drive", "unit_flows"]
