"""Sparse direct solves: SciPy's SuperLU by default, MKL PARDISO when installed.

``pip install skfsi[pardiso]`` brings pypardiso; select it with ``solver="pardiso"``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

SOLVERS = ("superlu", "pardiso")


def factorize(A: sp.spmatrix, solver: str = "superlu") -> Callable[[np.ndarray], np.ndarray]:
    """Factorise ``A`` once and return ``solve(b)`` for one or several right-hand sides.

    Raises
    ------
    ValueError
        For an unknown solver name, a missing pypardiso, or a singular matrix.
    """
    if solver == "superlu":
        try:
            lu = splu(sp.csc_matrix(A), permc_spec="COLAMD")
        except RuntimeError as err:  # "Factor is exactly singular"
            raise ValueError(f"singular system: {err}") from err
        return lu.solve
    if solver == "pardiso":
        try:
            import pypardiso
        except ImportError:
            msg = "solver 'pardiso' needs pypardiso: pip install 'skfsi[pardiso]'"
            raise ValueError(msg) from None
        ps = pypardiso.PyPardisoSolver()
        Acsr = sp.csr_matrix(A)
        ps.factorize(Acsr)
        return lambda b: ps.solve(Acsr, np.asarray(b))
    raise ValueError(f"unknown linear solver {solver!r}; choose one of {SOLVERS}")
