"""Sparse direct solves: SciPy's SuperLU by default, MKL PARDISO when installed.

``pip install skfsi[pardiso]`` brings pypardiso; select it with ``solver="pardiso"``.
"""

from __future__ import annotations

import copy
import ctypes
import sys
from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import splu

__all__ = ["BorderedSolve", "ReducedProduct", "equilibrate", "factorize", "factorizations",
           "scaled"]

SOLVERS = ("superlu", "pardiso")

_count = [0]


def factorizations() -> int:
    """Sparse LU factorisations made by this module in this process so far (a caller
    counts its own as the difference across its work)."""
    return _count[0]


def factorize(A: sp.spmatrix, solver: str = "superlu",
              symmetric: bool = False) -> Callable[[np.ndarray], np.ndarray]:
    """Factorise ``A`` once and return ``solve(b)`` for one or several right-hand sides.

    ``symmetric=True`` (SuperLU only) tries a symmetric-ordering factorisation first, then
    threshold pivoting (:data:`STAGES`, :class:`_SuperLUSolve`, whose ``det_sign()`` gives
    the sign of ``det A`` from the same factors), on the equilibrated matrix. Measured on
    the ALE Jacobian (alpha = 0.6, h = 0.04, 72k unknowns): 15.7M nonzeros in L + U and
    1.2 s against COLAMD's 44.8M and 7.1 s. The rigid-sphere Stokes matrix keeps COLAMD
    (19.5k, h = 0.05: 5.8M and 0.28 s against the symmetric ordering's 13.3M and 1.6 s).

    Raises
    ------
    ValueError
        For an unknown solver name, a missing pypardiso, or a singular matrix.
    """
    if solver == "superlu":
        return _SuperLUSolve(sp.csc_matrix(A), symmetric)
    if solver == "pardiso":
        try:
            import pypardiso
        except ImportError:
            msg = "solver 'pardiso' needs pypardiso: pip install 'skfsi[pardiso]'"
            raise ValueError(msg) from None
        ps = pypardiso.PyPardisoSolver()
        Acsr = sp.csr_matrix(A)
        ps.factorize(Acsr)
        _count[0] += 1
        return lambda b: ps.solve(Acsr, np.asarray(b))
    raise ValueError(f"unknown linear solver {solver!r}; choose one of {SOLVERS}")


def _lu_sign(lu) -> int:
    """Sign of ``det A`` from SuperLU's ``Pr A Pc = L U`` (``L`` unit lower): the signs of
    ``diag U`` (:func:`_u_diagonal`) times the parities of the two permutations."""
    return int(np.prod(np.sign(_u_diagonal(lu)))) * _parity(lu.perm_r) * _parity(lu.perm_c)


class _SuperMatrix(ctypes.Structure):
    """SuperLU's ``SuperMatrix`` (``supermatrix.h``, 32-bit ``int_t``)."""
    _fields_ = [("Stype", ctypes.c_int), ("Dtype", ctypes.c_int), ("Mtype", ctypes.c_int),
                ("nrow", ctypes.c_int), ("ncol", ctypes.c_int), ("Store", ctypes.c_void_p)]


class _SuperLUObject(ctypes.Structure):
    """The head of SciPy's ``SuperLUObject`` (``_superluobject.h``; its fields up to ``perm_c``,
    checked on every use by :func:`_diagonal_in_place`)."""
    _fields_ = [("ob_refcnt", ctypes.c_ssize_t), ("ob_type", ctypes.c_void_p),
                ("m", ctypes.c_ssize_t), ("n", ctypes.c_ssize_t), ("L", _SuperMatrix),
                ("U", _SuperMatrix), ("perm_r", ctypes.c_void_p), ("perm_c", ctypes.c_void_p)]


class _SCformat(ctypes.Structure):
    """SuperLU's supernodal storage of ``L`` (``supermatrix.h``)."""
    _fields_ = [("nnz", ctypes.c_int), ("nsuper", ctypes.c_int), ("nzval", ctypes.c_void_p),
                ("nzval_colptr", ctypes.c_void_p), ("rowind", ctypes.c_void_p),
                ("rowind_colptr", ctypes.c_void_p), ("col_to_sup", ctypes.c_void_p),
                ("sup_to_col", ctypes.c_void_p)]


_SLU_SC, _SLU_D, _SLU_TRLU = 3, 1, 1


def _u_diagonal(lu) -> np.ndarray:
    """``diag U`` of a real SuperLU factorisation: :func:`_diagonal_in_place`, or where the
    object's layout is not the one it reads, ``lu.U.diagonal()``."""
    d = _diagonal_in_place(lu)
    return lu.U.diagonal() if d is None else d


def _diagonal_in_place(lu) -> np.ndarray | None:
    """``diag U`` read from the factors' supernodes, without copying them.

    ``lu.U`` would build CSC copies of both ``L`` and ``U`` and keep them as long as the
    factors live (at alpha = 0.6, h = 0.04: 10.4M nonzeros, 105 MB, a fifth of the march's
    peak). The diagonal of column ``j`` is the ``(j - f)``-th entry of the column in its
    supernode of ``L`` (``f`` the supernode's first column). The object is read only after
    its dimensions, its permutation pointers (those of ``lu.perm_r``, ``lu.perm_c``) and its
    storage types match the :class:`_SuperLUObject` layout, and the row subscripts read
    are checked to be ``j``; otherwise ``None``.
    """
    n = lu.shape[1]
    head = _SuperLUObject.from_address(id(lu))
    if ((head.m, head.n) != lu.shape or lu.shape != (n, n) or n == 0
            or head.perm_r != lu.perm_r.ctypes.data or head.perm_c != lu.perm_c.ctypes.data
            or (head.L.Stype, head.L.Dtype, head.L.Mtype) != (_SLU_SC, _SLU_D, _SLU_TRLU)
            or (head.L.nrow, head.L.ncol) != (n, n) or not head.L.Store):
        return None
    store = _SCformat.from_address(head.L.Store)

    def array(ptr, size, ctype=ctypes.c_int):
        return np.ctypeslib.as_array(ctypes.cast(ptr, ctypes.POINTER(ctype)), shape=(size,))

    first = array(store.sup_to_col, store.nsuper + 1)[array(store.col_to_sup, n)]
    offset = np.arange(n) - first
    row_start, val_start = (array(p, n + 1) for p in (store.rowind_colptr, store.nzval_colptr))
    if not np.array_equal(array(store.rowind, row_start[n])[row_start[first] + offset],
                          np.arange(n)):
        return None
    return array(store.nzval, val_start[n], ctypes.c_double)[val_start[:n] + offset].copy()


def _parity(perm: np.ndarray) -> int:
    """``+1`` for an even permutation, ``-1`` for an odd one: ``(-1)^(n - c)`` with ``c``
    its number of cycles, the weakly connected components of the graph ``i -> perm[i]``."""
    n = len(perm)
    graph = sp.csr_matrix((np.ones(n), (np.arange(n), np.asarray(perm))), shape=(n, n))
    cycles = connected_components(graph, directed=True, connection="weak")[0]
    return -1 if (n - cycles) % 2 else 1


#: Largest relative residual ``|A x - b| / |b|`` accepted from the symmetric-ordering path,
#: and the iterative-refinement steps it may take to get there. Next to an ALE fold
#: (bordered matrix, h = 0.08) every ordering and pivoting tried (COLAMD, MMD with pivot
#: thresholds 0.1 and 1) stalls at 3e-9 after refinement, as this path does, at 30-60 times
#: its time and 12-25 times its fill: that floor is the conditioning, not the pivots.
FAST_TOL, REFINE_STEPS = 1e-8, 3


def _refined(apply, solve, b):
    """``solve(b)`` refined up to :data:`REFINE_STEPS` times against ``apply`` (the matrix);
    ``None`` unless the relative residual reaches :data:`FAST_TOL`."""
    tol = FAST_TOL * np.linalg.norm(b)
    with np.errstate(all="ignore"):
        x = solve(b)
        for _ in range(REFINE_STEPS):
            r = b - apply(x)
            if not np.isfinite(norm := np.linalg.norm(r)) or norm <= tol:
                break
            x += solve(r)
        ok = np.isfinite(norm := np.linalg.norm(apply(x) - b)) and norm <= tol
    return x if ok else None


#: The SuperLU factorisations :class:`_SuperLUSolve` tries in turn: a symmetric
#: minimum-degree ordering with diagonal pivots unless one is below 1e-2 of its column's
#: largest; COLAMD with that threshold pivoting; COLAMD with partial pivoting. With
#: ``symmetric=True`` each factorises the equilibrated matrix (:func:`equilibrate`): on the
#: ALE Jacobian at alpha = 0.6, eps = 0.2, h = 0.04 (72k unknowns), unscaled, the first stage
#: with pure diagonal pivots was unstable (relative residual 1e5, refinement diverging), with
#: the 1e-2 threshold took 404 s and 268M nonzeros in L + U, and COLAMD 7.1 s and 44.8M;
#: equilibrated, the first stage takes 1.2 s and 15.7M with a residual of 5e-12 before
#: refinement (h = 0.06: 0.48 s and 5.7M against COLAMD's 1.5 s and 14.8M).
STAGES = (dict(permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.01,
               options={"SymmetricMode": True}),
          dict(permc_spec="COLAMD", diag_pivot_thresh=0.01),
          dict(permc_spec="COLAMD"))

#: Sweeps of :func:`equilibrate`. On the h = 0.04 Jacobian above, with the first stage's
#: 1e-2 threshold: 1 sweep 18.7M nonzeros, 3 sweeps 15.7M, both stable; without the
#: threshold, diagonal pivots stayed unstable after 1, 3 or 10 sweeps.
EQUILIBRATION_SWEEPS = 3


def equilibrate(A: sp.csc_matrix, sweeps: int = EQUILIBRATION_SWEEPS):
    """Row and column scalings ``r, c > 0`` with ``diag(r) A diag(c)`` equilibrated: Ruiz's
    iteration, each sweep dividing every row and column by the square root of its largest
    entry (an empty one keeps its scale). The ALE Jacobian mixes the solid's ``1 / eps``, the
    fluid's viscous stress, the mesh motion's arbitrary scale and the constraint rows;
    scaled, diagonal pivots become safe. Returns ``(M, r, c)``, ``M`` in CSC form. The
    sweeps keep the scaled magnitudes and reduce them directly, the column maxima over the
    CSC columns, the row maxima over the same entries taken in row order (no matrix
    products, no copy of the matrix)."""
    A = sp.csc_matrix(A)
    n, m = A.shape
    rows, cols = A.indices, _outer(A)
    by_row = sp.csc_matrix((np.arange(A.nnz), rows, A.indptr), shape=A.shape).tocsr()
    order, row_starts = by_row.data, by_row.indptr[:-1]     # the entries in row order
    r, c, v = np.ones(n), np.ones(m), np.abs(A.data)        # v: |A| scaled so far
    for _ in range(sweeps):
        dr = np.sqrt(_segment_max(v[order], row_starts, n))
        dc = np.sqrt(_segment_max(v, A.indptr[:-1], m))
        v = v / dr[rows] / dc[cols]
        r, c = r / dr, c / dc
    return scaled(A, r, c), r, c


def _outer(A: sp.spmatrix) -> np.ndarray:
    """The compressed index of every stored entry: its column in CSC, its row in CSR."""
    return np.repeat(np.arange(len(A.indptr) - 1), np.diff(A.indptr))


def _segment_max(values: np.ndarray, starts: np.ndarray, count: int) -> np.ndarray:
    """The largest of ``values[starts[k]:starts[k + 1]]`` for each of ``count`` segments
    (the last ends with ``values``); 1 for an empty or all-zero segment."""
    out = np.zeros(count)
    if len(values):
        ends = np.r_[starts[1:], len(values)]
        full = starts < ends
        out[full] = np.maximum.reduceat(values, starts[full])
    out[out == 0] = 1.0
    return out


def scaled(A: sp.spmatrix, r: np.ndarray, c: np.ndarray) -> sp.csc_matrix:
    """``diag(r) A diag(c)`` in CSC form."""
    A = sp.csc_matrix(A)
    return sp.csc_matrix((A.data * r[A.indices] * c[_outer(A)], A.indices, A.indptr),
                         shape=A.shape)


def _glibc_trim():
    try:
        import ctypes

        return ctypes.CDLL("libc.so.6").malloc_trim
    except (OSError, AttributeError):    # not glibc: nothing to do
        return None


_TRIM = _glibc_trim() if sys.platform.startswith("linux") else None


def _release_freed_memory() -> None:
    """Hand the heap's free pages back to the system before a factorisation (glibc's
    ``malloc_trim``; elsewhere nothing). SuperLU's factors are freed into the heap, which
    keeps them: on the refined ALE mesh at alpha = 0.9 the stiff start's 10.5M-nonzero
    factors left the process at 341 MB when the march's 5.5M ones were built on top (peak
    397 MB)."""
    if _TRIM is not None:
        _TRIM(0)


class ReducedProduct:
    """``K = Q J T`` (CSC) for fixed sparse ``Q`` and ``T`` and a ``J`` whose entries are
    given as data on fixed patterns: the pattern of ``K`` and the map from the data to its
    entries built once, so that each product is one gather and one sum,
    ``K_kl = sum_e Q_k,row(e) J_e T_col(e),l``, instead of two sparse products and a format
    conversion. Entries of ``K`` that vanish for the data at hand stay stored (the pattern
    does not change with the data, nor, on it, the factorisation's ordering).

    Parameters
    ----------
    Q, T
        The fixed factors (``Q``: ``m x N``, ``T``: ``N x n``).
    sources
        One per block of data: ``(rows, cols, entry)``, the row and column in ``J`` of each
        stored entry and which datum of the block it holds (a datum may fill several
        entries, and several data the same entry: they add).
    """

    def __init__(self, Q: sp.spmatrix, T: sp.spmatrix, sources):
        Qc, Tr = sp.csc_matrix(Q), sp.csr_matrix(T)
        m, n, N = Q.shape[0], T.shape[1], Q.shape[1]
        sources = [tuple(map(np.asarray, src)) for src in sources]
        ones = sum(sp.csr_matrix((np.ones(len(r)), (r, c)), shape=(N, N))
                   for r, c, _ in sources)          # the pattern, by sparse products once
        pattern = sp.csc_matrix(abs(Qc) @ ones @ abs(Tr))
        pattern.sort_indices()
        self.shape, self.nnz = (m, n), pattern.nnz
        self.indices, self.indptr = pattern.indices, pattern.indptr
        unique = _outer(pattern).astype(np.int64) * m + pattern.indices
        self.sizes = [int(np.max(entry, initial=-1)) + 1 for _, _, entry in sources]
        index = np.int32 if max(self.nnz, sum(self.sizes)) < 2**31 else np.int64
        slots, entries, weights, offset = [], [], [], 0
        for src, size in zip(sources, self.sizes, strict=True):
            row, col, entry, w = _spread(Qc, Tr, *src)
            slots.append(np.searchsorted(unique, col.astype(np.int64) * m + row).astype(index))
            entries.append((entry + offset).astype(index))
            weights.append(w)
            offset += size
        self.slot, self.entry = np.concatenate(slots), np.concatenate(entries)
        weight = np.concatenate(weights)
        self.weight = None if np.all(weight == 1) else weight

    def data(self, blocks) -> np.ndarray:
        """The stored entries of ``K`` for the data ``blocks`` (one array per source, each
        as long as the largest ``entry`` of its source plus one)."""
        if [len(b) for b in blocks] != self.sizes:
            raise ValueError(f"data of lengths {[len(b) for b in blocks]}, not {self.sizes}")
        values = np.concatenate([np.asarray(b, float) for b in blocks])[self.entry]
        if self.weight is not None:
            values *= self.weight
        return np.bincount(self.slot, values, minlength=self.nnz)

    def matrix(self, data: np.ndarray) -> sp.csc_matrix:
        """``K`` with the stored entries ``data`` (:meth:`data`, or sums of them)."""
        K = sp.csc_matrix((data, self.indices, self.indptr), shape=self.shape)
        K.has_sorted_indices = True
        return K


def _spread(Qc: sp.csc_matrix, Tr: sp.csr_matrix, rows, cols, entry):
    """For entries ``(rows, cols)`` of ``J``: every ``(k, l)`` of ``Q J T`` they reach,
    ``(k, l, entry, Q_k,row T_col,l)``."""
    na, nb = np.diff(Qc.indptr)[rows], np.diff(Tr.indptr)[cols]
    n = na * nb
    e = np.repeat(np.arange(len(rows)), n)
    i = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    ia, ib = np.divmod(i, nb[e])
    pa, pb = Qc.indptr[rows[e]] + ia, Tr.indptr[cols[e]] + ib
    return Qc.indices[pa], Tr.indices[pb], entry[e], Qc.data[pa] * Tr.data[pb]


class _SuperLUSolve:
    """``solve(b)`` by one SuperLU factorisation; ``det_sign()`` from the same factors.

    Starts with the first of :data:`STAGES` (``symmetric``, on the equilibrated matrix
    ``diag(r) A diag(c)``, so ``A^-1 b = c (M^-1 (r b))``) or the last (on ``A`` itself); a
    stage whose factorisation fails, or whose solve does not reach the relative residual
    :data:`FAST_TOL` in :data:`REFINE_STEPS` refinement steps, gives way to the next for
    good. The last stage's solves are not checked here (:class:`BorderedSolve` checks
    its own). The positive scalings leave the sign of the determinant alone.
    """

    def __init__(self, A: sp.csc_matrix, symmetric: bool):
        self.A, self.lu = A, None
        M, self.r, self.c = equilibrate(A) if symmetric else (A, None, None)
        self.stage = 0 if symmetric else len(STAGES) - 1
        self._factor(M)

    def _scaled(self) -> sp.csc_matrix:
        """The matrix that is factorised, ``diag(r) A diag(c)`` (or ``A``): rebuilt when a
        later stage needs it rather than kept beside the factors (at h = 0.04, 60 MB)."""
        return self.A if self.r is None else scaled(self.A, self.r, self.c)

    def _factor(self, M):
        self.lu = None                   # the old factors go before the new are built
        _release_freed_memory()
        while self.lu is None:
            _count[0] += 1
            try:
                self.lu = splu(M, **STAGES[self.stage])
            except RuntimeError as err:  # "Factor is exactly singular"
                if self.stage == len(STAGES) - 1:
                    raise ValueError(f"singular system: {err}") from err
                self.stage += 1

    def __call__(self, b):
        b = np.asarray(b)
        while self.stage < len(STAGES) - 1:
            x = _refined(lambda x: self.A @ x, self.raw, b)
            if x is not None:
                return x
            self.pivoted()
        return self.raw(b)

    def det_sign(self) -> int:
        """Sign of ``det A`` from the factors in use."""
        return _lu_sign(self.lu)

    def raw(self, b):
        """``A^-1 b`` by the factors in use, unchecked (for a caller that checks)."""
        b = np.asarray(b)
        if self.r is None:
            return self.lu.solve(b)
        scale = (slice(None),) + (None,) * (b.ndim - 1)
        return self.c[scale] * self.lu.solve(self.r[scale] * b)

    def pivoted(self) -> bool:
        """Go on to the next of :data:`STAGES`; ``False`` if at the last already."""
        if self.stage == len(STAGES) - 1:
            return False
        self.stage += 1
        self._factor(self._scaled())
        return True


class BorderedSolve:
    """``solve(rhs)`` for ``M = [[A, b], [c^T, d]]`` from the factors of ``A`` alone
    (block elimination, then refinement on ``M`` itself), and the sign of ``det M``.

    With ``x2 = A^-1 b`` and the Schur complement ``schur = d - c . x2``:
    ``z = (r2 - c . A^-1 r1) / schur``, ``x = A^-1 r1 - x2 z``, and ``det M = schur det A``. The
    factors of ``A`` keep its sparsity: a dense border in the matrix itself fills an LU
    (COLAMD on the bordered ALE matrix at h = 0.08: 27-80M nonzeros against 3-9M for ``A``).
    ``A`` is factorised as by :func:`factorize` with ``symmetric=True``, but its solves are
    checked only through ``M``: each solve is refined up to :data:`REFINE_STEPS` times and
    must reach a relative residual :data:`FAST_TOL` on ``M`` (next to a fold ``A`` alone is
    ill-conditioned where ``M`` is not); if it does not, again with each later stage of
    :data:`STAGES`, then ``ValueError`` (also for a zero ``s``).
    """

    def __init__(self, A: sp.spmatrix, b: np.ndarray, c: np.ndarray, d: float):
        self.A = sp.csc_matrix(A)
        self.b, self.c, self.d = np.asarray(b, float), np.asarray(c, float), float(d)
        self.lu = _SuperLUSolve(self.A, symmetric=True)
        self._schur()

    def rebordered(self, c: np.ndarray, d: float) -> BorderedSolve:
        """The same ``A`` and ``b`` with a new last row ``(c^T, d)``, on the same factors
        (no factorisation, no solve: ``x2 = A^-1 b`` is kept)."""
        new = copy.copy(self)
        new.c, new.d = np.asarray(c, float), float(d)
        new._complement()
        return new

    def _schur(self):
        self.x2 = self.lu.raw(self.b)
        self._complement()

    def _complement(self):
        self.s = self.d - self.c @ self.x2
        if not np.isfinite(self.s) or self.s == 0:
            raise ValueError("singular bordered system (zero Schur complement)")

    def raw(self, r):
        """``M^-1 r`` by block elimination on the factors in use, unchecked (for a caller
        that checks, e.g. a simplified Newton iteration judged by its residual)."""
        return self._eliminate(np.asarray(r, float))

    def _eliminate(self, r):
        x1 = self.lu.raw(r[:-1])
        z = (r[-1] - self.c @ x1) / self.s
        return np.r_[x1 - self.x2 * z, z]

    def _apply(self, x):
        return np.r_[self.A @ x[:-1] + self.b * x[-1], self.c @ x[:-1] + self.d * x[-1]]

    def __call__(self, r):
        r = np.asarray(r, float)
        while (x := _refined(self._apply, self._eliminate, r)) is None:
            if not self.lu.pivoted():
                raise ValueError("bordered solve did not reach its tolerance")
            self._schur()
        return x

    def det_sign(self) -> int:
        """Sign of ``det M = s det A``."""
        return int(np.sign(self.s)) * self.lu.det_sign()
