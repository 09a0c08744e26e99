"""The ALE system as a problem of the continuation engine
(:class:`skfsi.continuation.Problem`): :class:`AleProblem`, at one body force ``f``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import Functional

from skfsi.continuation import ProblemBase, branch_tangent
from skfsi.fem.axisym import deformation, det2, radius

__all__ = ["AleProblem", "FoldReport"]


class AleProblem(ProblemBase):
    """The reduced ALE system (:class:`skfsi.fsi.system.AleSystem`) at body force ``f``, in
    the continuation engine's terms: its residual and exact Jacobian, ``dR/deps`` from three
    residuals, states admissible while no element of the moving mesh inverts, the first
    predictor the state with its displacement scaled in proportion to ``eps``.

    Parameters
    ----------
    system
        The :class:`skfsi.fsi.system.AleSystem`.
    f
        The body force.
    """

    def __init__(self, system, f: float):
        self.system, self.f = system, f

    def residual(self, y, eps):
        """The reduced residual ``R(y, eps)``."""
        return self.system.reduced_residual(y, eps, self.f)

    def jacobian(self, y, eps):
        """Its exact Jacobian ``dR/dy``."""
        return self.system.reduced_jacobian(y, eps)

    def eps_derivative(self, y, eps, R=None):
        """Exact ``dR/deps``: the residual is ``A + B / eps + eps C`` in ``eps`` (``B``: the
        elastic stress ``(F - F^-T)``, ``C``: the interface penalty), so with ``u = B / eps``
        and ``v = eps C`` from ``R`` at ``eps``, ``2 eps``, ``eps / 2``:
        ``R(eps) - R(2 eps) = u / 2 - v``, ``R(eps / 2) - R(eps) = u - v / 2``; then
        ``dR/deps = (v - u) / eps``. ``R``: ``R(y, eps)`` if the caller has it."""
        r1 = self.residual(y, eps) if R is None else R
        r2, r3 = (self.residual(y, e) for e in (2 * eps, eps / 2))
        v = (r3 - 3 * r1 + 2 * r2) / 1.5
        u = 2 * (r1 - r2) + 2 * v
        return (v - u) / eps

    def admissible(self, y) -> bool:
        """Whether the mesh map of ``y`` inverts no element anywhere
        (:meth:`skfsi.fsi.system.AleSystem.map_margin`; the quadrature points of
        :meth:`min_jacobian` alone miss an inversion at a vertex of a curved element)."""
        return self.system.map_margin(y) > 0

    def first_guess(self, y, eps_from, eps_to):
        """``y`` with its displacement scaled by ``eps_to / eps_from`` (the displacement is
        ``O(eps)``)."""
        return self.scaled_displacement(y, eps_to / eps_from)

    def describe(self, y) -> str:
        """The smallest ``J_a`` of the mesh map."""
        return f"min J_a = {self.min_jacobian(y):.3f}"

    def min_jacobian(self, y) -> float:
        """Smallest ``J_a = det(F2) (1 + d_r / R)`` at the quadrature points of all
        elements."""
        S = self.system
        d = S.split(S.full(y))[0]
        out = np.inf
        for b in (S.bdF, S.bdS):
            F2, Ftt = deformation(b.interpolate(d), b.global_coordinates()[1])
            out = min(out, float((det2(F2) * Ftt).min()))
        return out

    def scaled_displacement(self, y, factor):
        """``y`` with its displacement block multiplied by ``factor`` (the others
        unchanged)."""
        x = self.system.full(y)
        x[:self.system.n2] *= factor
        return self.reduce(x)

    def reduce(self, x):
        """Reduced vector of a full state (the inverse of ``T y + g`` on its range)."""
        T = self.system.T.tocsc()
        # every column of T has a unit entry in a row of its own: pick those rows
        rows = T.indices[T.indptr[:-1]]
        return (x - self.system.g)[rows]

    def volume(self, y) -> float:
        """Deformed solid volume ``2 pi int det F2 F_tt R dX`` (incompressibility check)."""
        S = self.system
        d = S.split(S.full(y))[0]

        @Functional
        def vol(w):
            F2, Ftt = deformation(w["d"], radius(w))
            return 2 * np.pi * det2(F2) * Ftt * radius(w)

        return float(vol.assemble(S.bdS, d=S.bdS.interpolate(d)))

    def fold_report(self, early: tuple, late: tuple, tangents=(None, None)) -> FoldReport:
        """Compare the branch tangents ``dy/deps`` at two converged states ``(eps, y)``
        (``tangents``, each computed here, a factorisation, where ``None``); a growth well
        above 1 with the change concentrated at a few interface nodes marks the fold at
        which the continuation stops (see docs/research.md, "What ends the branch?")."""
        S = self.system

        def pressures(t):
            _, _, pf, ps, _, _ = S.split(S.T @ t)
            return np.maximum(np.abs(pf), np.abs(ps))

        t0, t1 = (branch_tangent(self, y, e) if t is None else t
                  for (e, y), t in zip((early, late), tangents, strict=True))
        growth = float(pressures(t1).max() / pressures(t0).max())
        k = int(np.argmax(pressures(t1 - t0)))
        z, r = S.bpF.doflocs[:, k]
        return FoldReport(early[0], late[0], growth, float(z), float(r),
                          float(np.degrees(np.arctan2(r, z))))


@dataclass(frozen=True)
class FoldReport:
    """Where the branch turns: growth of the largest pressure entry of ``dy/deps`` between
    two converged states and the place (pressure node, polar angle ``theta`` from the
    front) of its largest change."""

    eps_from: float
    eps_to: float
    growth: float
    z: float
    r: float
    theta_deg: float

    def __str__(self) -> str:
        return (f"the branch turns: max |dp/deps| grows {self.growth:.1f}-fold from eps = "
                f"{self.eps_from:.4g} to {self.eps_to:.4g}, its largest change in the "
                f"pressures at (z, r) = ({self.z:.3f}, {self.r:.3f}), theta = "
                f"{self.theta_deg:.0f} deg")
