"""Problems with known answers for the continuation engine (:class:`ProblemBase`)."""

import numpy as np
import scipy.sparse as sp

from skfsi.continuation import ProblemBase


class Parabola(ProblemBase):
    """``R(y, eps) = (y_0^2 + eps - 1, y_1 - y_0)``: the branch ``eps = 1 - y_0^2`` turns
    back at ``eps = 1``, ``y = 0``."""

    def residual(self, y, eps):
        return np.array([y[0] ** 2 + eps - 1, y[1] - y[0]])

    def jacobian(self, y, eps):
        return sp.csc_matrix([[2 * y[0], 0.0], [-1.0, 1.0]])

    def eps_derivative(self, y, eps, R=None):
        return np.array([1.0, 0.0])


class Pitchfork(ProblemBase):
    """``R(y, eps) = (y_0 (eps - 1) - y_0^3, y_1 + y_1^3 - eps)``: on the branch ``y_0 = 0``
    (``y_1`` curved, so that the correctors iterate), ``det J`` changes sign with ``eps - 1``
    without a fold (a pitchfork: ``y_0 = +-sqrt(eps - 1)`` leave it)."""

    def residual(self, y, eps):
        return np.array([y[0] * (eps - 1) - y[0] ** 3, y[1] + y[1] ** 3 - eps])

    def jacobian(self, y, eps):
        return sp.csc_matrix([[eps - 1 - 3 * y[0] ** 2, 0.0], [0.0, 1 + 3 * y[1] ** 2]])

    def eps_derivative(self, y, eps, R=None):
        return np.array([y[0], -1.0])


#: ``y_1`` on the pitchfork's branch at ``eps = 0.5``: ``y_1 + y_1^3 = 0.5``.
PITCHFORK_Y1 = 0.4238537990


class Bratu(ProblemBase):
    """The 1D Bratu problem ``-u'' = eps exp(u)`` on ``(0, 1)``, ``u(0) = u(1) = 0``, by
    central differences on ``n`` interior points: its lower branch from ``eps = 0`` turns
    back at ``eps* = 3.513830719...`` (the continuum's), the discrete fold ``O(h^2)`` from
    it."""

    #: The continuum fold: ``eps* = 8 x^2 / cosh(x)^2`` with ``x tanh(x) = 1`` (the solution
    #: ``u = 2 ln(cosh(x) / cosh(x (1 - 2 s)))``; Bratu 1914).
    FOLD = 3.5138307191251608

    def __init__(self, n: int):
        self.n, self.h = n, 1.0 / (n + 1)
        self.L = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n), format="csc") / self.h**2

    def residual(self, y, eps):
        return self.L @ y - eps * np.exp(y)

    def jacobian(self, y, eps):
        return (self.L - sp.diags(eps * np.exp(y))).tocsc()

    def eps_derivative(self, y, eps, R=None):
        return -np.exp(y)
