"""The levels of the model that need no nonlinear coupling: the rigid sphere (finite
elements and the method of reflections), the one-way coupled leading order and the second
order."""

__all__: list[str] = []
