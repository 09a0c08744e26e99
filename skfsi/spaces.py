"""Finite-element spaces on the tube mesh.

Taylor-Hood P2-P1 for the fluid on the fluid subdomain; the bases are built on the whole
mesh and restricted to the fluid elements, so a dof index is the same in every space that
uses the same element (an interface velocity dof of the fluid and the displacement dof of
the solid at the same node share their number). Dofs outside the fluid have empty rows and
are dropped from every fluid system through :attr:`FluidSpaces.active`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector, FacetBasis
from skfem.generic_utils import OrientedBoundary

from .geometry import FLUID, WALL, TubeMesh

#: Quadrature order for cell integrals on the curved P2 mesh (P2 gradients times ``r``).
INTORDER = 4

COMPONENTS = {"z": "u^1", "r": "u^2"}


def vector_p2() -> ElementVector:
    """The P2 vector element with components ``(z, r)``."""
    return ElementVector(ElementTriP2())


@dataclass(frozen=True, eq=False)
class FluidSpaces:
    """Taylor-Hood spaces of the fluid.

    Attributes
    ----------
    tube
        The mesh.
    u, p
        Velocity (vector P2) and pressure (P1) bases on the fluid elements.
    """

    tube: TubeMesh
    u: Basis
    p: Basis

    @property
    def nu(self) -> int:
        """Number of velocity dofs (including the empty ones outside the fluid)."""
        return self.u.N

    @property
    def N(self) -> int:
        """Length of a stacked ``(u, p)`` vector."""
        return self.u.N + self.p.N

    @property
    def active(self) -> np.ndarray:
        """Stacked indices of the dofs that belong to fluid elements."""
        return np.concatenate([np.unique(self.u.element_dofs),
                               self.nu + np.unique(self.p.element_dofs)])

    def velocity_dofs(self, boundary: str, component: str | None = None) -> np.ndarray:
        """Velocity dofs on a named boundary, for component ``'z'``, ``'r'`` or both."""
        dofs = self.u.get_dofs(self.tube.facets(boundary))
        if component is None:
            return dofs.all()
        return dofs.all(COMPONENTS[component])

    def component_dofs(self, component: str) -> np.ndarray:
        """All fluid velocity dofs of component ``'z'`` or ``'r'``."""
        return self.u.get_dofs(elements=self.tube.elements(FLUID)).all(COMPONENTS[component])

    @property
    def pressure_pin(self) -> int:
        """Stacked index of the pressure dof at the wall point ``(z, r) = (0, 1)``."""
        wall_nodes = np.unique(self.tube.mesh.facets[:, self.tube.facets(WALL)])
        x = self.tube.mesh.p[:, wall_nodes]
        node = wall_nodes[np.argmin(np.abs(x[0]) + np.abs(x[1] - 1.0))]
        return self.nu + int(self.p.nodal_dofs[0, node])

    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Split a stacked vector into velocity and pressure parts."""
        return x[: self.nu], x[self.nu:]


def fluid_spaces(tube: TubeMesh) -> FluidSpaces:
    """Taylor-Hood bases on the fluid subdomain of ``tube``."""
    elements = tube.elements(FLUID)
    u = Basis(tube.mesh, vector_p2(), elements=elements, intorder=INTORDER)
    p = u.with_element(ElementTriP1())
    return FluidSpaces(tube, u, p)


def facet_basis(tube: TubeMesh, boundary: str, elements: np.ndarray | None = None) -> FacetBasis:
    """Vector-P2 basis on the facets of a named boundary.

    For an interior boundary (the interface) ``elements`` selects the side: the trace is
    taken from the element of each facet that lies in ``elements``.
    """
    facets = tube.facets(boundary)
    if elements is None:
        return FacetBasis(tube.mesh, vector_p2(), facets=facets, intorder=INTORDER)
    mesh = tube.mesh
    inside = np.zeros(mesh.t.shape[1], dtype=bool)
    inside[elements] = True
    f2t = mesh.f2t[:, facets]
    side = np.where(inside[f2t[0]], 0, 1)
    return FacetBasis(mesh, vector_p2(), facets=OrientedBoundary(facets, side),
                      intorder=INTORDER)
