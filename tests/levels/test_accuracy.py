"""The level rule (:mod:`skfsi.levels.accuracy`): its estimates against the ALE, and every
threshold of the package as the rule at its tolerance."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from skfsi.cytometry import default_table
from skfsi.cytometry.table import LUT_SECOND_STRAIN
from skfsi.levels import accuracy
from skfsi.levels.oneway import SMALL_STRAIN_LIMIT
from skfsi.questions.inverse import SECOND_STRAIN

_spec = importlib.util.spec_from_file_location(
    "level_rule", Path(__file__).parents[2] / "benchmarks" / "level_rule.py")
level_rule = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(level_rule)


@pytest.mark.parametrize("case", [(0.6, 0.0, 1.0), (0.6, 10.0, 0.0)])
def test_the_estimates_are_the_size_of_the_errors(case):
    """Independent route (the nonlinear ALE on its own mesh, ``h = 0.12``): at ``eps``
    0.1 and 0.2, where the truncation dominates the mesh's error, every level's measured
    error in ``V`` and in the shape is at most 1.5 times its estimate (measured 0.12 to
    1.16), and the rigid velocity's and the one-way shape's at least 0.5 times it (the
    estimates are the next term, not a loose bound)."""
    rows = level_rule.measure(*case, eps=(0.1, 0.2), h=0.12)
    assert len(rows) == 2
    for r in rows:
        for key in ("V_rigid", "V_second", "shape_oneway", "shape_second"):
            assert r[key] <= 1.5 * r[f"{key}_est"], (key, r)
        for key in ("V_rigid", "shape_oneway"):
            assert r[key] >= 0.5 * r[f"{key}_est"], (key, r)


def test_every_threshold_is_the_rule_at_its_tolerance():
    """Consistency check: the one-way warning, the fit's and the tables' switch to the ALE
    are the rule's strain bounds at their stated tolerances (25 % on the shape, 2 % on
    ``eps``, 0.25 % on ``E``), and the shipped table's measured second-order error at its
    switch (0.12 %) is within the table's tolerance."""
    assert SMALL_STRAIN_LIMIT == accuracy.strain_bound("rigid", accuracy.ONE_WAY_SHAPE_TOL)
    assert SECOND_STRAIN == pytest.approx(0.1, rel=1e-12)
    assert LUT_SECOND_STRAIN == pytest.approx(math.sqrt(accuracy.TABLE_TOL / 2))
    measured = default_table().accuracy["second_order_max_rel"]
    assert 0 < measured <= accuracy.TABLE_TOL
    est = accuracy.velocity_estimates(0.2, -0.0215, 0.146, 0.7765)
    assert [accuracy.cheapest(est, tol) for tol in (1e-4, 1e-3, 2e-3)] == [
        "ale", "second-order", "rigid"]
    assert accuracy.eps_bound(0.0, 1e-3) == math.inf
    assert accuracy.eps_bound(-0.0215, 1e-3) == pytest.approx(np.sqrt(1e-3 / 0.0215))
    with pytest.raises(ValueError, match="level"):
        accuracy.strain_bound("ale", 1e-3)
