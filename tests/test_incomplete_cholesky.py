"""Incomplete-Cholesky CG (pressure.preconditioner: ic): the factor against exact
cases, the symmetry and definiteness of the preconditioner, its iteration counts
against Jacobi, its fallbacks, and the factor kept across steps (ic_reuse)."""

import numpy as np
import pytest
import scipy.sparse as sp

from mpsframe.pressure.cg import NumbaCG
from mpsframe.pressure.incomplete_cholesky import (IncompleteCholeskyCG, apply_factor, diagonal_positions,
                                                   incomplete_factor)
from tests.test_ppe_solvers import laplacian


def _factor(A, omega):
    A = A.tocsr()
    A.eliminate_zeros()  # the pattern is the nonzeros (scipy's kron stores some zeros)
    A.sort_indices()
    pos = diagonal_positions(A.indptr, A.indices)
    f, ok = incomplete_factor(A.indptr, A.indices, A.data, pos, omega)
    return A, pos, f, ok


def _inverse(A, pos, f):
    n = A.shape[0]
    out = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1.0
        z = np.zeros(n)
        apply_factor(A.indptr, A.indices, f, pos, 1.0 / f[pos], e, z)
        out[:, j] = z
    return out


@pytest.mark.parametrize("omega", [0.0, 0.97, 1.0])
def test_tridiagonal_factor_is_exact(omega):
    """A tridiagonal matrix has no fill: IC(0) = MIC(0) = the Cholesky factor, M = A."""
    n = 12
    A = sp.diags([-np.ones(n - 1), 2.5 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]).tocsr()
    A, pos, f, ok = _factor(A, omega)
    assert ok
    np.testing.assert_allclose(_inverse(A, pos, f), np.linalg.inv(A.toarray()), rtol=1e-12, atol=1e-14)
    x, its, res, info = IncompleteCholeskyCG(1e-12, 50, omega).solve(A, np.arange(n, dtype=float), A.diagonal(),
                                                                    None, None)
    assert info == 0 and its == 1 and res <= 1e-12


def test_ic0_hand_values_on_a_five_point_block():
    """IC(0) of the 2 x 2 grid Laplacian (4 unknowns, a 4-cycle: 0-1, 0-2, 1-3, 2-3) by hand."""
    A = laplacian(2, shift=2.0)  # diagonal 6, neighbours -1 (a 4-cycle)
    A, pos, f, ok = _factor(A, 0.0)
    assert ok
    d = f[pos]
    # u00 = 6; u11 = u22 = 6 - 1/6 (the fill l20 u01 at (2,1) is outside the pattern: dropped);
    # u33 = 6 - 1/u11 - 1/u22
    u11 = 6.0 - 1.0 / 6.0
    np.testing.assert_allclose(d, [6.0, u11, u11, 6.0 - 2.0 / u11], rtol=1e-14)
    # the dropped fill l10 u02 = (-1/6)(-1) enters u22 with omega = 1 (row sums kept)
    A, pos, f1, ok = _factor(A, 1.0)
    np.testing.assert_allclose(f1[pos][2], u11 - 1.0 / 6.0, rtol=1e-14)


def test_modified_factor_keeps_the_row_sums():
    """MIC(0): L U has the row sums of A (Gustafsson 1978), i.e. M 1 = A 1."""
    A = laplacian(8, shift=0.01)
    A, pos, f, ok = _factor(A, 1.0)
    assert ok
    M = np.linalg.inv(_inverse(A, pos, f))
    ones = np.ones(A.shape[0])
    np.testing.assert_allclose(M @ ones, A @ ones, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("omega", [0.0, 0.97])
def test_preconditioner_is_symmetric_positive_definite(omega):
    rng = np.random.default_rng(3)
    B = sp.random(40, 40, density=0.1, random_state=4)
    off = -abs(B + B.T)  # an M-matrix pattern, like the PPE's (non-positive off-diagonals)
    off.setdiag(0.0)
    A = (off + sp.diags(-np.asarray(off.sum(axis=1)).ravel() + rng.uniform(0.01, 1.0, 40))).tocsr()
    A.eliminate_zeros()
    A, pos, f, ok = _factor(A, omega)
    assert ok
    Mi = _inverse(A, pos, f)
    np.testing.assert_allclose(Mi, Mi.T, atol=1e-13 * abs(Mi).max())
    assert np.linalg.eigvalsh(0.5 * (Mi + Mi.T)).min() > 0.0


def test_far_fewer_iterations_than_jacobi_and_same_answer():
    A = laplacian(48)
    A.eliminate_zeros()
    b = np.random.default_rng(5).standard_normal(A.shape[0])
    xj, its_j, res_j, info_j = NumbaCG(1e-10, 5000).solve(A, b, A.diagonal(), None, None)
    counts = {}
    for omega in (0.0, 0.97):
        x, its, res, info = IncompleteCholeskyCG(1e-10, 5000, omega).solve(A, b, A.diagonal(), None, None)
        assert info == 0 and res <= 1e-10
        np.testing.assert_allclose(x, xj, rtol=1e-7, atol=1e-8 * abs(xj).max())
        counts[omega] = its
    assert info_j == 0
    # 48 x 48 grid: Jacobi ~150, IC(0) ~ a third, the relaxed modified factor ~ a sixth
    assert counts[0.0] < its_j / 2.5 and counts[0.97] < its_j / 4 and counts[0.97] < counts[0.0]


def test_unsorted_rows_with_the_diagonal_first_as_the_ppe_assembles_them():
    A = laplacian(10, shift=0.1).tocsr()
    A.eliminate_zeros()
    indptr, indices, data = A.indptr.copy(), A.indices.copy(), A.data.copy()
    for i in range(A.shape[0]):  # the PPE's layout: the diagonal first, neighbours after it in any order
        lo, hi = indptr[i], indptr[i + 1]
        cols, vals = indices[lo:hi], data[lo:hi]
        order = np.argsort(cols != i, kind="stable")[::1]
        order = np.concatenate([order[:1], order[1:][::-1]])
        indices[lo:hi], data[lo:hi] = cols[order], vals[order]
    B = sp.csr_matrix((data, indices, indptr), shape=A.shape)
    B.has_sorted_indices = False
    b = np.ones(A.shape[0])
    x, its, res, info = IncompleteCholeskyCG(1e-10, 500).solve(B, b, A.diagonal(), None, None)
    x2, its2, _, _ = IncompleteCholeskyCG(1e-10, 500).solve(A, b, A.diagonal(), None, None)
    assert info == 0 and res <= 1e-10 and its == its2
    np.testing.assert_allclose(x, x2, rtol=1e-12)


def test_a_non_positive_pivot_falls_back():
    """An indefinite matrix has no positive incomplete factor: the solver says so in
    ``fallbacks`` and CG then fails or converges on its own terms, never silently with ICCG."""
    A = sp.csr_matrix(np.array([[1.0, 2.0], [2.0, 1.0]]))
    s = IncompleteCholeskyCG(1e-10, 50)
    s.solve(A, np.array([1.0, 0.0]), A.diagonal(), None, None)
    assert s.fallbacks >= 1 and s.builds == 1


def test_reused_factor_is_kept_and_rebuilt_by_the_rule():
    from mpsframe.pressure.incomplete_cholesky import ReusedIncompleteCholeskyCG

    n = 20
    A = laplacian(n, 1e-3)
    A.eliminate_zeros()
    b = np.ones(n * n)
    key = np.arange(n * n)
    s = ReusedIncompleteCholeskyCG(1e-10, 1000, rebuild_ratio=1.5)
    assert s.fixed_size  # the system keeps one row per pressure target
    _, its0, res, info = s.solve(A, b, A.diagonal(), None, key)
    assert info == 0 and res <= 1e-10 and s.builds == 1
    # a slightly different matrix, same rows: the factor is kept, the tolerance still reached on it
    A2 = laplacian(n, 3e-3)
    A2.eliminate_zeros()
    x, its1, res, info = s.solve(A2, b, A2.diagonal(), None, key)
    assert info == 0 and res <= 1e-10 and s.builds == 1
    xj, _, _, _ = NumbaCG(1e-12, 5000).solve(A2, b, A2.diagonal(), None, key)
    np.testing.assert_allclose(x, xj, rtol=1e-7, atol=1e-8 * abs(xj).max())
    # other rows: refactored
    s.solve(A2, b, A2.diagonal(), None, key[::-1].copy())
    assert s.builds == 2
    # a matrix the old factor fits badly: the count rises past 1.5x, so the next solve refactors
    one_d = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
    bad = (A2 + 300.0 * sp.kron(sp.identity(n), one_d)).tocsr()
    bad.eliminate_zeros()
    _, its_bad, _, info = s.solve(bad, b, bad.diagonal(), None, key[::-1].copy())
    assert info == 0 and s.builds == 2 and its_bad > 1.5 * s._base
    _, its_new, _, info = s.solve(bad, b, bad.diagonal(), None, key[::-1].copy())
    assert info == 0 and s.builds == 3 and its_new < its_bad

