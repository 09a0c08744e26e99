"""What an experiment's particle does, from the cheapest level that is accurate enough.

:func:`predict` takes a :class:`skfsi.units.PhysicalProblem` and a relative tolerance on the
velocity. One second-order solve (:func:`skfsi.levels.perturbation.second_order_coefficients`,
the leading order with it) gives ``V0``, ``V2`` and ``u0``; then

* **rigid / one-way** (``V = V0``, shape ``eps u0``; ``V1 = 0``) while the second-order
  correction is below the tolerance: ``eps^2 |V2| <= tol |V0|``;
* **second order** (``V = V0 + eps^2 V2``, shape ``eps u0 + eps^2 u1``) while the estimate
  of the next term is: ``s0 eps^2 |V2| <= tol |V0|`` with the largest leading-order strain
  ``s0 = eps max|u0| / alpha`` (:data:`NEXT_TERM`);
* **ALE** (the nonlinear march to ``eps``) beyond, with a warning when the march does not
  reach ``eps`` (a fold or a failure: the request lies past what the continuation reaches,
  see ``skfsi stability-map``).

``|V0|`` is replaced by the speed scale of the drive when the particle is (nearly) pinned,
``|V0| < |V_hat|`` (with a flow), so that the tolerance stays meaningful at ``V0 = 0``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from skfsi.contour import surface_measures
from skfsi.levels.accuracy import cheapest, velocity_estimates
from skfsi.levels.perturbation import SecondOrder
from skfsi.registry import Point, answer
from skfsi.results import Result, package_version
from skfsi.units import PhysicalProblem

__all__ = ["Choice", "PredictResult", "check_tol", "choose", "predict"]

LEVELS = ("rigid", "second-order", "ale")

#: The second order's error estimate: its correction times the leading-order strain ``s0``,
#: an overestimate at small ``eps`` (the error goes as ``eps^4``, the estimate as ``eps^3``;
#: docs/second-order.md compares the two with the ALE).
NEXT_TERM = "s0 eps^2 |V2|"


#: A request whose largest leading-order strain ``eps max|u0| / alpha`` exceeds this is not
#: marched: no ALE march of the stability map gets that far (``docs/stability_map.csv``).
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
    medium
        The medium (``name``, ``flow_index``, ``consistency`` in Pa s^n, ``temperature``,
        ``model``) when it is a power law, else ``None``.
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
    #: the ALE march's crease and wrinkle onsets (:attr:`skfsi.fsi.level.AleResult.eps_crease`;
    #: NaN: not reached, or no march made)
    eps_crease: float = float("nan")
    eps_wrinkle: float = float("nan")
    #: the contour's cytometry measures at the answer (:class:`skfsi.contour.ContourMeasures`
    #: as a dict, tube radii) and their lengths in µm, areas in µm²
    #: (:meth:`~skfsi.contour.ContourMeasures.physical`); empty when no level answers
    shape: dict = field(default_factory=dict)
    h: float | None = None
    tol: float = 1e-3
    medium: dict | None = None
    version: str = field(default_factory=package_version, kw_only=True)

    def report(self) -> str:
        """The level used and why, the velocity in both unit systems and the front and
        rear displacement in micrometres."""
        return "\n".join([
            f"alpha = {self.alpha:.4g}, eps = {self.eps:.4g}, f = {self.f:.4g}"
            + ("" if self.poiseuille else " (no flow: velocities on the sedimentation scale)")
            + ("" if self.medium is None else
               f"; {self.medium['name']}, power law n = {self.medium['flow_index']:.4g}"),
            f"level: {self.level} ({self.reason})",
            f"V = {self.V:.6g} (V0 = {self.V0:.6g}, V2 = {self.V2:.4g}): "
            f"{self.velocity_m_per_s * 1e3:.6g} mm/s",
            f"front and rear move out by {self.front_m * 1e6:.4g} um and "
            f"{self.rear_m * 1e6:.4g} um (radially)"])

def _predict_in(problem, point, h, context, tol, t0) -> PredictResult:
    """:func:`predict` in a power law: no second order estimates the error, so the ALE
    answers (the one-way level's ``V0`` and strain decide whether it can)."""
    a, law, nan = problem.alpha, problem.law, float("nan")
    (one,) = answer("one-way", a, [point], h, context, law)
    strain = float(np.hypot(one.u_r, one.u_theta).max()) / a
    reason = (f"power law n = {law.flow_index:g}: no second order estimates the error, so "
              f"the nonlinear ALE march")
    state, warning, onsets, h_used = None, "", {}, None
    if strain > REACH_STRAIN:
        warning = (f"the leading-order strain eps max|u0| / alpha = {strain:.2f} exceeds "
                   f"{REACH_STRAIN:g}, beyond every ALE march of the stability map: no level "
                   f"answers this request (not marched)")
    else:
        (state,) = answer("ale", a, [point], h, context, law)
        r = context["ale"]
        onsets = {"eps_crease": r.eps_crease, "eps_wrinkle": r.eps_wrinkle}
        warning, h_used = state.note, r.mesh.h
    V, front, rear = (state.V, state.u_r_front, state.u_r_rear) if state else (nan, nan, nan)
    shape = {}
    if state is not None and np.isfinite(V):
        m = surface_measures(a, state.theta, state.u_r, state.u_theta)
        shape = {**m.as_dict(), **m.physical(problem)}
    return PredictResult(**onsets, level="ale", reason=reason, alpha=a, eps=point.eps,
                         f=point.f, poiseuille=point.poiseuille, V0=one.values["V0"], V2=nan,
                         V=float(V), error_estimate=nan,
                         velocity_m_per_s=problem.velocity(float(V)),
                         front_m=float(problem.length(front)),
                         rear_m=float(problem.length(rear)), warning=warning,
                         seconds=time.perf_counter() - t0, h=h_used, tol=tol, shape=shape,
                         medium=problem.medium.as_dict())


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
    """The level :func:`predict` uses at ``(eps, f, poiseuille = p)`` for ``tol``: the rule
    of :mod:`skfsi.levels.accuracy` on the velocity, relative to the particle's speed."""
    tol = check_tol(tol)
    V0, V2 = c.V0(f, p), c.V2(f, p)
    strain = eps * float(np.hypot(*c.u0(f, p)).max()) / c.alpha
    est = velocity_estimates(eps, V2, strain, _scale(c, p, f, V0))
    second, nxt = est["rigid"], est["second-order"]
    level = cheapest(est, tol)
    if level == "rigid":
        return Choice("rigid", second, nxt, strain,
                      f"eps^2 |V2| / |V0| = {second:.1e} <= tol {tol:g}: the rigid sphere's V0 "
                      f"(V1 = 0), the one-way shape eps u0")
    if level == "second-order":
        return Choice("second-order", second, nxt, strain,
                      f"eps^2 |V2| / |V0| = {second:.1e} > tol {tol:g}, the next term's "
                      f"estimate {NEXT_TERM} / |V0| = {nxt:.1e} <= tol: the second order")
    return Choice("ale", second, nxt, strain,
                  f"the second order's next term ({NEXT_TERM} / |V0| = {nxt:.1e}) exceeds tol "
                  f"{tol:g}: the nonlinear ALE march")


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
    point, context = Point(f, p, eps), {"progress": progress}
    if problem.law is not None:
        return _predict_in(problem, point, h, context, tol, t0)
    (second,) = answer("second-order", a, [point], h, context)
    c = context["second-order"]
    V0, V2 = second.values["V0"], second.values["V2"]
    choice = choose(c, eps, f, p, tol)
    level, reason, est = choice.level, choice.reason, choice.error_estimate
    warning, onsets, h_used = "", {}, c.h
    state = None
    if level == "rigid":                # the second order's leading terms: V0, eps u0
        u0 = eps * c.u0(f, p)
        state = replace(second, V=V0, u_r_front=u0[0, 0], u_r_rear=u0[0, -1], u_r=u0[0],
                        u_theta=u0[1])
    elif level == "second-order":
        state = second
    elif choice.strain > REACH_STRAIN:
        warning = (f"the leading-order strain eps max|u0| / alpha = {choice.strain:.2f} "
                   f"exceeds {REACH_STRAIN:g}, beyond every ALE march of the stability "
                   f"map: no level answers this request (not marched)")
    else:
        (state,) = answer("ale", a, [point], h, context)
        r = context["ale"]
        onsets = {"eps_crease": r.eps_crease, "eps_wrinkle": r.eps_wrinkle}
        warning, h_used = state.note, r.mesh.h
    nan = float("nan")
    V, front, rear = (state.V, state.u_r_front, state.u_r_rear) if state else (nan, nan, nan)
    shape = {}
    if state is not None and np.isfinite(V):
        m = surface_measures(a, state.theta, state.u_r, state.u_theta)
        shape = {**m.as_dict(), **m.physical(problem)}
    return PredictResult(**onsets, level=level, reason=reason, alpha=a, eps=eps, f=f,
                         poiseuille=p,
                         V0=V0, V2=V2, V=float(V), error_estimate=float(est),
                         velocity_m_per_s=problem.velocity(float(V)),
                         front_m=float(problem.length(front)),
                         rear_m=float(problem.length(rear)), warning=warning,
                         seconds=time.perf_counter() - t0, h=h_used, tol=tol, shape=shape)
