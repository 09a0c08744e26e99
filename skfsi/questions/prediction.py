"""What an experiment's particle does, from the cheapest level that is accurate enough.

:func:`predict` takes a :class:`skfsi.units.PhysicalProblem` and a relative tolerance on the
velocity. One second-order solve (:func:`skfsi.levels.perturbation.second_order_coefficients`,
the leading order with it) gives ``V0``, ``V2`` and ``u0``; then

* **rigid / one-way** (``V = V0``, shape ``eps u0``; ``V1 = 0``) while the second-order
  correction is below the tolerance: ``eps^2 |V2| <= tol |V0|``;
* **second order** (``V = V0 + eps^2 V2``, shape ``eps u0 + eps^2 u1``) while the estimate
  of the next term is: ``s eps^2 |V2| <= tol |V0|`` with the largest leading-order strain
  ``s = eps max|u0| / alpha`` (:data:`NEXT_TERM`);
* **ALE** (the nonlinear march to ``eps``) beyond, with a warning when the march does not
  reach ``eps`` (a fold or a failure: the request lies past what the continuation reaches,
  see ``skfsi stability-map``).

``|V0|`` is replaced by the speed scale of the drive when the particle is (nearly) pinned,
``|V0| < |V_hat|`` (with a flow), so that the tolerance stays meaningful at ``V0 = 0``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from skfsi.contour import surface_measures
from skfsi.fsi.march import ale
from skfsi.levels.perturbation import SecondOrder, coefficients
from skfsi.results import Result, package_version
from skfsi.units import PhysicalProblem

__all__ = ["Choice", "PredictResult", "ale_state", "check_tol", "choose", "predict"]

LEVELS = ("rigid", "second-order", "ale")

#: The second order's error, ``|V - V0 - eps^2 V2|``, against the estimate ``s eps^2 |V2|``
#: (ALE at h = 0.08): 0.04-0.9 at ``eps <= 0.2`` for alpha 0.2, 0.4, 0.6 with flow and 0.6
#: under ``f = 10`` alone (the error goes as ``eps^4``, the estimate as ``eps^3``); 1.7 at
#: alpha = 0.6, eps = 0.3, next to the fold.
NEXT_TERM = "s eps^2 |V2|"


#: A request whose largest leading-order strain ``eps max|u0| / alpha`` exceeds this is not
#: marched: every ALE march of the stability map ended before 4.13 times the small-strain
#: bound 0.25 (``docs/stability_map.csv``, arclength rows: alpha = 0.9 with flow, past its
#: wrinkle onset; under the body force alone at most 2.25 times, at 0.7).
REACH_STRAIN = 4.5 * 0.25


@dataclass(frozen=True, eq=False)
class PredictResult(Result):
    """The answer, the level that gave it and why, in both unit systems.

    Attributes
    ----------
    level, reason
        The level used (``'rigid'``, ``'second-order'``, ``'ale'``) and why.
    alpha, eps, f, poiseuille
        The dimensionless problem.
    V0, V2, V
        The rigid velocity, the second-order coefficient and the answer (tube units).
    error_estimate
        The estimated relative error of ``V`` at that level.
    velocity_m_per_s, front_m, rear_m
        The velocity and the radial displacement of the front and rear, in SI units.
    warning
        Non-empty when the request lies past the ALE's reach or a surface onset.
    eps_crease, eps_wrinkle
        Where the ALE march met the crease and wrinkle onsets (NaN: not met or not run).
    shape
        The contour's measures (:class:`skfsi.contour.ContourMeasures`, with µm and µm²).
    h, tol
        The mesh of the level used and the tolerance asked for.
    """

    level: str
    reason: str
    alpha: float
    eps: float
    f: float
    poiseuille: float
    V0: float
    V2: float
    V: float
    error_estimate: float           #: relative, of the level used (``nan`` for the ALE)
    velocity_m_per_s: float
    front_m: float                  #: radial displacement of the front (theta = 0)
    rear_m: float                   #: and of the rear (theta = pi)
    warning: str = ""
    seconds: float = 0.0
    #: the ALE march's crease and wrinkle onsets (:attr:`skfsi.fsi.march.AleResult.eps_crease`;
    #: NaN: not reached, or no march made)
    eps_crease: float = float("nan")
    eps_wrinkle: float = float("nan")
    #: the contour's cytometry measures at the answer (:class:`skfsi.contour.ContourMeasures`
    #: as a dict, tube radii) and their lengths in µm, areas in µm²
    #: (:meth:`~skfsi.contour.ContourMeasures.physical`); empty when no level answers
    shape: dict = field(default_factory=dict)
    h: float | None = None
    tol: float = 1e-3
    version: str = field(default_factory=package_version, kw_only=True)


def _scale(c: SecondOrder, p: float, f: float, V0: float) -> float:
    """``|V0|``, or the drive's own speed when the particle is nearly pinned."""
    drive = abs(c.V0(0.0, p)) if p else abs(c.V0(f, 0.0))
    return max(abs(V0), drive)


@dataclass(frozen=True)
class Choice:
    """The cheapest level accurate to ``tol`` in ``V`` (module doc): ``level`` (``'rigid'``,
    ``'second-order'`` or ``'ale'``), the estimates that chose it (relative: ``second = eps^2
    |V2| / |V0|``, ``next_term`` = :data:`NEXT_TERM` ``/ |V0|``), the leading-order strain
    ``eps max|u0| / alpha`` and the reason in words."""

    level: str
    second: float
    next_term: float
    strain: float
    reason: str

    @property
    def error_estimate(self) -> float:
        """The chosen level's estimated relative error in ``V`` (``nan`` for the ALE)."""
        return {"rigid": self.second, "second-order": self.next_term}.get(self.level,
                                                                            float("nan"))


def check_tol(tol: float) -> float:
    """``tol`` (a relative error in the velocity) in ``(0, 1)``, else a ``ValueError``."""
    if not (np.isfinite(tol) and 0 < tol < 1):
        raise ValueError(f"tol (relative error in the velocity) must lie in (0, 1), got {tol}")
    return float(tol)


def choose(c: SecondOrder, eps: float, f: float, p: float, tol: float) -> Choice:
    """The level :func:`predict` uses at ``(eps, f, poiseuille = p)`` for ``tol``."""
    tol = check_tol(tol)
    V0, V2 = c.V0(f, p), c.V2(f, p)
    second = eps**2 * abs(V2) / _scale(c, p, f, V0)
    strain = eps * float(np.hypot(*c.u0(f, p)).max()) / c.alpha
    nxt = strain * second
    if second <= tol:
        return Choice("rigid", second, nxt, strain,
                      f"eps^2 |V2| / |V0| = {second:.1e} <= tol {tol:g}: the rigid sphere's V0 "
                      f"(V1 = 0), the one-way shape eps u0")
    if nxt <= tol:
        return Choice("second-order", second, nxt, strain,
                      f"eps^2 |V2| / |V0| = {second:.1e} > tol {tol:g}, the next term's "
                      f"estimate {NEXT_TERM} / |V0| = {nxt:.1e} <= tol: the second order")
    return Choice("ale", second, nxt, strain,
                  f"the second order's next term ({NEXT_TERM} / |V0| = {nxt:.1e}) exceeds tol "
                  f"{tol:g}: the nonlinear ALE march")


def ale_state(r, eps: float) -> tuple[float, float, float, str]:
    """``V`` and the front and rear ``u_r`` of the ALE march ``r`` at ``eps`` (NaN if it did
    not reach it), and a warning: the march stopped before ``eps``, or ``eps`` is past the
    crease or the wrinkle onset of the surface (empty if neither)."""
    if not (len(r.eps) and np.isclose(r.eps[-1], eps)):
        nan = float("nan")
        return nan, nan, nan, (f"eps = {eps:.4g} is beyond what the ALE continuation reaches "
                               f"here ({r.eps_max_reached:.4g}, {r.stop_kind}; see skfsi "
                               f"stability-map): no level answers this request")
    warning = ""
    past = [(name, e) for name, e in (("wrinkle", r.eps_wrinkle), ("crease", r.eps_crease))
            if e <= eps]
    if past:
        name, e = past[0]
        warning = (f"eps = {eps:.4g} is past the {name} onset of the surface (l3/l1 reaches "
                   f"{'3.4' if name == 'wrinkle' else '2.4'} at eps = {e:.4g}): the smooth "
                   "state is " + ("unstable to short waves" if name == "wrinkle" else
                                  "metastable, a crease may form"))
    return float(r.V[-1]), float(r.u_r[-1][0]), float(r.u_r[-1][-1]), warning


def predict(problem: PhysicalProblem, tol: float = 1e-3, h: float | None = None,
            progress=None) -> PredictResult:
    """The particle velocity and front/rear displacement of ``problem`` (module doc).

    Parameters
    ----------
    problem
        The experiment (:func:`skfsi.physical`).
    tol
        Relative tolerance on the velocity that picks the level.
    h
        Element size of the levels' meshes (``None``: each level's default).
    progress
        A callable given the ALE march's lines, when the ALE is needed, or ``None``.
    """
    t0 = time.perf_counter()
    a, eps, f, p = problem.alpha, problem.eps, problem.f, problem.poiseuille
    check_tol(tol)                      # before the solve; choose() uses it
    c = coefficients(a, h)
    V0, V2 = c.V0(f, p), c.V2(f, p)
    u0, u1 = c.u0(f, p), c.u1(f, p)
    choice = choose(c, eps, f, p, tol)
    level, reason, est = choice.level, choice.reason, choice.error_estimate
    warning, onsets, h_used = "", {}, c.h
    u = None
    if level == "rigid":
        V, u = V0, eps * u0
    elif level == "second-order":
        V, u = V0 + eps**2 * V2, eps * u0 + eps**2 * u1
    else:
        V = front = rear = float("nan")
        if choice.strain > REACH_STRAIN:
            warning = (f"the leading-order strain eps max|u0| / alpha = {choice.strain:.2f} "
                       f"exceeds {REACH_STRAIN:g}, beyond every ALE march of the stability "
                       f"map: no level answers this request (not marched)")
        else:
            r = ale(a, f, eps=[eps], h=h, poiseuille=p, progress=progress)
            onsets = {"eps_crease": r.eps_crease, "eps_wrinkle": r.eps_wrinkle}
            V, front, rear, warning = ale_state(r, eps)
            h_used = r.h
            if np.isfinite(V):
                u = np.array([r.u_r[-1], r.u_theta[-1]])
                theta = r.theta
    shape = {}
    if u is not None:
        if level != "ale":
            front, rear, theta = u[0, 0], u[0, -1], c.theta
        m = surface_measures(a, theta, u[0], u[1])
        shape = {**m.as_dict(), **m.physical(problem)}
    return PredictResult(**onsets, level=level, reason=reason, alpha=a, eps=eps, f=f,
                         poiseuille=p,
                         V0=V0, V2=V2, V=float(V), error_estimate=float(est),
                         velocity_m_per_s=problem.velocity(float(V)),
                         front_m=float(problem.length(front)),
                         rear_m=float(problem.length(rear)), warning=warning,
                         seconds=time.perf_counter() - t0, h=h_used, tol=tol, shape=shape)
