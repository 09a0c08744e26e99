"""Sparse direct solves: the symmetric-ordering path and its fallback."""

import numpy as np
import pytest
import scipy.sparse as sp

from skfsi.linalg import STAGES, ReducedProduct, _parity, factorize


def _saddle(n, seed=0):
    """A Stokes-like saddle-point matrix [[A, B^T], [B, 0]] with a zero diagonal block."""
    rng = np.random.default_rng(seed)
    A = sp.diags([-1.0, 2.5, -1.0], [-1, 0, 1], shape=(n, n))
    B = sp.random(n // 3, n, density=0.2, random_state=seed) + sp.eye(n // 3, n)
    return sp.bmat([[A, B.T], [B, None]]).tocsc(), rng.standard_normal(n + n // 3)


def test_solves_a_saddle_point_system_to_round_off():
    """Independent route (the residual): a saddle-point system solved to round-off."""
    M, b = _saddle(60)
    x = factorize(M, symmetric=True)(b)
    assert np.linalg.norm(M @ x - b) < 1e-12 * np.linalg.norm(b)


def test_a_rejected_fast_solve_falls_back_to_the_pivoted_one(monkeypatch):
    """Independent route (the residual of the answer): when the residual check rejects the
    unpivoted solve and the threshold-pivoted one, COLAMD with partial pivoting gives the
    answer (forced here by a negative tolerance)."""
    import skfsi.linalg as linalg

    monkeypatch.setattr(linalg, "FAST_TOL", -1.0)
    M = sp.csc_matrix(np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 2.0], [0.0, 2.0, 1.0]]))
    b = np.array([1.0, 2.0, 3.0])
    solve = factorize(M, symmetric=True)
    assert solve(b) == pytest.approx(np.linalg.solve(M.toarray(), b))
    assert solve(2 * b) == pytest.approx(2 * np.linalg.solve(M.toarray(), b))
    assert solve.stage == len(STAGES) - 1 and not solve.pivoted()


def test_tiny_diagonal_pivots_are_passed_over_in_the_first_stage():
    """Independent route (the residual of the answer): diagonal pivots of 1e-15 in a dense random
    matrix: the first stage's threshold takes an off-diagonal pivot there and its solve passes
    the residual check."""
    A = np.random.default_rng(0).standard_normal((50, 50))
    np.fill_diagonal(A, 1e-15)
    solve = factorize(sp.csc_matrix(A), symmetric=True)
    x = solve(np.ones(50))
    assert solve.stage == 0 and np.abs(A @ x - 1).max() < 1e-12


def test_equilibration_scales_every_row_and_column_to_unit_size():
    """Consistency check: Ruiz's sweeps on a saddle-point matrix whose rows and columns span 12
    orders of magnitude: every row's and column's largest entry ends within 1e-2 of 1, the
    scalings reproduce the matrix, and the solve through them is exact to round-off
    (consistency)."""
    from skfsi.linalg import equilibrate

    M, b = _saddle(90)
    rng = np.random.default_rng(2)
    D1, D2 = (sp.diags(10.0 ** rng.uniform(-3, 3, M.shape[0])) for _ in range(2))
    A = sp.csc_matrix(D1 @ M @ D2)
    S, r, c = equilibrate(A, sweeps=20)
    assert np.abs(abs(S).max(axis=1).toarray() - 1).max() < 1e-2
    assert np.abs(abs(S).max(axis=0).toarray() - 1).max() < 1e-2
    assert abs(sp.diags(1 / r) @ S @ sp.diags(1 / c) - A).max() <= 1e-12 * abs(A).max()
    solve = factorize(A, symmetric=True)
    x = solve(b)
    assert solve.stage == 0
    assert np.linalg.norm(A @ x - b) < 1e-10 * np.linalg.norm(b)


def test_equilibration_is_ruiz_iteration_on_the_dense_matrix():
    """Independent route: three of Ruiz's sweeps written densely (every row and column
    divided by the square root of its largest entry, an empty one left alone) give the
    sparse sweeps' scalings to round-off, on a matrix with an empty row and column."""
    from skfsi.linalg import equilibrate

    rng = np.random.default_rng(5)
    A = sp.random(60, 50, 0.1, random_state=3, format="lil")
    A[7, :], A[:, 11] = 0, 0
    A = sp.csc_matrix(sp.diags(10.0 ** rng.uniform(-4, 4, 60)) @ sp.csc_matrix(A))
    A.eliminate_zeros()
    D, r, c = abs(A.toarray()), np.ones(60), np.ones(50)
    for _ in range(3):
        dr, dc = np.sqrt(D.max(axis=1)), np.sqrt(D.max(axis=0))
        dr[dr == 0], dc[dc == 0] = 1, 1
        D, r, c = D / dr[:, None] / dc[None, :], r / dr, c / dc
    S, r_s, c_s = equilibrate(A)
    assert np.allclose(r_s, r, rtol=1e-13, atol=0) and np.allclose(c_s, c, rtol=1e-13, atol=0)
    assert np.allclose(abs(S.toarray()), D, rtol=1e-13, atol=0)


def test_several_right_hand_sides_and_singular_matrices():
    """Consistency check: several right-hand sides at once; a singular matrix is refused."""
    M, b = _saddle(30, seed=1)
    X = factorize(M, symmetric=True)(np.column_stack([b, 2 * b]))
    assert np.allclose(X[:, 1], 2 * X[:, 0])
    with pytest.raises(ValueError, match="singular"):
        factorize(sp.csc_matrix(np.array([[1.0, 1.0], [1.0, 1.0]])), symmetric=True)(np.ones(2))


@pytest.mark.parametrize("stage", range(len(STAGES)))
def test_det_sign_against_numpy(stage):
    """Independent route (numpy's determinant): the sign of the determinant from the sparse LU
    (pivots and both permutations), from the factors of each stage; saddle-point matrices too."""
    rng = np.random.default_rng(0)
    mats = [rng.standard_normal((n, n)) + 0.1 * np.eye(n) for n in (5, 30, 200) for _ in range(4)]
    mats += [_saddle(n, seed)[0].toarray() for n in (30, 60) for seed in range(3)]
    signs = {int(np.sign(np.linalg.det(A))) for A in mats}
    assert signs == {-1, 1}
    for A in mats:
        lu = factorize(sp.csc_matrix(A), symmetric=True)
        for _ in range(stage):
            lu.pivoted()
        assert lu.det_sign() == int(np.sign(np.linalg.det(A)))


@pytest.mark.parametrize("stage", range(len(STAGES)))
def test_the_pivots_read_in_place_are_scipys(stage):
    """Independent route (scipy's SuperLU): ``diag U`` read from SuperLU's supernodes without
    copying the factors is the diagonal of SciPy's own copy of ``U``, bit for bit (independent
    route: SciPy's conversion), on sparse, dense and saddle-point matrices of every stage; the
    read path is the one taken (not the fallback)."""
    from scipy.sparse.linalg import splu

    from skfsi.linalg import _diagonal_in_place

    mats = [sp.random(n, n, density=min(1.0, 5 / n), random_state=n) + 0.3 * sp.eye(n)
            for n in (1, 7, 60, 2000)]
    mats += [sp.csc_matrix(np.random.default_rng(1).standard_normal((40, 40))),
             _saddle(90, seed=2)[0]]
    for A in mats:
        lu = splu(sp.csc_matrix(A), **STAGES[stage])
        d = _diagonal_in_place(lu)
        assert d is not None and np.array_equal(d, lu.U.diagonal())


def test_bordered_solve_against_the_assembled_matrix():
    """Independent route (the assembled matrix): block elimination on the factors of ``A`` solves
    ``[[A, b], [c^T, d]]`` to round-off and gives the sign of its determinant; a zero Schur
    complement is refused."""
    from skfsi.linalg import BorderedSolve

    rng = np.random.default_rng(3)
    A, _ = _saddle(60, seed=2)
    n = A.shape[0]
    for _ in range(4):
        b, c = rng.standard_normal(n), rng.standard_normal(n)
        d = rng.standard_normal()
        M = np.block([[A.toarray(), b[:, None]], [c[None, :], np.array([[d]])]])
        rhs = rng.standard_normal(n + 1)
        B = BorderedSolve(A, b, c, d)
        assert np.linalg.norm(M @ B(rhs) - rhs) < 1e-10 * np.linalg.norm(rhs)
        assert B.det_sign() == int(np.sign(np.linalg.det(M)))
    with pytest.raises(ValueError, match="singular"):
        BorderedSolve(sp.identity(3, format="csc"), np.ones(3), np.ones(3), 3.0)


def test_a_new_border_row_on_the_same_factors():
    """Independent route (the assembled matrix): ``rebordered(c, d)`` (the arclength's chord
    step) solves the matrix with the new last row, to round-off, without touching the
    original."""
    from skfsi.linalg import BorderedSolve

    rng = np.random.default_rng(5)
    A, _ = _saddle(60, seed=4)
    n = A.shape[0]
    b, c, c2 = rng.standard_normal(n), rng.standard_normal(n), rng.standard_normal(n)
    B = BorderedSolve(A, b, c, 0.3)
    B2 = B.rebordered(c2, -1.2)
    M2 = np.block([[A.toarray(), b[:, None]], [c2[None, :], np.array([[-1.2]])]])
    rhs = rng.standard_normal(n + 1)
    assert np.linalg.norm(M2 @ B2(rhs) - rhs) < 1e-10 * np.linalg.norm(rhs)
    assert B2.det_sign() == int(np.sign(np.linalg.det(M2)))
    M = np.block([[A.toarray(), b[:, None]], [c[None, :], np.array([[0.3]])]])
    assert np.linalg.norm(M @ B(rhs) - rhs) < 1e-10 * np.linalg.norm(rhs)


def test_parity_against_the_permutation_matrix():
    """Independent route (numpy's determinant of the permutation matrix): the parity of a
    permutation."""
    rng = np.random.default_rng(3)
    for n in (1, 2, 3, 6, 9):
        for _ in range(20):
            perm = rng.permutation(n)
            assert _parity(perm) == round(np.linalg.det(np.eye(n)[perm]))


def test_the_reduced_product_is_q_j_t():
    """Independent route (the sparse products): ``ReducedProduct`` against ``Q @ J @ T``, ``J`` from
    two blocks of data on fixed patterns (one datum filling two entries, two data one entry), ``Q``
    summing rows, ``T`` dropping and merging columns, weights other than one; a datum that vanishes
    keeps its entry stored."""
    rng = np.random.default_rng(3)
    N, m, n = 30, 20, 18
    Q = sp.random(m, N, density=0.08, random_state=1) + sp.eye(m, N)
    T = sp.random(N, n, density=0.06, random_state=2) + sp.eye(N, n)
    sources, blocks = [], []
    for _ in range(2):
        rows, cols = rng.integers(0, N, 60), rng.integers(0, N, 60)
        entry = np.r_[np.arange(50), rng.integers(0, 50, 10)]
        sources.append((rows, cols, entry))
        blocks.append(rng.standard_normal(50))
    blocks[0][0] = 0.0
    product = ReducedProduct(Q, T, sources)
    J = sum(sp.csr_matrix((b[e], (r, c)), shape=(N, N))
            for (r, c, e), b in zip(sources, blocks, strict=True))
    K = product.matrix(product.data(blocks))
    assert abs(K - Q @ J @ T).max() < 1e-14
    assert K.nnz == product.nnz >= (Q @ J @ T).nnz
    again = product.matrix(product.data([2 * b for b in blocks]))
    assert (again.indices == K.indices).all() and abs(again - 2 * K).max() < 1e-14
