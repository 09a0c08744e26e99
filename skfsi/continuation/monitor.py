"""A scalar followed along a march, and where it first reaches given levels.

The ALE march follows the surface's largest stretch ratio and locates where it reaches the
crease and wrinkle onsets (:mod:`skfsi.fsi.onsets`); the engine sees only a function of
the state and its levels (:class:`Monitor`).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field

from skfsi.continuation.records import StopKind

__all__ = ["LEVEL_SOLVES", "LEVEL_TOL", "MONITOR_SOLVES", "MONITOR_STEP", "Monitor", "Watch",
           "sampled"]

#: Relative accuracy in the monitored value at which a level's crossing is taken as found,
#: and the largest number of solves spent locating it.
LEVEL_TOL, LEVEL_SOLVES = 1e-6, 8

#: Largest change of the monitor between the path states compared when a level is within
#: reach of a step (within the step's change of the monitor plus this of its ends), and the
#: most side solves a step may take to get there. A monitor that rises, falls back and rises
#: again within one step (the ALE's stretch ratio next to the branch's end does) is seen only
#: by sampling the step; compared at the steps' ends alone, its first crossing would move
#: with the steps.
MONITOR_STEP, MONITOR_SOLVES = 0.05, 20


@dataclass(frozen=True)
class Monitor:
    """A scalar of the state evaluated at every path state of the primary branch (up to
    the first fold), and the levels whose first upward crossing the march locates.

    Attributes
    ----------
    function
        ``y -> float``.
    levels
        ``{name: level}``.
    until
        Names of ``levels`` whose first crossing ends the march, after the path step that
        crossed it and the targets that step passed (``kind = 'level'``): a question that
        needs nothing beyond it does not pay for the rest of the branch. Every state up to
        there is the one the whole march has (its path does not depend on where it ends).
    """

    function: Callable
    levels: dict = field(default_factory=dict)
    until: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "until", tuple(self.until))
        unknown = [name for name in self.until if name not in self.levels]
        if unknown:
            raise ValueError(f"Monitor.until names levels it does not have: {unknown} "
                             f"(levels: {tuple(self.levels)})")


def _locate_level(solve_at, a, b, ga, gb, level, monitor):
    """Where ``monitor`` reaches ``level`` between the path parameters ``a`` (value ``ga <
    level``) and ``b`` (``gb >= level``): regula falsi (Illinois) on ``g(x) - level`` with
    ``solve_at(x) -> (eps, y)`` (the state on the path at parameter ``x``, ``None`` if its
    solve fails), to :data:`LEVEL_TOL`. Returns the crossing's ``eps``, or ``None`` if a
    solve failed or the solves ran out."""
    side = 0
    for _ in range(LEVEL_SOLVES):
        x = (a * (gb - level) - b * (ga - level)) / (gb - ga)
        state = solve_at(x)
        if state is None:
            return None
        e, y = state
        g = monitor(y)
        if abs(g - level) <= LEVEL_TOL * abs(level):
            return e
        if g < level:
            a, ga = x, g
            gb = (gb - level) / 2 + level if side < 0 else gb
            side = -1
        else:
            b, gb = x, g
            ga = (ga - level) / 2 + level if side > 0 else ga
            side = 1
    return None


class Watch:
    """The monitor of one march: its value at each path state (``out.monitored``) and the
    first crossing of each level (``out.crossings``)."""

    def __init__(self, monitor: Monitor | None, out, eps, y):
        self.monitor = None if monitor is None else monitor.function
        self.levels, self.out = dict(monitor.levels if monitor else {}), out
        self.until = monitor.until if monitor else ()
        if self.monitor is not None:
            self.last = float(self.monitor(y))
            out.monitored.append((float(eps), self.last))

    def stop(self) -> bool:
        """Whether the march ends here: a level of :attr:`Monitor.until` has been crossed;
        if so its record says why."""
        name = next((name for name in self.until if name in self.out.crossings), None)
        if name is not None:
            self.out.stop_reason = (f"the monitor reached its {name} level at eps = "
                                    f"{self.out.crossings[name]:.6g}, where the march was "
                                    f"asked to end")
            self.out.kind = StopKind.LEVEL
        return name is not None

    def step(self, eps_from, eps_to, y, solve_at, params=None):
        """A path step from ``eps_from`` to the converged ``(eps_to, y)``; ``solve_at(x)``
        gives the state at the path parameter ``x`` (``params = (x_from, x_to)``; default:
        ``eps`` itself)."""
        if self.monitor is None:
            return
        g = float(self.monitor(y))
        a, b = params or (eps_from, eps_to)
        open_levels = [lv for name, lv in self.levels.items() if name not in self.out.crossings]
        reach = abs(g - self.last) + MONITOR_STEP
        near = [lv for lv in open_levels
                if min(self.last, g) - reach < lv <= max(self.last, g) + reach]
        ends = [(a, eps_from, self.last), (b, eps_to, g)]
        points = sampled(solve_at, self.monitor, *ends, near) if near else ends
        for name, level in self.levels.items():
            if name in self.out.crossings:
                continue
            for (x0, e0, g0), (x1, e1, g1) in itertools.pairwise(points):
                if g0 < level <= g1:
                    e = _locate_level(solve_at, x0, x1, g0, g1, level, self.monitor)
                    if e is None:  # a side solve failed: linear in g between the two states
                        e = e0 + (e1 - e0) * (level - g0) / (g1 - g0)
                    self.out.crossings[name] = float(e)
                    break
        self.last = g
        self.out.monitored += [(float(e), gp) for _, e, gp in points[1:]]


def sampled(solve_at, monitor, start, end, levels):
    """The path between ``start`` and ``end`` (each ``(x, eps, monitor)``, ``x`` the path
    parameter) sampled at side solves, in path order: an interval is halved until the
    monitor changes by at most :data:`MONITOR_STEP` across it, its parent's midpoint was
    within :data:`MONITOR_STEP` of the mean of the parent's ends (a crest inside a step
    whose ends are close is seen), and the parabola through the parent's ends and midpoint
    (:func:`_peaks`) stays below every level not yet crossed that the interval's ends are
    below (a crest that reaches a level between two samples is not missed); until an
    interval crosses each of ``levels`` upwards or :data:`MONITOR_SOLVES` solves are spent
    (an interval whose midpoint's solve fails is kept whole). Returns the points in path
    order."""
    points, smooth, peak, solves, k, found = [start, end], [False], [None], 0, 0, set()
    while k < len(points) - 1 and solves < MONITOR_SOLVES and len(found) < len(levels):
        (x0, _, g0), (x1, _, g1) = points[k], points[k + 1]
        crest = peak[k] is not None and any(max(g0, g1) < lv <= peak[k] for lv in levels
                                            if lv not in found)
        if crest or not (smooth[k] and abs(g1 - g0) <= MONITOR_STEP):
            solves += 1
            state = solve_at((x0 + x1) / 2)
            if state is not None:
                gm = float(monitor(state[1]))
                points.insert(k + 1, ((x0 + x1) / 2, state[0], gm))
                smooth[k:k + 1] = [abs(gm - (g0 + g1) / 2) <= MONITOR_STEP] * 2
                peak[k:k + 1] = _peaks(g0, gm, g1)
                continue
        found.update(lv for lv in levels if g0 < lv <= g1)
        k += 1
    return points


def _peaks(g0, gm, g1) -> list:
    """The largest values on ``[-1, 0]`` and ``[0, 1]`` of the parabola through ``(-1, g0)``,
    ``(0, gm)``, ``(1, g1)``: the crest a halved interval may hide."""
    b, c = (g1 - g0) / 2, (g0 + g1) / 2 - gm
    out = []
    for lo, hi in ((-1.0, 0.0), (0.0, 1.0)):
        values = [gm + b * t + c * t * t for t in (lo, hi)]
        if c < 0 and lo < (top := -b / (2 * c)) < hi:
            values.append(gm + b * top + c * top * top)
        out.append(max(values))
    return out
