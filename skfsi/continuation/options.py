"""The options of the inner solves and of the march, as frozen dataclasses validated once:
each default lives here, beside the engine that uses it."""

from __future__ import annotations

from dataclasses import dataclass, field

from skfsi.checks import check_field
from skfsi.continuation.bordered import REUSE
from skfsi.continuation.nonlinear import NewtonOptions

__all__ = ["ArclengthOptions", "MarchOptions"]


def _positive(owner, *names) -> None:
    for name in names:
        check_field(owner, name, 0.0, open_low=True)


def _ordered(owner, low: str, high: str) -> None:
    if getattr(owner, low) > getattr(owner, high):
        raise ValueError(f"{type(owner).__name__}: {low} {getattr(owner, low)} exceeds {high} "
                         f"{getattr(owner, high)}")


@dataclass(frozen=True)
class ArclengthOptions:
    """The pseudo-arclength phase of a march (:mod:`skfsi.continuation.arclength`).

    Attributes
    ----------
    ds_min, ds_max
        Smallest and largest arclength step.
    grow, easy
        The step grows by ``grow`` after a corrector that built at most one factorisation
        and took at most ``easy`` iterations.
    max_folds, max_steps
        The march stops after this many folds or steps.
    max_back
        ... or when the branch has turned back and fallen this far (relative) below the
        fold without turning forward again.
    tol, max_iter
        The corrector's tolerance and largest number of iterations.
    contraction
        A corrector whose contraction exceeds this in a Newton iteration is abandoned
        (Newton's rate at a singular point is 1/2).
    reuse
        The corrector keeps its factors while its steps contract by at least this
        (:func:`skfsi.continuation.bordered.corrector`); 0: new factors every iteration.
    """

    ds_min: float = 1e-4
    ds_max: float = 0.02
    grow: float = 1.5
    easy: int = 6
    max_folds: int = 4
    max_steps: int = 80
    max_back: float = 0.05
    tol: float = 1e-9
    max_iter: int = 15
    contraction: float = 0.5
    reuse: float = REUSE

    def __post_init__(self):
        _positive(self, "ds_min", "ds_max", "grow", "easy", "max_folds", "max_steps",
                  "max_back", "tol", "max_iter", "contraction")
        _ordered(self, "ds_min", "ds_max")
        check_field(self, "reuse", 0.0, 1.0, open_high=True)


@dataclass(frozen=True)
class MarchOptions:
    """A march in ``eps`` (:func:`skfsi.continuation.march`): natural-parameter steps,
    then pseudo-arclength where those fail.

    Attributes
    ----------
    step0, step_min, step_max
        First, smallest and largest natural step in ``eps``.
    grow, easy
        The step grows by ``grow`` after a solve that made at most one factorisation and
        took at most ``easy`` iterations.
    patience
        Failures in a row after which the march switches to arclength.
    max_correction
        A converged state further than this times the predictor's step from the
        prediction is refused (the step may have landed on another branch).
    max_iterations
        Budget of inner iterations over the path (``None``: none).
    solver
        The inner solver of the natural steps and the side solves: options with a
        ``solve(problem, y0, eps, sign)`` method and a ``name``
        (:class:`NewtonOptions`, or :class:`skfsi.fsi.partitioned.PicardOptions`).
    arclength
        The arclength phase (Newton only), or ``None``: stop where natural steps fail.
    """

    step0: float = 0.02
    step_min: float = 1e-3
    step_max: float = 0.1
    grow: float = 1.5
    easy: int = 6
    patience: int = 2
    max_correction: float = 0.3
    max_iterations: int | None = None
    solver: object = field(default_factory=NewtonOptions)
    arclength: ArclengthOptions | None = field(default_factory=ArclengthOptions)

    def __post_init__(self):
        _positive(self, "step0", "step_min", "step_max", "grow", "easy", "patience",
                  "max_correction")
        _ordered(self, "step_min", "step_max")
        if self.max_iterations is not None:
            _positive(self, "max_iterations")
        if not callable(getattr(self.solver, "solve", None)):
            raise ValueError(f"MarchOptions.solver must have a solve method, got "
                             f"{self.solver!r}")
