"""Finite-element building blocks on the meridian mesh: the axisymmetric calculus, the
mixed spaces, the short forms and post-processing."""

__all__: list[str] = []
