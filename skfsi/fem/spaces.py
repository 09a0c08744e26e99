"""Finite-element spaces on the tube mesh.

Taylor-Hood P2-P1 pairs restricted to one subdomain: the fluid velocity and pressure, the
solid displacement and pressure. The bases are built on the whole mesh and restricted to
the subdomain's elements, so a dof index is the same in every space that uses the same
element (an interface velocity dof of the fluid and the displacement dof of the solid at
the same node share their number). Dofs outside the subdomain have empty rows and are
dropped from every system through :attr:`MixedSpaces.active`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector, FacetBasis
from skfem.generic_utils import OrientedBoundary

from skfsi.mesh.tube import FLUID, INTERFACE, SOLID, TubeMesh

__all__ = ["MixedSpaces", "facet_basis", "fluid_spaces", "interface_nodes", "mixed_spaces",
           "solid_spaces", "vector_p2"]

#: Quadrature order for cell integrals on the curved P2 mesh (P2 gradients times ``r``).
INTORDER = 4

COMPONENTS = {"z": "u^1", "r": "u^2"}


def vector_p2() -> ElementVector:
    """The P2 vector element with components ``(z, r)``."""
    return ElementVector(ElementTriP2())


def interface_nodes(basis: Basis, tube: TubeMesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Axial and radial dofs of the interface nodes of a vector-P2 ``basis`` and their polar
    angles, sorted by angle from the front.

    Consecutive triples ``(2k, 2k + 1, 2k + 2)`` are the vertex, midside and vertex nodes
    of one curved surface facet.
    """
    dofs = basis.get_dofs(tube.facets(INTERFACE))
    zd, rd = dofs.all(COMPONENTS["z"]), dofs.all(COMPONENTS["r"])   # in the same node order
    z, r = basis.doflocs[:, zd]
    theta = np.arctan2(r, z)
    order = np.argsort(theta)
    return zd[order], rd[order], theta[order]


@dataclass(frozen=True, eq=False)
class MixedSpaces:
    """Taylor-Hood spaces on one subdomain.

    Attributes
    ----------
    tube
        The mesh.
    subdomain
        :data:`~skfsi.mesh.tube.FLUID` or :data:`~skfsi.mesh.tube.SOLID`.
    u, p
        Vector-P2 (velocity or displacement) and P1 (pressure) bases on its elements.
    """

    tube: TubeMesh
    subdomain: str
    u: Basis
    p: Basis

    @property
    def nu(self) -> int:
        """Number of vector dofs (including the empty ones outside the subdomain)."""
        return self.u.N

    @property
    def N(self) -> int:
        """Length of a stacked ``(u, p)`` vector."""
        return self.u.N + self.p.N

    @property
    def active(self) -> np.ndarray:
        """Stacked indices of the dofs that belong to the subdomain's elements."""
        return np.concatenate([np.unique(self.u.element_dofs),
                               self.nu + np.unique(self.p.element_dofs)])

    def velocity_dofs(self, boundary: str, component: str | None = None) -> np.ndarray:
        """Vector dofs on a named boundary, for component ``'z'``, ``'r'`` or both."""
        dofs = self.u.get_dofs(self.tube.facets(boundary))
        if component is None:
            return dofs.all()
        return dofs.all(COMPONENTS[component])

    def component_dofs(self, component: str) -> np.ndarray:
        """All vector dofs of the subdomain of component ``'z'`` or ``'r'``."""
        elements = self.tube.elements(self.subdomain)
        return self.u.get_dofs(elements=elements).all(COMPONENTS[component])

    @property
    def pressure_pin(self) -> int:
        """Stacked index of the pressure dof at the wall point ``(z, r) = (0, 1)``."""
        return self.nu + int(self.p.nodal_dofs[0, self.tube.pressure_pin_node])

    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Split a stacked vector into velocity and pressure parts."""
        return x[: self.nu], x[self.nu:]


def mixed_spaces(tube: TubeMesh, subdomain: str) -> MixedSpaces:
    """Taylor-Hood bases on a subdomain of ``tube``."""
    u = Basis(tube.mesh, vector_p2(), elements=tube.elements(subdomain), intorder=INTORDER)
    return MixedSpaces(tube, subdomain, u, u.with_element(ElementTriP1()))


def fluid_spaces(tube: TubeMesh) -> MixedSpaces:
    """Velocity-pressure spaces of the fluid."""
    return mixed_spaces(tube, FLUID)


def solid_spaces(tube: TubeMesh) -> MixedSpaces:
    """Displacement-pressure spaces of the solid."""
    return mixed_spaces(tube, SOLID)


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
