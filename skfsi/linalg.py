"""Sparse direct solves: SciPy's SuperLU by default, MKL PARDISO when installed.

``pip install skfsi[pardiso]`` brings pypardiso; select it with ``solver="pardiso"``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

SOLVERS = ("superlu", "pardiso")


def factorize(A: sp.spmatrix, solver: str = "superlu",
              symmetric: bool = False) -> Callable[[np.ndarray], np.ndarray]:
    """Factorise ``A`` once and return ``solve(b)`` for one or several right-hand sides.

    ``symmetric=True`` (SuperLU only) tries the symmetric-ordering factorisation of
    :func:`_superlu_symmetric` first. Measured: on the ALE Jacobian (18k unknowns, h = 0.08)
    3.1M nonzeros in L + U and 0.17 s against COLAMD's 9.4M and 0.53 s; on the rigid-sphere
    Stokes matrix (19.5k, h = 0.05) 13.3M and 1.6 s against 5.8M and 0.28 s.

    Raises
    ------
    ValueError
        For an unknown solver name, a missing pypardiso, or a singular matrix.
    """
    if solver == "superlu":
        A = sp.csc_matrix(A)
        return _superlu_symmetric(A) if symmetric else _superlu(A)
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


def det_sign(A: sp.spmatrix) -> int:
    """Sign of ``det A`` from a SuperLU factorisation ``Pr A Pc = L U`` (``L`` unit lower):
    the signs of ``diag U`` times the parities of the two permutations (0 if singular)."""
    try:
        lu = splu(sp.csc_matrix(A), permc_spec="COLAMD")
    except RuntimeError:
        return 0
    d = lu.U.diagonal()
    return int(np.prod(np.sign(d))) * _parity(lu.perm_r) * _parity(lu.perm_c)


def _parity(perm: np.ndarray) -> int:
    """``+1`` for an even permutation, ``-1`` for an odd one (by its cycles)."""
    perm = np.asarray(perm)
    seen = np.zeros(len(perm), dtype=bool)
    sign = 1
    for i in range(len(perm)):
        if not seen[i]:
            j, n = i, 0
            while not seen[j]:
                seen[j] = True
                j = perm[j]
                n += 1
            if n % 2 == 0:
                sign = -sign
    return sign


#: Largest relative residual ``|A x - b| / |b|`` accepted from the symmetric-ordering path.
FAST_TOL = 1e-10


def _superlu(A: sp.csc_matrix) -> Callable[[np.ndarray], np.ndarray]:
    """SuperLU with the COLAMD ordering and partial pivoting."""
    try:
        return splu(A, permc_spec="COLAMD").solve
    except RuntimeError as err:  # "Factor is exactly singular"
        raise ValueError(f"singular system: {err}") from err


def _superlu_symmetric(A: sp.csc_matrix) -> Callable[[np.ndarray], np.ndarray]:
    """SuperLU with a symmetric minimum-degree ordering, diagonal pivots preferred
    (``SymmetricMode``), refined once and checked on every solve by its residual; on a failed
    factorisation or a residual above :data:`FAST_TOL` it falls back to :func:`_superlu`."""
    try:
        fast = splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                    options={"SymmetricMode": True})
    except RuntimeError:
        fast = None
    safe = None

    def solve(b):
        nonlocal fast, safe
        b = np.asarray(b)
        if fast is not None:
            with np.errstate(all="ignore"):
                x = fast.solve(b)
                x += fast.solve(b - A @ x)   # one step of iterative refinement
                r = np.linalg.norm(A @ x - b)
            if np.isfinite(r) and r <= FAST_TOL * np.linalg.norm(b):
                return x
            fast = None
        if safe is None:
            safe = _superlu(A)
        return safe(b)

    return solve
