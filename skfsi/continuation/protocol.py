"""What the continuation engine asks of a problem: :class:`Problem`.

A problem is a parametrised nonlinear system ``R(y, eps) = 0`` in the unknowns ``y`` (a
vector) and the parameter ``eps`` (a number). The engine (:func:`skfsi.continuation.march`)
knows nothing else of it: the ALE fluid-structure system implements this protocol
(:class:`skfsi.fsi.problem.AleProblem`), and so do the small problems of the tests (a
scalar fold, the 1D Bratu problem, a pitchfork).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
import scipy.sparse as sp

__all__ = ["Problem", "ProblemBase"]


@runtime_checkable
class Problem(Protocol):
    """A parametrised nonlinear system ``R(y, eps) = 0``.

    Methods
    -------
    residual(y, eps)
        ``R(y, eps)``, a vector of the length of ``y``.
    jacobian(y, eps)
        ``dR/dy`` at ``(y, eps)``, a sparse matrix.
    eps_derivative(y, eps, R=None)
        ``dR/deps`` at ``(y, eps)`` (``R``: the residual there, when the caller has it).
    admissible(y)
        Whether ``y`` is a state the problem can be evaluated at (the ALE: no element of
        the moving mesh inverted); a damped step halves until it is.
    first_guess(y, eps_from, eps_to)
        The predictor at ``eps_to`` from the one converged state ``y`` at ``eps_from`` (the
        march's first step, before two states give a secant).
    norm(r)
        The norm of a residual in which convergence is judged.
    describe(y)
        A few words on the state for progress lines (``""``: none).
    """

    def residual(self, y: np.ndarray, eps: float) -> np.ndarray: ...

    def jacobian(self, y: np.ndarray, eps: float) -> sp.spmatrix: ...

    def eps_derivative(self, y: np.ndarray, eps: float,
                       R: np.ndarray | None = None) -> np.ndarray: ...

    def admissible(self, y: np.ndarray) -> bool: ...

    def first_guess(self, y: np.ndarray, eps_from: float, eps_to: float) -> np.ndarray: ...

    def norm(self, r: np.ndarray) -> float: ...

    def describe(self, y: np.ndarray) -> str: ...


class ProblemBase:
    """Defaults of :class:`Problem` for a problem that needs none of its own: every state
    admissible, the first guess the state itself, the Euclidean norm, no description. A
    subclass gives :meth:`residual`, :meth:`jacobian` and :meth:`eps_derivative`."""

    def admissible(self, y: np.ndarray) -> bool:
        """Every state."""
        return True

    def first_guess(self, y: np.ndarray, eps_from: float, eps_to: float) -> np.ndarray:
        """The state itself."""
        return y

    def norm(self, r: np.ndarray) -> float:
        """``|r|_2``."""
        return float(np.linalg.norm(r))

    def describe(self, y: np.ndarray) -> str:
        """Nothing."""
        return ""
