"""The level registry: every level of the model, registered once, with what it accepts and
an adapter to one common state.

A level answers at one size ``alpha`` and a list of points ``(f, poiseuille, eps)`` (the
drive and the stiffness ratio) with one :class:`LevelState` per point: the velocity ``V``,
the radial displacement of the front and the rear, the surface displacement at that
``eps`` (where the level has a shape), the seconds it took, its stop (``'ok'``, ``'not
reached'`` by a march) and the level's own outputs by their JSON names (``values``: the
rows of a sweep). The questions asked of the levels -- :func:`skfsi.compare`,
:func:`skfsi.predict`, :func:`skfsi.sweep`, the look-up tables of :mod:`skfsi.cytometry`
-- dispatch through :func:`answer`, so that a new level is added here, in one place.

The rigid, one-way and second-order levels serve every point at one ``alpha`` with one
solve (their problems are linear in the drive: superposition); the ALE level marches once
per drive ``(f, poiseuille)``, to all its ``eps`` (the path does not depend on the targets);
``'ale-to-crease'`` is that march ended at the surface's crease onset, for the questions that
need nothing past it (the look-up tables).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

__all__ = ["LEVELS", "Level", "LevelState", "Point", "answer", "applies", "get",
           "onset_warning", "register"]


@dataclass(frozen=True)
class Point:
    """One question at a level's size: the drive and the stiffness ratio.

    Attributes
    ----------
    f
        The body force.
    poiseuille
        The Poiseuille drive's amplitude (1: the flow; 0: the body force alone).
    eps
        The stiffness ratio at which ``V`` and the shape are wanted.
    """

    f: float = 0.0
    poiseuille: float = 1.0
    eps: float = 0.1


@dataclass(frozen=True)
class LevelState:
    """A level's answer at one :class:`Point`.

    Attributes
    ----------
    level
        The level's name.
    V
        The particle's velocity.
    u_r_front, u_r_rear
        The radial displacement of the front (``theta = 0``) and the rear (``theta = pi``)
        at the point's ``eps`` (0 for the rigid sphere).
    theta, u_r, u_theta
        The surface nodes and the displacement there at the point's ``eps`` (``None``: the
        level has no surface field).
    seconds
        The wall time of the point (its share of a solve that served several).
    stop, reason
        ``'ok'``, or ``'not reached'`` (a march stopped before the point's ``eps``), and
        why in words.
    note
        What the level leaves out, or a warning on the state (past a surface onset).
    values
        The level's own outputs by their JSON names (a sweep's row).
    """

    level: str
    V: float
    u_r_front: float
    u_r_rear: float
    seconds: float
    theta: np.ndarray | None = None
    u_r: np.ndarray | None = None
    u_theta: np.ndarray | None = None
    stop: str = "ok"
    reason: str = ""
    note: str = ""
    values: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Level:
    """A level of the model as the questions see it.

    Attributes
    ----------
    name
        Its name in the vocabulary (``'rigid'``, ``'series'``, ``'one-way'``,
        ``'second-order'``, ``'ale'``, ``'ale-to-crease'``).
    summary
        What it is, in a line.
    shape
        Whether it gives the particle's shape.
    per_drive
        Whether one solve serves one drive ``(f, poiseuille)`` only (the nonlinear march)
        rather than every point at a size.
    numerics
        The level of :data:`skfsi.cache.NUMERICS` its numbers are cached under.
    solve
        ``(alpha, points, h, context) -> list[LevelState]``; ``context`` is a dict the
        levels of one question share (the one-way level reuses the rigid level's solve;
        ``context['medium']`` the fluid's power law, when it is not Newtonian).
    media
        Whether it solves in a power-law fluid (the series and the second order rest on
        superposition: a Newtonian fluid only).
    """

    name: str
    summary: str
    shape: bool
    per_drive: bool
    numerics: str
    solve: Callable
    media: bool = False


#: The registered levels, cheapest first.
LEVELS: dict[str, Level] = {}


def register(level: Level) -> Level:
    """Add ``level`` to :data:`LEVELS` (a name registered twice is an error).

    Parameters
    ----------
    level
        The :class:`Level`.
    """
    if level.name in LEVELS:
        raise ValueError(f"the level {level.name!r} is registered already")
    LEVELS[level.name] = level
    return level


def get(name: str) -> Level:
    """The level ``name``, or a one-line ``ValueError`` naming the levels there are.

    Parameters
    ----------
    name
        A level's name.
    """
    if name not in LEVELS:
        raise ValueError(f"level must be one of {tuple(LEVELS)}, got {name!r}")
    return LEVELS[name]


def answer(name: str, alpha: float, points, h: float | None = None,
           context: dict | None = None, medium=None) -> list[LevelState]:
    """The level ``name``'s :class:`LevelState` at each of ``points`` (all at ``alpha``), in
    the fluid ``medium``.

    Parameters
    ----------
    name
        The level (:data:`LEVELS`).
    alpha
        The size.
    points
        :class:`Point` per question (for a level with ``per_drive``, of one drive).
    h
        The mesh (``None``: the level's default).
    context
        Solves the levels of one question share (``None``: none).
    medium
        The fluid (:func:`skfsi.rheology.law_of`; ``None``: Newtonian). A level that needs
        a Newtonian fluid (not :attr:`Level.media`) refuses another in one line.
    """
    from skfsi.rheology import law_of

    points = [p if isinstance(p, Point) else Point(**p) for p in points]
    level, law = get(name), law_of(medium)
    context = {} if context is None else context
    if law is not None:
        if not level.media:
            raise ValueError(f"the {name} level needs a Newtonian fluid (flow index 1): it "
                             f"rests on superposition, got flow index {law.flow_index:g}")
        context["medium"] = law
    return level.solve(alpha, points, h, context)


def applies(name: str, medium=None) -> bool:
    """Whether the level ``name`` solves in ``medium`` (:attr:`Level.media`).

    Parameters
    ----------
    name
        A level's name.
    medium
        The fluid (``None``: Newtonian).
    """
    from skfsi.rheology import law_of

    return law_of(medium) is None or get(name).media


def _share(t0: float, points) -> float:
    return (time.perf_counter() - t0) / len(points)


def _rigid(alpha, points, h, context):
    from skfsi.levels.rigid import rigid_sphere
    from skfsi.results import velocity_from_factors

    t0 = time.perf_counter()
    if "medium" in context:
        return _rigid_in(alpha, points, h, context["medium"])
    r = context["rigid"] = rigid_sphere(alpha, h=h)
    share = _share(t0, points)
    out = []
    for p in points:
        V_hat, V_tilde = velocity_from_factors(r.D, r.K, alpha, p.f)
        V0 = p.poiseuille * V_hat + V_tilde
        out.append(LevelState("rigid", V0, 0.0, 0.0, share, values={
            "D": r.D, "K": r.K, "V_hat": V_hat, "V_tilde": V_tilde, "V0": V0, "V": V0,
            "ndofs": r.ndofs}))
    return out


def _rigid_in(alpha, points, h, law):
    """The rigid level in a power law: a free-particle solve per drive (nothing superposes)."""
    from skfsi.levels.rigid import flow_speed

    out = []
    for p in points:
        t0 = time.perf_counter()
        V0 = flow_speed(alpha, law, p.f, p.poiseuille, h)
        out.append(LevelState("rigid", V0, 0.0, 0.0, time.perf_counter() - t0,
                              note=f"power law n = {law.flow_index:g}",
                              values={"V0": V0, "V": V0}))
    return out


def _series(alpha, points, h, context):
    from skfsi.levels.series import direct, series_solid
    from skfsi.results import velocity_from_factors

    t0 = time.perf_counter()
    fluid = direct(alpha)
    solid = series_solid(fluid)
    (fP, rP), (fPB, rPB) = solid.front_rear(0.0), solid.front_rear(1.0)
    share = _share(t0, points)
    out = []
    for p in points:
        V_hat, V_tilde = velocity_from_factors(fluid.D, fluid.K, alpha, p.f)
        V = p.poiseuille * V_hat + V_tilde
        front = p.eps * (p.poiseuille * fP + p.f * (fPB - fP))
        rear = p.eps * (p.poiseuille * rP + p.f * (rPB - rP))
        out.append(LevelState("series", V, front, rear, share, note="V1 = 0 by construction",
                              values={"D": fluid.D, "K": fluid.K, "V_hat": V_hat,
                                      "V_tilde": V_tilde, "V0": V, "V": V,
                                      "u_r_front": front, "u_r_rear": rear}))
    return out


def _one_way(alpha, points, h, context):
    from skfsi.levels.oneway import leading_order, one_way
    from skfsi.results import velocity_from_factors

    t0 = time.perf_counter()
    if "medium" in context:
        return _one_way_in(alpha, points, h, context["medium"])
    rigid = context.get("rigid")
    lo = leading_order(alpha, h=h) if rigid is None else leading_order(alpha, rigid=rigid)
    share = _share(t0, points)
    out = []
    for p in points:
        t1 = time.perf_counter()
        if p.poiseuille == 1.0:
            r = one_way(alpha, p.f, p.eps, lo=lo)
            s = r.summary()
            V = s["V0"] + p.eps * s["V1"]
            out.append(LevelState("one-way", V, r.u_r_front, r.u_r_rear,
                                  share + time.perf_counter() - t1, r.theta, p.eps * r.u0_r,
                                  p.eps * r.u0_theta,
                                  values={**s, **(s.pop("shape") or {}), "V": V}))
            continue
        u0 = lo.surface(p.f, p.poiseuille)
        V_hat, V_tilde = velocity_from_factors(lo.rigid.D, lo.rigid.K, alpha, p.f)
        V = p.poiseuille * V_hat + V_tilde
        ur, ut = p.eps * u0.u_r, p.eps * u0.u_theta
        out.append(LevelState("one-way", V, ur[0], ur[-1], share + time.perf_counter() - t1,
                              u0.theta, ur, ut,
                              note="V1 = 0 by symmetry (solved only with the flow)",
                              values={"V0": V, "V1": 0.0, "V": V, "u0_r_front": u0.u_r[0],
                                      "u0_r_rear": u0.u_r[-1], "u_r_front": ur[0],
                                      "u_r_rear": ur[-1], **_measures(alpha, u0.theta, ur, ut)}))
    return out


def _one_way_in(alpha, points, h, law):
    """The one-way level in a power law: a leading order per drive (nothing superposes)."""
    from skfsi.levels.shear_thinning import power_law_leading_order
    from skfsi.mesh.params import FAR_RESOLVED, MeshParams
    from skfsi.mesh.tube import build_mesh

    tube = build_mesh(MeshParams(alpha, **({} if h is None else {"h": h}), far=FAR_RESOLVED))
    out, orders = [], {}
    for p in points:
        t0 = time.perf_counter()
        drive = (p.f, p.poiseuille)
        if drive not in orders:
            orders[drive] = power_law_leading_order(tube, p.f, law, poiseuille=p.poiseuille,
                                                    critical=False)
        lo = orders[drive]
        V = lo["V0"] + p.eps * lo["V1"]
        ur, ut = p.eps * lo["u0_r"], p.eps * lo["u0_theta"]
        out.append(LevelState("one-way", V, ur[0], ur[-1], time.perf_counter() - t0,
                              lo["theta"], ur, ut, note=f"power law n = {law.flow_index:g}",
                              values={"V0": lo["V0"], "V1": lo["V1"], "V": V,
                                      "u0_r_front": lo["u0_r_front"],
                                      "u0_r_rear": lo["u0_r_rear"], "u_r_front": ur[0],
                                      "u_r_rear": ur[-1],
                                      **_measures(alpha, lo["theta"], ur, ut)}))
    return out


def _measures(alpha, theta, u_r, u_theta) -> dict:
    """The contour's measures of ``X + u``, NaN where a perturbative shape, far beyond its
    range, intersects itself."""
    from skfsi.contour import ContourMeasures, surface_measures

    try:
        return surface_measures(alpha, theta, u_r, u_theta).as_dict()
    except ValueError:
        return dict.fromkeys(ContourMeasures.__dataclass_fields__, math.nan)


def _second_order(alpha, points, h, context):
    from skfsi.levels.perturbation import coefficients

    t0 = time.perf_counter()
    c = context["second-order"] = coefficients(alpha, h)
    share = _share(t0, points)
    out = []
    for p in points:
        f, q, e = p.f, p.poiseuille, p.eps
        u0, u1 = c.u0(f, q), c.u1(f, q)
        V0, V2 = c.V0(f, q), c.V2(f, q)
        u = e * u0 + e**2 * u1
        out.append(LevelState("second-order", V0 + e**2 * V2, u[0, 0], u[0, -1], share,
                              c.theta, u[0], u[1], values={
            "V0": V0, "V2": V2, "V": V0 + e**2 * V2, "V_predicted": V0 + e**2 * V2,
            "u0_r_front": u0[0, 0], "u0_r_rear": u0[0, -1],
            "u1_r_front": u1[0, 0], "u1_r_rear": u1[0, -1],
            "u_r_front": u[0, 0], "u_r_rear": u[0, -1],
            "strain": e * float(np.hypot(*u0).max()) / alpha,
            **_measures(alpha, c.theta, *u)}))
    return out


def onset_warning(r, eps: float) -> str:
    """The warning on an ALE state at ``eps`` of the march ``r``: past the surface's crease
    or wrinkle onset (empty if neither).

    Parameters
    ----------
    r
        An :class:`skfsi.AleResult`.
    eps
        The state's ``eps``.
    """
    past = [(name, e) for name, e in (("wrinkle", r.eps_wrinkle), ("crease", r.eps_crease))
            if e <= eps]
    if not past:
        return ""
    name, e = past[0]
    return (f"eps = {eps:.4g} is past the {name} onset of the surface (l3/l1 reaches "
            f"{'3.4' if name == 'wrinkle' else '2.4'} at eps = {e:.4g}): the smooth state is "
            + ("unstable to short waves" if name == "wrinkle" else
               "metastable, a crease may form"))


def _ale(alpha, points, h, context, until=None):
    from skfsi.fsi.level import ale
    from skfsi.fsi.options import AleMarch, AleMesh

    drives = {(p.f, p.poiseuille) for p in points}
    if len(drives) != 1:
        raise ValueError("the ALE level marches one drive (f, poiseuille) at a time")
    ((f, q),) = drives
    targets = sorted({p.eps for p in points})
    r = context["ale"] = ale(alpha, f, eps=targets, poiseuille=q, mesh=AleMesh.of(h),
                             march=AleMarch(until=until), progress=context.get("progress"),
                             medium=context.get("medium"))
    states = {e: i for i, e in enumerate(r.eps)}
    shapes = r.measures()
    march = {"V0": r.V0, "eps_max_reached": r.eps_max_reached, "stop_kind": r.stop_kind,
             "eps_crease": r.eps_crease, "eps_wrinkle": r.eps_wrinkle}
    share = r.seconds / len(points)
    name = "ale" if until is None else f"ale-to-{until}"

    def beyond(eps):
        if r.stop_kind == "level":
            return (f"eps = {eps:.4g} is past the {until} onset (eps = "
                    f"{getattr(r, 'eps_' + until):.4g}), where this level's march ends")
        return (f"eps = {eps:.4g} is beyond what the ALE continuation reaches here "
                f"({r.eps_max_reached:.4g}, {r.stop_kind}; see skfsi stability-map): no "
                f"level answers this request")

    out = []
    for p in points:
        i = next((j for e, j in states.items() if math.isclose(e, p.eps)), None)
        if i is None:
            nan = math.nan
            out.append(LevelState(name, nan, nan, nan, share, stop="not reached",
                                  reason=r.stop_reason, note=beyond(p.eps),
                                  values={**march, "V": nan, "u_r_front": nan, "u_r_rear": nan}))
            continue
        front, rear = float(r.u_r[i][0]), float(r.u_r[i][-1])
        out.append(LevelState(name, float(r.V[i]), front, rear, share, r.theta, r.u_r[i],
                              r.u_theta[i], note=onset_warning(r, p.eps),
                              values={**march, "V": float(r.V[i]), "u_r_front": front,
                                      "u_r_rear": rear, **shapes[i].as_dict()}))
    return out


register(Level("rigid", "the rigid sphere by finite elements: V0 = poiseuille V_hat + V_tilde",
               shape=False, per_drive=False, numerics="rigid", solve=_rigid, media=True))
register(Level("series", "the method of reflections: V0 and the one-way shape eps u0",
               shape=True, per_drive=False, numerics="rigid", solve=_series))
register(Level("one-way", "the leading-order solid by finite elements: V0 + eps V1, eps u0",
               shape=True, per_drive=False, numerics="one-way", solve=_one_way, media=True))
register(Level("second-order", "V0 + eps^2 V2, the shape eps u0 + eps^2 u1",
               shape=True, per_drive=False, numerics="second-order", solve=_second_order))
register(Level("ale", "the nonlinear ALE march to eps", shape=True, per_drive=True,
               numerics="ale", solve=_ale, media=True))
register(Level("ale-to-crease", "the ALE march to eps, ended at the surface's crease onset "
               "(past it the smooth state is not what a particle shows): the look-up tables'",
               shape=True, per_drive=True, numerics="ale", media=True,
               solve=lambda alpha, points, h, context: _ale(alpha, points, h, context,
                                                            until="crease")))
