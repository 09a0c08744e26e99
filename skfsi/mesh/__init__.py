"""Meshes of the meridian half-plane: the tube with its particle (gmsh, lifted to curved P2)."""

from skfsi.mesh.tube import MeshError, TubeMesh, build_mesh
from skfsi.params import MeshParams

__all__ = ["MeshError", "MeshParams", "TubeMesh", "build_mesh"]
