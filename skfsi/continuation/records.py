"""What a march records: its converged states, folds, branch points, refused steps and why
it ended."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import NamedTuple

import numpy as np

__all__ = ["COMPLETED", "STOP_KINDS", "BranchPoint", "ContinuationResult",
           "ContinuationStep", "Failure", "FailureKind", "StopKind", "TurningPoint"]

#: ``stop_reason`` of a march that reached every target.
COMPLETED = "reached the last target"


class StopKind(StrEnum):
    """Why a march ended (``ContinuationResult.kind``): every target reached, the branch
    turned back at a fold, an element inverted, the inner solver failed at the smallest step,
    the iteration budget was spent, ``det J`` changed sign without a fold at every arclength
    step down to the smallest with the tangent turning (a branch point the march could not
    pass on its branch), a monitored level it was to end at reached
    (:attr:`skfsi.continuation.Monitor.until`). Members are strings
    (``StopKind.FOLD == 'fold'``)."""

    COMPLETED = "completed"
    FOLD = "fold"
    INVERTED = "inverted element"
    SOLVER_FAILURE = "solver failure"
    BUDGET = "budget"
    BRANCH_POINT = "branch point"
    LEVEL = "level"                     #: a monitored level it was asked to end at


#: The :class:`StopKind` values.
STOP_KINDS = tuple(k.value for k in StopKind)


class FailureKind(StrEnum):
    """What refused one step of a march (:class:`Failure`)."""

    TARGET = "target"                   #: the solve at a target the path had passed
    SOLVER = "solver"                   #: the inner solver did not converge
    INVERTED = "inverted element"       #: it failed only by leaving the admissible states
    SIGN_CHANGE = "sign change"         #: ``det J`` changed sign without a fold in the step
    JUMP = "jump"                       #: the corrector landed far from the predictor


class Failure(NamedTuple):
    """One refused step: where (``eps``), its :class:`FailureKind` and the reason in words."""

    eps: float
    kind: FailureKind
    reason: str


@dataclass
class ContinuationStep:
    """One converged state of a march (``folds_before``: turning points passed on the way
    from its start; 0 on the primary branch; ``tangent``: ``dy/deps`` there on the factors
    the march's step left, where it has them, else ``None``)."""

    eps: float
    y: np.ndarray
    iterations: int
    seconds: float
    folds_before: int = 0
    tangent: np.ndarray | None = None


@dataclass(frozen=True)
class TurningPoint:
    """A fold of the branch found by the arclength phase: ``deps/ds`` changed sign between
    two consecutive arclength states. ``eps`` and ``y``: the state where ``deps/ds = 0``,
    ``mode`` the unit branch tangent's ``y`` part there (the singular mode up to
    normalisation); ``det_sign_changed``: whether ``det J`` changed sign too (a simple
    fold), ``direction``: ``-1`` if the branch turned back, ``+1`` forward again."""

    eps: float
    y: np.ndarray
    mode: np.ndarray
    det_sign_changed: bool
    direction: int


@dataclass(frozen=True)
class BranchPoint:
    """A simple branch point passed by the arclength phase: ``det J`` changed sign between
    the states at ``eps_before`` and ``eps_after`` while ``deps/ds`` kept its sign, and the
    unit tangents there agree to ``tangent_cosine``, so the step stayed on the branch it
    followed. Another branch crosses it in between; the states beyond have one more (or one
    fewer) unstable direction, and are still the branch from the march's start."""

    eps_before: float
    eps_after: float
    tangent_cosine: float


@dataclass
class ContinuationResult:
    """Converged states at the targets in increasing ``eps``, the folds passed and why the
    march ended.

    Attributes
    ----------
    steps
        :class:`ContinuationStep` per converged target.
    eps_max_reached, last
        The largest ``eps`` of a converged path state, and that state.
    eps_unreached
        Where the march ended by failing forward from its furthest state without a fold
        (its steps down to the smallest): the ``eps`` the shortest step that failed aimed
        at, so that the branch's end, as the march resolves it, lies between
        ``eps_max_reached`` and this; otherwise NaN.
    stop_reason, kind
        Why the march ended, in words and as a :class:`StopKind`.
    failures
        The refused steps (:class:`Failure`), path order.
    folds, branch_points
        :class:`TurningPoint` and :class:`BranchPoint`, path order.
    iterations
        Inner iterations spent on the path.
    monitored, crossings
        ``(eps, monitor(y))`` at every monitored path state, and the ``eps`` where the
        monitor first reached each of its levels (:class:`skfsi.continuation.Monitor`).
    missed
        The targets the path passed without a converged state there.
    factorizations, jacobians, residuals
        Sparse factorisations made during the march, and the problem's Jacobians and
        residuals evaluated (those inside ``eps_derivative`` aside).
    """

    steps: list = field(default_factory=list)
    eps_max_reached: float = 0.0
    eps_unreached: float = float("nan")
    stop_reason: str = ""
    failures: list = field(default_factory=list)
    last: ContinuationStep | None = None
    folds: list = field(default_factory=list)
    branch_points: list = field(default_factory=list)
    iterations: int = 0
    kind: str = ""
    monitored: list = field(default_factory=list)
    crossings: dict = field(default_factory=dict)
    missed: list = field(default_factory=list)
    factorizations: int = 0
    jacobians: int = 0
    residuals: int = 0

    @property
    def completed(self) -> bool:
        """Whether every target converged."""
        return self.kind == StopKind.COMPLETED

    def classify(self) -> None:
        """Set :attr:`kind` of a finished march from what it recorded."""
        if self.kind in (StopKind.COMPLETED, StopKind.LEVEL):   # ended where asked
            self.kind = StopKind(self.kind)
        elif any(tp.direction < 0 for tp in self.folds):
            self.kind = StopKind.FOLD
        elif self.kind:
            self.kind = StopKind(self.kind)
        else:
            last = self.failures[-1].kind if self.failures else None
            self.kind = (StopKind.INVERTED if last == FailureKind.INVERTED
                         else StopKind.SOLVER_FAILURE)
