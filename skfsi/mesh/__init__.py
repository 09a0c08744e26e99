"""Meshes of the meridian half-plane: the tube with its particle (gmsh, lifted to curved P2).

:class:`MeshParams` is imported at once (it needs nothing heavy); the meshes themselves
(:mod:`skfsi.mesh.tube`, scikit-fem and gmsh) on first use."""

from importlib import import_module as _import_module

from skfsi.mesh.params import MeshParams

__all__ = ["MeshError", "MeshParams", "TubeMesh", "build_mesh"]


def __getattr__(name: str):
    if name in ("MeshError", "TubeMesh", "build_mesh"):
        return getattr(_import_module("skfsi.mesh.tube"), name)
    raise AttributeError(f"module 'skfsi.mesh' has no attribute {name!r}")
