"""Numerical continuation of a parametrised nonlinear system ``R(y, eps) = 0``: Newton,
natural-parameter and pseudo-arclength marches, folds and branch points."""

__all__: list[str] = []
