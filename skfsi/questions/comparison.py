"""Every level on one question: the velocity and the shape at one ``(alpha, f, eps)``.

:func:`compare` answers the same question at each level of the hierarchy that applies —

* ``rigid``: the rigid sphere by finite elements, ``V = V0 = poiseuille V_hat + V_tilde``
  (no displacement);
* ``series``: the method of reflections (no finite elements): ``V0`` and the one-way shape
  ``eps u0`` (``V1 = 0`` by construction);
* ``one-way``: the leading-order solid by finite elements, ``V = V0 + eps V1`` (``V1`` solved
  with the flow, about 1e-7; without it ``V1 = 0`` by the fore-aft symmetry), shape
  ``eps u0``;
* ``second-order``: ``V = V0 + eps^2 V2``, shape ``eps u0 + eps^2 u1``
  (:func:`skfsi.levels.perturbation.coefficients`, cached);
* ``ale``: the nonlinear march to ``eps`` (:func:`skfsi.fsi.level.ale`), where the leading-order
  strain is within :data:`skfsi.questions.prediction.REACH_STRAIN`;

and reports per level ``V``, the radial displacement of the front (``theta = 0``) and the
rear (``theta = pi``) at that ``eps``, the wall time and an error estimate of ``V``
(relative): its difference from the most accurate level run — the ALE where its march
reached ``eps``, else the second order — and for that level its own: the ALE's change of
``V`` on a mesh 1.5 times coarser, the second order's next-term estimate
(:data:`skfsi.questions.prediction.NEXT_TERM`). Which level ``tol`` calls for is
:func:`skfsi.questions.prediction.choose`'s (the rule
:func:`skfsi.questions.prediction.predict` follows).
"""

from __future__ import annotations

import math
import multiprocessing
import os
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from skfsi.checks import check_alpha, check_finite
from skfsi.fsi.options import AleMesh
from skfsi.levels.oneway import check_eps
from skfsi.parallel import process_pool
from skfsi.questions.prediction import REACH_STRAIN, Choice, check_tol, choose
from skfsi.registry import Point, answer, applies
from skfsi.results import Result, package_version
from skfsi.rheology import law_of

__all__ = ["LEVELS", "CompareResult", "LevelAnswer", "compare"]

#: The levels, cheapest first.
LEVELS = ("rigid", "series", "one-way", "second-order", "ale")

#: The mesh of the ALE's own error estimate, relative to its mesh.
COARSER = 1.5



@dataclass(frozen=True)
class LevelAnswer:
    """One level's answer: ``V``, ``u_r`` at the front and the rear at the given ``eps``, the
    wall time (s), the relative error estimate of ``V`` (module doc) and a note (what the
    level leaves out, or why it has no answer)."""

    level: str
    V: float
    u_r_front: float
    u_r_rear: float
    seconds: float
    error_estimate: float = float("nan")
    note: str = ""


@dataclass(frozen=True, eq=False)
class CompareResult(Result):
    """:func:`compare`'s table: one :class:`LevelAnswer` per level run and the level the
    tolerance calls for.

    Attributes
    ----------
    alpha, f, poiseuille, eps
        The question: blockage, body force, drive scale (0: no flow) and stiffness ratio.
    tol
        The relative tolerance on ``V`` that picks ``chosen``.
    h
        The mesh asked for (``None``: each level's default).
    levels
        One :class:`LevelAnswer` per level run, cheapest first.
    chosen, reason
        The level the tolerance calls for (:func:`skfsi.predict`'s rule), and why.
    reference
        The level the others' errors are measured against (the most accurate run: the
        ALE when it reached ``eps``).
    warning
        Non-empty when the chosen level's ``V`` differs from the reference's by more than
        ``tol``.
    medium
        The fluid's power law (``flow_index``, ``delta``), or ``None``: Newtonian.
    """

    alpha: float
    f: float
    poiseuille: float
    eps: float
    tol: float
    h: float | None
    levels: tuple[LevelAnswer, ...]
    chosen: str
    reason: str
    reference: str                  #: the level the others' error estimates are against
    seconds: float
    #: set when the chosen level's difference from the reference exceeds ``tol`` (the rule
    #: chose on an estimate the reference contradicts)
    warning: str = ""
    medium: dict | None = None
    version: str = field(default_factory=package_version, kw_only=True)

    def level(self, name: str) -> LevelAnswer:
        """The answer of level ``name`` (``KeyError`` if it was not run)."""
        for row in self.levels:
            if row.level == name:
                return row
        raise KeyError(f"level {name!r} was not run (levels: {[r.level for r in self.levels]})")

    def summary(self) -> dict:
        """Plain data (the JSON of ``skfsi compare --json``): the inputs and ``levels``, a
        list of dicts with ``level``, ``V``, ``u_r_front``, ``u_r_rear``, ``seconds``,
        ``error_estimate`` and ``note``."""
        out = asdict(self)
        out["levels"] = [asdict(r) for r in self.levels]
        return out

    def report(self) -> str:
        """The answers as a text table, the chosen level marked ``*``."""
        lines = [f"alpha = {self.alpha:g}, f = {self.f:g}, poiseuille = {self.poiseuille:g}, "
                 f"eps = {self.eps:g}" + ("" if self.medium is None else
                                          f", power law n = {self.medium['flow_index']:g}"),
                 f"{'level':14s} {'V':>12s} {'u_r front':>11s} {'u_r rear':>11s} "
                 f"{'error est.':>10s} {'seconds':>8s}"]
        for r in self.levels:
            mark = "*" if r.level == self.chosen else " "
            lines.append(f"{mark}{r.level:13s} {r.V:12.8f} {r.u_r_front:11.3e} "
                         f"{r.u_r_rear:11.3e} {r.error_estimate:10.1e} {r.seconds:8.2f}"
                         + (f"  {r.note}" if r.note else ""))
        lines.append(f"* tol {self.tol:g}: {self.reason}")
        lines.append(f"error estimates: relative, against {self.reference}")
        return "\n".join(lines + ([f"warning: {self.warning}"] if self.warning else []))


def _row(state, seconds=None, error=float("nan")) -> LevelAnswer:
    return LevelAnswer(state.level, state.V, state.u_r_front, state.u_r_rear,
                       state.seconds if seconds is None else seconds, error, state.note)


def _two_marches(alpha, point, h, context, law=None):
    """The ALE's states at ``point`` on the mesh ``h`` and on the coarser ``COARSER h`` (its
    error estimate), the two marches side by side when there are two cores: the coarse one
    in a process of its own, silent, the other here with the progress (one after the other
    in a daemon process, which may not start one); in the fluid ``law``."""
    if (os.cpu_count() or 1) < 2 or multiprocessing.current_process().daemon:
        return tuple(answer("ale", alpha, [point], hh, context, law)[0]
                     for hh in (h, COARSER * h))
    with process_pool(1) as pool:
        coarse = pool.submit(answer, "ale", alpha, [point], COARSER * h, None, law)
        (state,) = answer("ale", alpha, [point], h, context, law)
        (other,) = coarse.result()
    return state, other


def _choice_in(rows, alpha: float, law) -> Choice:
    """:func:`choose` in a power law, where no second order estimates the error: the
    leading-order strain from the one-way shape, and the ALE (:func:`compare` then picks
    the cheapest level its answer finds within ``tol``)."""
    one = next(r for r in rows if r.level == "one-way")
    strain = float(np.hypot(one.u_r, one.u_theta).max()) / alpha
    return Choice("ale", math.nan, math.nan, strain,
                  f"power law n = {law.flow_index:g}: no second order to estimate the "
                  f"error, so the nonlinear ALE march, against which the cheaper levels' "
                  f"V are measured")


def compare(alpha: float, f: float = 0.0, poiseuille: float = 1.0, eps: float = 0.2,
            tol: float = 1e-3, h: float | None = None, progress=None,
            medium=None) -> CompareResult:
    """Every level's ``V`` and front and rear ``u_r`` at ``(alpha, f, eps)`` (module doc).

    Parameters
    ----------
    alpha, f, eps
        Particle radius over tube radius, body force, elasticity parameter.
    poiseuille
        Scale of the Poiseuille flow (1: the paper's drive; 0: the body force alone).
    tol
        Relative error allowed in ``V``: picks the level marked ``chosen``.
    h
        Element size of every finite-element level (default: each level's own).
    progress
        ``callable(str)`` told when each level is done (and the ALE's steps).
    medium
        The fluid (:func:`skfsi.rheology.law_of`; ``None``: Newtonian). In a power law the
        levels that apply to it run (the rigid sphere, the one-way level and the ALE; the
        series and the second order need a Newtonian fluid), and the ALE is chosen.
    """
    t0 = time.perf_counter()
    alpha = check_alpha(alpha)
    f = check_finite("f (body force)", f)
    p = check_finite("poiseuille (drive scale)", poiseuille)
    if p == 0 and f == 0:
        raise ValueError("nothing drives the particle: give a flow (poiseuille) or a body "
                         "force f")
    eps = check_eps(eps)
    if eps == 0:
        raise ValueError("eps must be positive (at eps = 0 every level is the rigid sphere)")
    tol = check_tol(tol)
    say = progress or (lambda _msg: None)
    rows = []

    def done(row):
        rows.append(row)
        say(f"{row.level}: V = {row.V:.8f} ({row.seconds:.1f} s)")

    law = law_of(medium)
    point, context = Point(f, p, eps), {"progress": progress}
    states = {}
    for name in ("rigid", "series", "one-way", "second-order"):
        if applies(name, law):
            (states[name],) = answer(name, alpha, [point], h, context, law)
            done(_row(states[name]))
    if law is None:
        choice = choose(context["second-order"], eps, f, p, tol)
        reference, ref_error = "second-order", choice.next_term
    else:
        choice = _choice_in(states.values(), alpha, law)
        reference, ref_error = "one-way", math.nan
    if choice.strain > REACH_STRAIN:
        nan = float("nan")
        rows.append(LevelAnswer("ale", nan, nan, nan, 0.0, note=(
            f"not marched: the leading-order strain {choice.strain:.2f} exceeds "
            f"{REACH_STRAIN:g}, past every march of the stability map")))
    else:
        h_ale = AleMesh.of(h).params(alpha).h
        t1 = time.perf_counter()
        state, coarse = _two_marches(alpha, point, h_ale, context, law)
        done(_row(state, time.perf_counter() - t1, abs(state.V - coarse.V) / abs(state.V)))
        if np.isfinite(state.V):
            reference = "ale"
    ref = next(r for r in rows if r.level == reference)
    scale = abs(ref.V) if ref.V else 1.0
    rows = [r if r.level == "ale" else
            LevelAnswer(**{**asdict(r), "error_estimate": (
                ref_error if r.level == reference else abs(r.V - ref.V) / scale)})
            for r in rows]
    chosen = choice.level
    if law is not None and reference == "ale":
        chosen = next(r.level for r in rows if r.level == "ale" or r.error_estimate <= tol)
        if chosen != "ale":
            choice = Choice(chosen, math.nan, math.nan, choice.strain,
                            f"power law n = {law.flow_index:g}: the cheapest level whose V is "
                            f"within tol {tol:g} of the ALE's")
    elif law is not None:
        chosen = "one-way"
        choice = Choice(chosen, math.nan, math.nan, choice.strain,
                        f"power law n = {law.flow_index:g}: the ALE did not answer, the one-way "
                        f"level is what there is (no error estimate)")
    err = next(r.error_estimate for r in rows if r.level == chosen)
    warning = (f"the {chosen} level's V differs from the {reference}'s by {err:.1e} (relative), "
               f"more than tol {tol:g}" if chosen != reference and err > tol else "")
    return CompareResult(alpha=alpha, f=f, poiseuille=p, eps=eps, tol=tol, warning=warning,
                         h=h, levels=tuple(rows), chosen=chosen,
                         reason=choice.reason, reference=reference,
                         seconds=time.perf_counter() - t0,
                         medium=None if law is None else asdict(law))

