"""Second order in ``eps``: ``V2`` and the ``O(eps^2)`` shape by regular perturbation.

Everything is solved on the undeformed geometry (the sphere ``|X| = alpha``) with the
leading-order fluid and solid operators of :mod:`skfsi.levels.rigid` and
:mod:`skfsi.levels.elasticity` (their factorisations reused); nothing of the ALE level
(:mod:`skfsi.fsi.system`) is used.

The hierarchy
-------------
In the notation of the model page (docs/model.md, "Notation"). Particle frame (the particle
at rest, the wall sliding at ``-V e_z``), material surface points ``x = X + eps u0(X) +
eps^2 u1(X)``, fluid fields ``v = v0 + eps v1 + eps^2 v2`` defined outside the sphere and
continued smoothly into it, ``V = V0 + eps^2 V2``
(``V1 = 0``). Taylor expansion of the no-slip condition ``v(x) = 0`` gives on ``|X| = alpha``::

    v1 = -(u0 . grad) v0,
    v2 = -(u1 . grad) v0 - (u0 . grad) v1 - (1/2) u0 u0 : grad grad v0,

with ``w_k = -V_k e_z`` on the wall and far away. On the sphere ``v0 = 0``, so with the
leading-order pressure ``p_f0`` and shear traction ``tau = e_R . sigma0 e_theta`` (spherical
components ``(e_R, e_theta)``, ``' = d/dtheta``) continuity and momentum give::

    d_R v0 = tau e_theta,      d_theta d_R v0 = tau' e_theta - tau e_R,
    d_R^2 v0 = -(tau' + cot(theta) tau) / alpha e_R + (p_f0' - 2 tau) / alpha e_theta,

and ``u u : grad grad v0 = u_R^2 d_R^2 v0 + 2 u_R u_theta / alpha d_theta d_R v0
+ u_theta^2 / alpha d_R v0``. With ``v1 = g1 e_theta``, ``g1 = -u0_R tau``, on the sphere::

    (u0 . grad) v1 = u0_R [-(g1' + cot(theta) g1) / alpha e_R
                           + (sigma1_Rtheta + g1 / alpha) e_theta]
                     + u0_theta / alpha [g1' e_theta - g1 e_R].

``p_f0``, ``tau`` and their ``theta``-derivatives come from the series
(:mod:`skfsi.reflections`, analytic, to about 1e-9); ``sigma1_Rtheta`` from the FEM
first-order flow (its consistent nodal load projected on the interface); ``u0`` and
``u1`` are the FEM solid displacements. The fluid's force on the particle may be taken on
any surface enclosing it, hence on the sphere for each order: the ``O(eps^2)`` force is the
reaction drag of ``(v2, p2)``, and it vanishes (the body force's total is fixed by the
volume), which gives ``V2 = F_z[g2] / (6 pi alpha K)`` with ``F_z[g2]`` the drag of the
lab-frame Stokes flow with data ``g2`` on the sphere and none elsewhere.

The solid, reference configuration, ``F = I + eps G0 + eps^2 G1`` with ``G0 = grad u0``,
``G1 = grad u1`` (axisymmetric, hoop entries ``u_r / r``), ``P = (F - F^-T) / eps - p_s F^-T``
(the model's ``-p_s J F^-T`` with the continuum's ``J = 1``)::

    P = P0 + eps P1,  P0 = -p_s0 I + G0 + G0^T,
    P1 = -p_s1 I + G1 + G1^T + Pq,   Pq = -(G0^T)^2 + p_s0 G0^T,
    det F = 1:  div u1 = (1/2) (tr(G0 G0) - tr(G0)^2).

A compressible particle (Poisson ratio ``nu < 1/2``) is the ALE's compressible neo-Hookean
solid, ``P = (F - F^-T) / eps - p_s F^-T`` with ``ln J + eps p_s / kappa = 0``, ``kappa =
lambda = 2 nu / (1 - 2 nu)`` (:func:`skfsi.fsi.level.ale`): ``ln J = eps tr G0 + eps^2 (tr
G1 - tr(G0 G0) / 2) + ...``, so
``div u0 = -p_s0 / kappa`` at first order (the linear solid of :mod:`skfsi.levels.elasticity`) and::

    ln J + eps p_s / kappa = 0:  div u1 + p_s1 / kappa = (1/2) tr(G0 G0).

The traction ``P N = sigma_f(x) cof(F) N`` (Nanson, ``cof F = J F^-T``; ``tr G0`` is kept,
``O(1)`` for a compressible particle and weakly zero otherwise) at first order is::

    t1 = sigma1 N + ((u0 . grad) sigma0) N - sigma0 (G0^T - tr(G0) I) N,
    ((u0 . grad) sigma0) e_R = u0_R [-(tau' + cot(theta) tau) e_R + (p_f0' - 3 tau) e_theta] / alpha
                               + u0_theta / alpha [-(p_f0' + 2 tau) e_R + tau' e_theta],

(on the sphere ``sigma0 = -p_f0 I + tau (e_R e_theta + e_theta e_R)``). So ``u1`` solves the
leading-order problem (linear elasticity of the same ``nu``, zero mean axial displacement)::

    int (2 e(u1) - p_s1 I) : grad w r dX = <l1, w> + int_S (t1 - sigma1 N) . w r ds
                                         - int Pq : grad w r dX,
    -int q (div u1 + p_s1 / kappa) r dX = -int q (tr(G0 G0) - [nu = 1/2] tr(G0)^2) / 2 r dX,

``<l1, w>`` the consistent nodal load of the first-order flow. Everything is quadratic in
the two drives (Poiseuille flow with weight ``poiseuille``, body force ``f``): ``u1`` is a quadratic
and ``V2`` a cubic form in ``(poiseuille, f)``, so four solves per ``alpha`` give every ``f``.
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
