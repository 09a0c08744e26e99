"""The engine is generic: it asks a problem for the protocol's methods and nothing else."""

from pathlib import Path

import skfsi.continuation

ENGINE = Path(skfsi.continuation.__file__).parent


def test_the_engine_imports_nothing_of_the_model(modules_imported):
    """Consistency check: the modules of :mod:`skfsi.continuation` import numpy, scipy, the
    sparse solvers (:mod:`skfsi.linalg`), the input checks (:mod:`skfsi.checks`) and each
    other only: no mesh, finite elements or ALE system."""
    imported = modules_imported(ENGINE.glob("*.py"))
    ours = {m for m in imported if m.startswith("skfsi")}
    own = {f"skfsi.continuation.{p.stem}" for p in ENGINE.glob("*.py")}
    assert ours <= {"skfsi.linalg", "skfsi.checks"} | own
    assert {m.split(".")[0] for m in imported - ours} <= {
        "__future__", "numpy", "scipy", "time", "math", "itertools", "dataclasses", "enum",
        "typing", "collections"}


def test_the_toy_problems_are_problems():
    """Consistency check: the test problems satisfy the protocol (the ALE's too)."""
    from toys import Bratu, Parabola, Pitchfork

    from skfsi.fsi.problem import AleProblem

    for p in (Parabola(), Pitchfork(), Bratu(4), AleProblem(None, 0.0)):
        assert isinstance(p, skfsi.continuation.Problem)
