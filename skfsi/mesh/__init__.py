"""Meshes of the meridian half-plane: the tube with its particle (gmsh, lifted to curved P2)."""

from skfsi.mesh.params import MeshParams
from skfsi.mesh.tube import MeshError, TubeMesh, build_mesh

__all__ = ["MeshError", "MeshParams", "TubeMesh", "build_mesh"]
