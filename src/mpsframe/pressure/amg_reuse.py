"""AMG-preconditioned CG with the hierarchy reused across time steps.

Building a smoothed-aggregation hierarchy costs several CG solves' worth of time,
while the PPE matrix changes little from one step to the next (the particles move
a fraction of a spacing). :class:`AMGReuseCG` keeps the hierarchy of an earlier
step's matrix and rebuilds it only when CG needs clearly more iterations than just
after the last build, or when the rows of the system changed.

Why a stale preconditioner is still correct: preconditioned CG converges to the
solution of A x = b for ANY fixed symmetric positive-definite preconditioner M
(Saad, Iterative Methods for Sparse Linear Systems, 2nd ed., sec. 9.2); M only sets
the rate, through the condition number of M^-1 A. The V-cycle of a hierarchy built
on an earlier SPD matrix A_old, with symmetric Gauss-Seidel smoothing before and
after, is such an operator (it is a convergent symmetric iteration for A_old, hence
SPD), independent of the current A. The stopping test ||b - A x|| <= tol ||b|| is on
the current matrix, so the answer has the same accuracy as with a fresh
preconditioner. What M needs is the system's size and row order: hence the
fixed-size system of :func:`fixed_size_system`.
"""

from __future__ import annotations

import time as _time

import numpy as np
from numba import njit

from mpsframe.pressure.cg import CGSolver, amg_preconditioner


@njit(cache=True)
def _embed(indptr, indices, data, pos, m_full, identity):
    """CSR arrays of the reduced matrix placed at rows/columns ``pos`` of an
    m_full x m_full matrix whose other rows are ``identity`` * e_i."""
    m = pos.shape[0]
    is_row = np.full(m_full, -1, np.int64)
    for t in range(m):
        is_row[pos[t]] = t
    nnz = indptr[m] + (m_full - m)
    out_ptr = np.empty(m_full + 1, np.int64)
    out_idx = np.empty(nnz, np.int32)
    out_dat = np.empty(nnz)
    out_ptr[0] = 0
    q = 0
    for r in range(m_full):
        t = is_row[r]
        if t < 0:
            out_idx[q] = r
            out_dat[q] = identity
            q += 1
        else:
            for p in range(indptr[t], indptr[t + 1]):
                out_idx[q] = pos[indices[p]]
                out_dat[q] = data[p]
                q += 1
        out_ptr[r + 1] = q
    return out_ptr, out_idx, out_dat


def fixed_size_system(A, diag, b, x0, pos, m_full):
    """The PPE of the unknowns embedded in a system with one row per pressure target.

    ``pos[t]``: the target index of unknown t (increasing). The free-surface
    (Dirichlet) targets become identity rows d e_i with right-hand side 0 (the
    system is solved for p - p_s, zero there), d = the mean diagonal of the unknowns
    so that those rows do not widen the spectrum; their columns are empty, so the
    matrix stays symmetric positive definite and its unknown block is A unchanged:
    the solution on the unknowns is that of A x = b, and the norms of b and of the
    residual are the same. Returns (A_full, diag_full, b_full, x0_full).
    """
    import scipy.sparse as sp

    identity = float(diag.mean()) if diag.shape[0] else 1.0
    ptr, idx, dat = _embed(A.indptr, A.indices, A.data, pos, m_full, identity)
    A_full = sp.csr_matrix((dat, idx, ptr), shape=(m_full, m_full))
    diag_full = np.full(m_full, identity)
    diag_full[pos] = diag
    b_full = np.zeros(m_full)
    b_full[pos] = b
    x0_full = None
    if x0 is not None:
        x0_full = np.zeros(m_full)
        x0_full[pos] = x0
    return A_full, diag_full, b_full, x0_full


class ReusedPreconditionerCG(CGSolver):
    """CG with a preconditioner kept across steps, rebuilt by a rule (any SPD preconditioner).

    The preconditioner is (re)built on the current matrix when there is none, when
    the rows of the system (``key``: the particle of every row) differ from those it
    was built for, or when the previous solve took more than ``rebuild_ratio`` times
    the iterations of the first solve after the last build. A solve with a stale
    preconditioner that does not converge is repeated once with a fresh one.
    Subclasses give ``build(A)`` (the preconditioner of A) and
    ``cg(M, A, b, x0)`` (the solve with it: x, iterations, info).
    """

    fixed_size = True

    def __init__(self, tolerance, maxiter, rebuild_ratio=1.5):
        super().__init__(tolerance, maxiter)
        self.rebuild_ratio = rebuild_ratio
        self._M = None
        self._key = None
        self._base = None  # iterations of the first solve after the last build
        self._last = 0

    def build(self, A):
        raise NotImplementedError

    def cg(self, M, A, b, x0):
        raise NotImplementedError

    def _stale(self, key):
        if self._M is None or self._key is None or not np.array_equal(self._key, key):
            return True
        return self._base is not None and self._last > self.rebuild_ratio * max(self._base, 1)

    def _build(self, A, key):
        t0 = _time.perf_counter()
        self._M = self.build(A)
        self.setup_s += _time.perf_counter() - t0
        self.builds += 1
        self._key = key.copy()
        self._base = None

    def _solve(self, A, b, diag, x0, key):
        fresh = self._stale(key)
        if fresh:
            self._build(A, key)
        x, its, info = self.cg(self._M, A, b, x0)
        last = its
        if info != 0 and not fresh:
            self._build(A, key)
            x, last, info = self.cg(self._M, A, b, x0)
            its += last
            fresh = True
        if fresh:
            self._base = last
        self._last = last
        return x, its, info


class AMGReuseCG(ReusedPreconditionerCG):
    """CG with a pyamg smoothed-aggregation V-cycle kept across steps (the rule of
    :class:`ReusedPreconditionerCG`)."""

    def build(self, A):
        return amg_preconditioner(A)

    def cg(self, M, A, b, x0):
        return self._scipy_cg(A, b, x0, M)
