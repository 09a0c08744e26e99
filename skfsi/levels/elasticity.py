"""Leading-order solid problem: linear elasticity of the particle, incompressible or not.

Weak form on the solid half-disc (Taylor-Hood P2-P1, weight ``r``, shear modulus 1): find
``(u, p, lam)`` with ``u_r = 0`` on the axis such that for all ``(w, q, mu)``

::

    int 2 e(u) : e(w) r dA - int p div w r dA + lam int w_z r dA = <b, w>,
    - int q div u r dA - (1 / lambda) int p q r dA = 0,
    mu int u_z r dA = 0,

with the Lame constant ``lambda = 2 nu / (1 - 2 nu)`` of the Poisson ratio ``nu`` (in
shear moduli; ``p = -lambda div u``, ``sigma = -p I + 2 e(u)``); ``nu = 1/2`` drops the
``1 / lambda`` term (incompressible, the paper's model).

where ``<b, w>`` is the load: the consistent nodal load of the fluid on the interface plus
the body force ``int f w_z r dA``. The multiplier ``lam`` pins the rigid axial translation
(zero mean axial displacement); it is the axial force density that the loads fail to
balance, zero when the particle is force-free, and is returned as the imbalance.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from skfem import LinearForm, asm

from skfsi.fem import forms
from skfsi.fem.axisym import radius, spherical_stress
from skfsi.fem.spaces import MixedSpaces
from skfsi.linalg import factorize
from skfsi.mesh.tube import AXIS_SOLID

__all__ = ["SolidOperator", "StressField", "axial_unit", "check_poisson", "solid_operator",
           "stress"]


@LinearForm
def axial_unit(w, wf):
    """``int w_z r dA``: the body force of unit density, and the mean-displacement row."""
    return w[0] * radius(wf)


@dataclass(frozen=True, eq=False)
class SolidOperator:
    """Assembled saddle-point system of the solid, factorised once on first use."""

    spaces: MixedSpaces
    matrix: sp.csr_matrix
    body: np.ndarray
    solver: str = "superlu"
    nu: float = 0.5                  #: Poisson ratio (1/2: incompressible)
    _lu: dict = field(default_factory=dict, repr=False)

    def solve(self, loads: list[np.ndarray]) -> list[tuple[np.ndarray, float]]:
        """Solve for each load vector: length ``spaces.nu`` (the momentum right-hand side)
        or ``spaces.N`` (momentum and mass rows: ``-int q div u r`` prescribed).

        Returns ``(x, lam)`` per load: the stacked ``(u, p)`` and the imbalance multiplier.
        """
        sp_ = self.spaces
        if "free" not in self._lu:
            fixed = sp_.velocity_dofs(AXIS_SOLID, "r")
            free = np.setdiff1d(sp_.active, fixed)
            n = len(free)
            A = sp.bmat([[self.matrix[free][:, free], self.body[free][:, None]],
                         [self.body[free][None, :], None]], format="csc")
            self._lu.update(free=free, n=n, solve=factorize(A, self.solver))
        free, n = self._lu["free"], self._lu["n"]
        B = np.zeros((n + 1, len(loads)))
        for k, load in enumerate(loads):
            full = np.zeros(sp_.N)
            full[: len(load)] = load
            B[:n, k] = full[free]
        Y = self._lu["solve"](B).reshape(n + 1, -1)
        out = []
        for k in range(len(loads)):
            x = np.zeros(sp_.N)
            x[free] = Y[:n, k]
            out.append((x, float(Y[n, k])))
        return out


def check_poisson(nu: float) -> float:
    """The Poisson ratio, or ``ValueError`` unless ``0 < nu <= 1/2``."""
    try:
        x = float(nu)
    except (TypeError, ValueError):
        raise ValueError(f"nu (Poisson ratio) must be a number, got {nu!r}") from None
    if not 0.0 < x <= 0.5:
        raise ValueError(f"nu (Poisson ratio) must lie in (0, 1/2], got {nu!r}")
    return x


def solid_operator(spaces: MixedSpaces, solver: str = "superlu",
                   nu: float = 0.5) -> SolidOperator:
    """Assemble the linear-elastic system (module doc) on the solid spaces."""
    nu = check_poisson(nu)
    A = asm(forms.viscous, spaces.u)
    B = asm(forms.divergence, spaces.u, spaces.p)
    C = None if nu == 0.5 else -(1 - 2 * nu) / (2 * nu) * asm(forms.scalar_mass, spaces.p)
    body = np.concatenate([asm(axial_unit, spaces.u), np.zeros(spaces.p.N)])
    return SolidOperator(spaces, sp.bmat([[A, B.T], [B, C]], format="csr"), body, solver, nu)


@dataclass(frozen=True)
class StressField:
    """Solid stress at the quadrature points of the solid elements.

    Attributes
    ----------
    z, r
        Coordinates of the points (shape ``(nelems, nqp)``).
    sigma_rr, sigma_rtheta, sigma_thetatheta, sigma_phiphi
        Spherical components about the particle centre (``phi`` is the azimuth).
    """

    z: np.ndarray
    r: np.ndarray
    sigma_rr: np.ndarray
    sigma_rtheta: np.ndarray
    sigma_thetatheta: np.ndarray
    sigma_phiphi: np.ndarray

    def extremes(self, component: str = "sigma_rtheta") -> dict:
        """Minimum and maximum of a component with the ``(z, r)`` where they occur."""
        s = getattr(self, component)
        i, j = np.argmin(s), np.argmax(s)
        return {"min": float(s.flat[i]), "min_at": (float(self.z.flat[i]), float(self.r.flat[i])),
                "max": float(s.flat[j]), "max_at": (float(self.z.flat[j]), float(self.r.flat[j]))}


def stress(spaces: MixedSpaces, x: np.ndarray) -> StressField:
    """``sigma = -p I + grad u + grad u^T`` in spherical components at quadrature points."""
    u, p = spaces.split(x)
    uf = spaces.u.interpolate(u)
    pf = spaces.p.interpolate(p)
    z, r = spaces.u.global_coordinates()
    g = uf.grad
    szz = -pf + 2 * g[0][0]
    srr = -pf + 2 * g[1][1]
    szr = g[0][1] + g[1][0]
    spp = -pf + 2 * uf[1] / r
    s_rr, s_rt, s_tt = spherical_stress(szz, szr, srr, z, r)
    return StressField(np.asarray(z), np.asarray(r), np.asarray(s_rr), np.asarray(s_rt),
                       np.asarray(s_tt), np.asarray(spp))
