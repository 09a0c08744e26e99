"""Numerical continuation of a parametrised nonlinear system ``R(y, eps) = 0``, generic over
the :class:`Problem` protocol: damped Newton (:func:`newton`), natural-parameter marches that
switch to pseudo-arclength where they fail (:func:`march`), pseudo-arclength alone
(:func:`arclength_march`), folds located where ``deps/ds`` vanishes, simple branch points
passed on the branch followed, and a monitored scalar's level crossings (:class:`Monitor`).
It knows nothing of the ALE system, which is one of its problems
(:class:`skfsi.fsi.problem.AleProblem`)."""

from skfsi.continuation.arclength import arclength_march
from skfsi.continuation.monitor import Monitor
from skfsi.continuation.natural import march
from skfsi.continuation.nonlinear import (
    NewtonOptions,
    NewtonResult,
    SolveStop,
    branch_tangent,
    newton,
)
from skfsi.continuation.options import ArclengthOptions, MarchOptions
from skfsi.continuation.protocol import Problem, ProblemBase
from skfsi.continuation.records import (
    STOP_KINDS,
    BranchPoint,
    ContinuationResult,
    ContinuationStep,
    Failure,
    FailureKind,
    StopKind,
    TurningPoint,
)

__all__ = ["STOP_KINDS", "ArclengthOptions", "BranchPoint", "ContinuationResult",
           "ContinuationStep", "Failure", "FailureKind", "MarchOptions", "Monitor",
           "NewtonOptions", "NewtonResult", "Problem", "ProblemBase", "SolveStop", "StopKind",
           "TurningPoint", "arclength_march", "branch_tangent", "march", "newton"]
