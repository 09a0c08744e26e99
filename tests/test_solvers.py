"""The arclength continuation of :mod:`skfsi.solvers` on a system whose fold is known."""

import numpy as np
import pytest
import scipy.sparse as sp

from skfsi import solvers
from skfsi.solvers import ContinuationResult, arclength_march


class _Parabola:
    """``R(y, eps) = (y_0^2 + eps - 1, y_1 - y_0)``: the branch ``eps = 1 - y_0^2`` turns
    back at ``eps = 1``, ``y = 0`` (affine in ``eps``, as :func:`solvers._dR_deps` needs)."""

    def reduced_residual(self, y, eps, f):
        return np.array([y[0] ** 2 + eps - 1, y[1] - y[0]])

    def reduced_jacobian(self, y, eps):
        return sp.csc_matrix([[2 * y[0], 0.0], [-1.0, 1.0]])


@pytest.mark.parametrize("ds0", [0.013, 0.02])
def test_the_fold_is_located_where_deps_ds_vanishes_whatever_the_step(monkeypatch, ds0):
    """The fold is the root of ``deps/ds`` between the two states that bracket it, not an
    interpolation between them: at ``eps = 1`` and ``y = 0`` to 1e-9 for two first steps
    that put the states either side of it at different places (linear interpolation of
    ``eps`` between those states is off by about ``ds^2``)."""
    monkeypatch.setattr(solvers, "min_jacobian", lambda system, y: 1.0)
    start = (1 - 0.3 ** 2, np.array([0.3, 0.3]))
    out = ContinuationResult()
    arclength_march(_Parabola(), 0.0, [2.0], 0, start, out, lambda k, *a, **kw: k, ds0=ds0)
    assert "turned back at eps = 1" in out.stop_reason
    fold = out.folds[0]
    assert fold.direction == -1 and fold.det_sign_changed
    assert fold.eps == pytest.approx(1.0, abs=1e-9)
    assert np.abs(fold.y).max() < 1e-4
    assert abs(fold.mode[0]) == pytest.approx(abs(fold.mode[1]))
