"""The inverse problem: the particle's shear modulus from what was seen in the capillary.

Observables (each a value and its standard error): the velocity (m/s, or relative to the
mean flow speed), the radial displacement of the front and of the rear (m), the
length-to-width ratio ``aspect`` and RT-DC's ``deformation`` ``1 - circularity``
(:func:`skfsi.contour.surface_measures`). Each is a function ``g(eps)`` at the experiment's
``(alpha, f)``; its root ``g(eps) = measured`` gives ``eps``, hence ``mu_s = mu_f U_c /
(eps rho0)``, and ``sigma_eps = sigma / |g'(eps)|``.

``g`` comes from the second order (closed form once ``u0``, ``u1``, ``V2`` are known:
``V0 + eps^2 V2``, the shape ``X + eps u0 + eps^2 u1``) while the leading-order strain
``eps max|u0| / alpha`` stays below :data:`SECOND_STRAIN`, and beyond it from a table of
ALE states over ``eps`` at ``(alpha, f)`` (one march, cached beside the meshes, made on
demand), interpolated; a measurement beyond the table's last ``eps`` is an error, not an
extrapolation. Several observables are combined by their weights, and two that disagree
(by more than two standard errors) are reported as such.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from skfsi.cache import entry, get_or_compute, numerics_tag, read_npz, store
from skfsi.contour import dense, measures, outline, surface_measures
from skfsi.levels.accuracy import FIT_TOL, strain_bound
from skfsi.levels.perturbation import coefficients
from skfsi.registry import Point, answer
from skfsi.results import Result, package_version
from skfsi.units import PhysicalProblem

__all__ = ["Estimate", "FitResult", "ale_table", "fit"]

OBSERVABLES = ("velocity", "relative_velocity", "front", "rear", "aspect", "deformation")

#: The second order serves as the forward model up to this leading-order strain, where its
#: estimated error in ``eps`` reaches :data:`skfsi.levels.accuracy.FIT_TOL` (2 %; measured
#: about 1 % against the ALE); the ALE beyond.
SECOND_STRAIN = strain_bound("second-order", FIT_TOL)

#: The ALE table's targets (the march stops where the continuation does).
TABLE_EPS = tuple(np.round(np.geomspace(0.005, 1.0, 40), 6))


@dataclass(frozen=True)
class Estimate:
    """``eps`` from one observable, the model that gave it and its standard error."""

    observable: str
    measured: float
    sigma: float
    eps: float
    eps_sigma: float
    model: str


@dataclass(frozen=True, eq=False)
class FitResult(Result):
    """``eps`` and the shear modulus with their standard errors, and the inputs.

    Attributes
    ----------
    eps, eps_sigma
        The fitted stiffness ratio and its standard error.
    shear_modulus_Pa, shear_modulus_sigma_Pa
        The shear modulus ``mu_s = mu_f U_c / (eps rho0)`` and its standard error.
    estimates
        One :class:`Estimate` per observable.
    consistent, message
        Whether the observables agree within two standard errors, and what disagrees.
    problem
        The experiment (its modulus unused).
    observations
        ``name: (value, sigma)`` as given, SI units.
    h
        The mesh (``None``: the levels' defaults).
    """

    eps: float
    eps_sigma: float
    shear_modulus_Pa: float
    shear_modulus_sigma_Pa: float
    estimates: list = field(default_factory=list)
    consistent: bool = True
    message: str = ""
    problem: PhysicalProblem | None = None
    observations: dict = field(default_factory=dict)
    h: float | None = None
    seconds: float = 0.0
    version: str = field(default_factory=package_version, kw_only=True)

    def report(self) -> str:
        """``eps`` from each observation and the modulus from all of them."""
        lines = [f"{e.observable}: eps = {e.eps:.5g} +- {e.eps_sigma:.2g} ({e.model})"
                 for e in self.estimates]
        return "\n".join(lines + [
            f"eps = {self.eps:.5g} +- {self.eps_sigma:.2g}: shear modulus "
            f"{self.shear_modulus_Pa:.5g} +- {self.shear_modulus_sigma_Pa:.2g} Pa"])


def _dimensionless(problem: PhysicalProblem, name: str, value: float) -> float:
    if name == "velocity":
        return value / problem.speed_scale
    if name == "relative_velocity":
        if not problem.poiseuille:
            raise ValueError("a velocity relative to the mean flow needs a flow")
        return 2 * value                    # U_mean = U_c / 2
    if name in ("front", "rear"):
        return value / problem.tube_radius
    return value


def _shape(m) -> dict:
    """The shape observables of a contour's measures (RT-DC's deformation: the hull's)."""
    return {"aspect": m.aspect, "deformation": m.deformation_cvx}


def _measures(alpha, theta, u_r, u_theta, V) -> dict:
    return {"velocity": V, "relative_velocity": V, "front": u_r[0], "rear": u_r[-1],
            **_shape(surface_measures(alpha, theta, u_r, u_theta))}


def _second_model(problem, h):
    c = coefficients(problem.alpha, h)
    f, p, a = problem.f, problem.poiseuille, problem.alpha
    u0, u1, V0, V2 = c.u0(f, p), c.u1(f, p), c.V0(f, p), c.V2(f, p)
    eps_max = SECOND_STRAIN * a / float(np.hypot(*u0).max())
    t, *d0 = dense(c.theta, *u0)            # the surface's samples, once: linear in u
    _, *d1 = dense(c.theta, *u1)
    d0, d1 = np.array(d0), np.array(d1)

    def g(eps, name):
        u = eps * u0 + eps**2 * u1
        if name in ("velocity", "relative_velocity", "front", "rear"):
            return {"front": u[0, 0], "rear": u[0, -1]}.get(name, V0 + eps**2 * V2)
        return _shape(measures(*outline(a, t, *(eps * d0 + eps**2 * d1))))[name]

    return g, eps_max


def _table_path(alpha: float, f: float, poiseuille: float, h: float, flow_index: float = 1.0):
    law = "" if flow_index == 1 else f"n{flow_index:.6g}_"
    return entry("ale-tables", f"a{alpha:.6g}_f{f:.6g}_p{poiseuille:g}_h{h:.6g}_{law}"
                               f"{numerics_tag('ale')}.npz")


#: The arrays of an ALE table.
TABLE_KEYS = ("eps", "V", "theta", "u_r", "u_theta", "V0", "asked", "ended")


def _read_table(path) -> dict:
    d = read_npz(path)
    return {k: d[k] for k in TABLE_KEYS}


def ale_table(alpha: float, f: float, poiseuille: float, h: float | None = None,
              eps_max: float | None = None, progress=None, flow_index: float = 1.0) -> dict:
    """ALE states over :data:`TABLE_EPS` at ``(alpha, f)``: ``eps``, ``V``, ``theta``,
    ``u_r``, ``u_theta``, ``asked`` (the last target marched to) and ``ended`` (the march
    stopped before it: the branch's end). ``eps_max``: march only through the first target
    at or beyond it (default: all of them). Cached (:func:`skfsi.cache.get_or_compute`,
    kind ``ale-tables``) by its parameters and the numerics tag of the ALE level; a cached
    table that reaches ``eps_max``, or ended, serves, otherwise it is marched again to the
    farther target (the path does not depend on the targets).

    Parameters
    ----------
    alpha, f, poiseuille
        The size and the drive.
    h
        The ALE mesh's element size (``None``: the level's default).
    eps_max
        March only as far as this (``None``: the whole of :data:`TABLE_EPS`).
    progress
        A callable given the march's lines, or ``None``.
    flow_index
        The carrier fluid's power-law index (1: Newtonian).
    """
    from skfsi.fsi.options import AleMesh
    from skfsi.rheology import PowerLaw

    hh = AleMesh.of(h).params(alpha).h
    targets = np.asarray(TABLE_EPS)
    if eps_max is not None and eps_max < targets[-1]:
        targets = targets[: int(np.searchsorted(targets, eps_max)) + 1]

    def march() -> dict:
        context = {"progress": progress}
        answer("ale", alpha, [Point(f, poiseuille, e) for e in targets], hh, context,
               None if flow_index == 1 else PowerLaw(flow_index))
        r = context["ale"]
        return {"eps": r.eps, "V": r.V, "theta": r.theta, "u_r": r.u_r, "u_theta": r.u_theta,
                "V0": np.array(r.V0), "asked": np.array(targets[-1]),
                "ended": np.array(not (len(r.eps) and np.isclose(r.eps[-1], targets[-1])))}

    return get_or_compute(_table_path(alpha, f, poiseuille, hh, flow_index), march, _read_table,
                          lambda path, table: store(path, table),
                          accept=lambda t: bool(t["asked"] >= targets[-1] or t["ended"]))


def _ale_model(problem, h, eps_max=None, progress=None):
    """``g(eps, name)`` from the ALE table (splines through its states), the table's last
    ``eps`` and whether the branch ends there (nothing beyond to march to)."""
    n = 1.0 if problem.law is None else problem.law.flow_index
    t = ale_table(problem.alpha, problem.f, problem.poiseuille, h, eps_max, progress, n)
    if len(t["eps"]) < 4:
        raise ValueError(f"the ALE table at alpha = {problem.alpha:.4g}, f = {problem.f:.4g} "
                         f"has {len(t['eps'])} states: too few to interpolate")
    rows = [_measures(problem.alpha, t["theta"], ur, ut, V)
            for ur, ut, V in zip(t["u_r"], t["u_theta"], t["V"], strict=True)]
    zero = _measures(problem.alpha, t["theta"], 0 * t["theta"], 0 * t["theta"],
                     float(t["V0"]))
    eps = np.r_[0.0, t["eps"]]
    splines = {k: CubicSpline(eps, [zero[k]] + [r[k] for r in rows]) for k in OBSERVABLES}
    ended = bool(t["ended"]) or float(t["asked"]) >= TABLE_EPS[-1]
    return (lambda e, name: float(splines[name](e))), float(t["eps"][-1]), ended


#: How far beyond the second order's guess of ``eps`` the ALE table is first marched.
MARCH_MARGIN = 1.5
#: How far past its own bound the second order is extrapolated for that guess.
GUESS_REACH = 8.0


#: Points of the scan in which :func:`_root` looks for the first sign change.
ROOT_SCAN = 200


def _root(g, name, target, eps_max):
    """The smallest ``eps`` in ``(0, eps_max]`` with ``g(eps) = target``, or ``None``: the
    first sign change of ``g - target`` on :data:`ROOT_SCAN` points, refined by Brent's
    method. An observable need not be monotone in ``eps`` (the aspect at ``alpha = 0.6``
    rises to 1.012 near ``eps = 0.3`` and falls again), so a bracket of the two ends
    alone can miss a root or straddle two."""
    e = np.geomspace(1e-8, eps_max, ROOT_SCAN)
    r = np.array([g(x, name) - target for x in e])
    change = np.flatnonzero(np.sign(r[:-1]) * np.sign(r[1:]) <= 0)
    if not change.size:
        return None
    i = change[0]
    return brentq(lambda x: g(x, name) - target, e[i], e[i + 1], xtol=1e-12, rtol=1e-12)


def fit(problem: PhysicalProblem, observations: dict, h: float | None = None,
        progress=None) -> FitResult:
    """``eps`` and the shear modulus from ``observations``.

    Beyond the second order's bound the ALE table is marched only as far as the
    observation needs: :data:`MARCH_MARGIN` times the ``eps`` the second order,
    extrapolated, gives (the whole table if that finds no root, or the first march does not
    bracket it).

    Parameters
    ----------
    problem
        The experiment (:func:`skfsi.physical`); its own modulus is not used.
    observations
        ``name: (value, sigma)`` in SI units, names from :data:`OBSERVABLES`.
    h
        Element size of the levels' meshes (``None``: each level's default).
    progress
        A callable taking the ALE march's lines (as :func:`skfsi.ale`), or ``None``."""
    t0 = time.perf_counter()
    if not observations:
        raise ValueError(f"give at least one observation: {', '.join(OBSERVABLES)}")
    second = _second_model(problem, h) if problem.law is None else None   # superposition
    ale_model = None                    # (g, last eps, ended), extended on demand
    estimates = []
    for name, (value, sigma) in observations.items():
        if name not in OBSERVABLES:
            raise ValueError(f"unknown observable {name!r}; choose from {OBSERVABLES}")
        if not (np.isfinite(value) and np.isfinite(sigma) and sigma > 0):
            raise ValueError(f"{name}: the value must be finite and its error positive")
        target = _dimensionless(problem, name, value)
        sig = abs(_dimensionless(problem, name, sigma))
        g, eps_max = second or (None, None)
        eps, model = (None if g is None else _root(g, name, target, eps_max)), "second-order"
        if eps is None:
            guess = None if g is None else _root(g, name, target, GUESS_REACH * eps_max)
            if ale_model is None:
                ale_model = _ale_model(problem, h, None if guess is None
                                       else MARCH_MARGIN * guess, progress)
            g, eps_max, ended = ale_model
            eps, model = _root(g, name, target, eps_max), "ale"
            if eps is None and not ended:
                ale_model = _ale_model(problem, h, None, progress)
                g, eps_max, ended = ale_model
                eps = _root(g, name, target, eps_max)
        if eps is None:
            raise ValueError(f"{name} = {value:g}: no eps up to {eps_max:.4g} (the ALE "
                             f"table's end at alpha = {problem.alpha:.4g}) reproduces it; "
                             f"not extrapolated")
        step = 1e-4 * max(eps, 1e-3)
        slope = (g(eps + step, name) - g(max(eps - step, 1e-9), name)) / (
            eps + step - max(eps - step, 1e-9))
        estimates.append(Estimate(name, value, sigma, eps,
                                  sig / abs(slope) if slope else np.inf, model))
    w = np.array([1 / e.eps_sigma**2 for e in estimates])
    eps = float(np.sum(w * [e.eps for e in estimates]) / w.sum())
    eps_sigma = float(1 / np.sqrt(w.sum()))
    consistent, message = True, ""
    for i, a in enumerate(estimates):
        for b in estimates[i + 1:]:
            if abs(a.eps - b.eps) > 2 * np.hypot(a.eps_sigma, b.eps_sigma):
                consistent = False
                message += (f"{a.observable} gives eps = {a.eps:.4g} +- {a.eps_sigma:.2g}, "
                            f"{b.observable} {b.eps:.4g} +- {b.eps_sigma:.2g}: they disagree; ")
    scale = problem.viscosity * problem.speed_scale / problem.tube_radius
    return FitResult(eps=eps, eps_sigma=eps_sigma, shear_modulus_Pa=scale / eps,
                     shear_modulus_sigma_Pa=scale * eps_sigma / eps**2,
                     estimates=estimates, consistent=consistent, message=message.strip("; "),
                     problem=problem, h=h, seconds=time.perf_counter() - t0,
                     observations={k: (float(v), float(e)) for k, (v, e) in observations.items()})
