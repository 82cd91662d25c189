"""Incomplete-Cholesky conjugate gradient (ICCG) for the pressure Poisson equation.

The classic preconditioner of the MPS pressure equation (Koshizuka & Oka 1996 solve
it with ICCG): an incomplete factorisation A ~ U^T D^-1 U with the sparsity of A,
built in numba at every step (its cost is a few sparse products, far below a solve)
and applied by one forward and one backward substitution per CG iteration.

The factorisation is the IKJ form of the incomplete LU with no fill, ILU(0), which
for a symmetric matrix gives the incomplete Cholesky factor in LDL^T form
(U = D L^T). The *modified* variant (Gustafsson 1978) adds the fill it drops to the
diagonal, so that the factor keeps the row sums of A: for the Laplacian that lowers
the CG count from O(h^-1) to O(h^-1/2). ``omega`` blends the two (relaxed IC,
Axelsson & Lindskog 1986): 0 is IC(0), 1 is MIC(0); values just below 1 keep the
gain and stay clear of tiny pivots. The preconditioner is applied as
M^-1 = U^-1 D U^-T with D = diag(U), which is symmetric positive definite whenever
every pivot is positive, as CG needs; a factorisation with a non-positive pivot is
repeated with omega = 0, and if that fails too the solve falls back to Jacobi.

The factor of an earlier step's matrix is still an SPD preconditioner of the current
one (the argument of :mod:`mpsframe.pressure.amg_reuse`): :class:`ReusedIncompleteCholeskyCG`
keeps it across steps on the fixed-size system and rebuilds it by the same rule.

References: Meijerink & van der Vorst (1977), Math. Comp. 31:148-162 (IC(0));
Gustafsson (1978), BIT 18:142-156 (MIC); Saad, Iterative Methods for Sparse Linear
Systems, 2nd ed., sec. 10.3 (ILU(0), IKJ variant) and 10.3.5 (MILU).
"""

from __future__ import annotations

import time as _time

import numpy as np
from numba import njit

from mpsframe.pressure.amg_reuse import ReusedPreconditionerCG
from mpsframe.pressure.cg import SUM_FASTMATH, CGSolver, _csr_matvec, pcg


@njit(cache=True)
def diagonal_positions(indptr, indices):
    """Index in ``indices`` of the diagonal entry of every row (-1 where it is missing).

    The columns of every row must be sorted in increasing order.
    """
    n = indptr.shape[0] - 1
    out = np.full(n, -1, np.int64)
    for i in range(n):
        for q in range(indptr[i], indptr[i + 1]):
            if indices[q] == i:
                out[i] = q
                break
    return out


@njit(cache=True)
def incomplete_factor(indptr, indices, data, diag_pos, omega):
    """Relaxed incomplete LU with no fill, IKJ form, of a CSR matrix with sorted columns.

    Row i is eliminated with the rows k < i of its own pattern, in increasing k
    (Saad, alg. 10.4): l_ik = a_ik / u_kk, then a_ij -= l_ik u_kj for the j > k of
    row k's pattern that row i also has; the products that fall outside row i's
    pattern (the fill) are dropped and omega times their sum is taken off the
    pivot u_ii (omega = 1: MILU, the row sums of L U equal those of A).

    Returns
    -------
    factors : ndarray
        Same layout as ``data``: the multipliers l_ik below the diagonal, the
        diagonal and upper part of U on and above it.
    ok : bool
        False if a pivot was not positive (the factor cannot precondition CG).
    """
    n = indptr.shape[0] - 1
    f = data.copy()
    where = np.full(n, -1, np.int64)  # where[j]: position of column j in the row being eliminated
    one = np.uint64(1)
    for i in range(n):
        row_lo, row_hi = np.uint64(indptr[i]), np.uint64(indptr[i + 1])
        q = row_lo
        while q < row_hi:
            where[np.uint64(indices[q])] = q
            q += one
        dropped = 0.0
        q = row_lo
        while q < np.uint64(diag_pos[i]):
            k = np.uint64(indices[q])
            lik = f[q] / f[np.uint64(diag_pos[k])]
            f[q] = lik
            q2 = np.uint64(diag_pos[k]) + one
            k_hi = np.uint64(indptr[k + one])
            while q2 < k_hi:
                m = where[np.uint64(indices[q2])]
                if m >= 0:
                    f[np.uint64(m)] -= lik * f[q2]
                else:
                    dropped += lik * f[q2]
                q2 += one
            q += one
        f[diag_pos[i]] -= omega * dropped
        q = row_lo
        while q < row_hi:
            where[np.uint64(indices[q])] = -1
            q += one
        if not f[diag_pos[i]] > 1e-12 * abs(data[diag_pos[i]]):
            return f, False
    return f, True


@njit(cache=True, fastmath=SUM_FASTMATH)
def apply_factor(indptr, indices, f, diag_pos, inv_pivot, r, z):
    """z = M^-1 r with M = U^T D^-1 U (U: the diagonal and upper part of ``f``, D its diagonal;
    ``inv_pivot`` = 1 / D, computed once per solve).

    Forward substitution U^T y = r by columns of U^T (rows of U), then the
    backward substitution U z = D y; D y is the forward pass's reduced right-hand
    side itself, so the middle product costs nothing. Indices are read unsigned,
    as in :func:`mpsframe.pressure.cg._csr_matvec`.
    """
    n = indptr.shape[0] - 1
    w = r.copy()
    one = np.uint64(1)
    for i in range(n):
        yi = w[i] * inv_pivot[i]
        q = np.uint64(diag_pos[i]) + one
        hi = np.uint64(indptr[i + 1])
        while q < hi:
            w[np.uint64(indices[q])] -= f[q] * yi
            q += one
    for i in range(n - 1, -1, -1):
        s = w[i]
        q = np.uint64(diag_pos[i]) + one
        hi = np.uint64(indptr[i + 1])
        while q < hi:
            s -= f[q] * z[np.uint64(indices[q])]
            q += one
        z[i] = s * inv_pivot[i]


@njit(cache=True)
def iccg(indptr, indices, data, f_indptr, f_indices, f, diag_pos, b, x, tol, maxiter):
    """CG on A (``indptr, indices, data``) preconditioned with the incomplete factor ``f``
    (:func:`incomplete_factor`) of A or of another matrix of the same size
    (``f_indptr, f_indices, diag_pos``: that matrix's sorted pattern).

    The algorithm and stopping test of :func:`mpsframe.pressure.cg.pcg`
    (||b - A x|| <= tol ||b||, recursive residual); solves in place from ``x``.
    Returns (iterations, converged).
    """
    n = b.shape[0]
    r = np.empty(n)
    ap = np.empty(n)
    z = np.empty(n)
    inv_pivot = 1.0 / f[diag_pos]
    _csr_matvec(indptr, indices, data, x, ap)
    bn = 0.0
    rn = 0.0
    for k in range(n):
        r[k] = b[k] - ap[k]
        bn += b[k] * b[k]
        rn += r[k] * r[k]
    stop = tol * tol * bn
    if rn <= stop:
        return 0, True
    apply_factor(f_indptr, f_indices, f, diag_pos, inv_pivot, r, z)
    p = z.copy()
    rz = 0.0
    for k in range(n):
        rz += r[k] * z[k]
    for it in range(1, maxiter + 1):
        _csr_matvec(indptr, indices, data, p, ap)
        pap = 0.0
        for k in range(n):
            pap += p[k] * ap[k]
        if pap <= 0.0:
            return it, False
        alpha = rz / pap
        rn = 0.0
        for k in range(n):
            x[k] += alpha * p[k]
            r[k] -= alpha * ap[k]
            rn += r[k] * r[k]
        if rn <= stop:
            return it, True
        apply_factor(f_indptr, f_indices, f, diag_pos, inv_pivot, r, z)
        rz_new = 0.0
        for k in range(n):
            rz_new += r[k] * z[k]
        beta = rz_new / rz
        rz = rz_new
        for k in range(n):
            p[k] = z[k] + beta * p[k]
    return maxiter, False


class _IncompleteCholeskyPreconditioner:
    """The factor (``build``) and the solve with it (``cg``) that both IC solvers share;
    ``fallbacks`` counts the factors redone with omega = 0 and the solves done with
    Jacobi because no positive factor exists."""

    def _init_factor(self, omega):
        self.omega = omega
        self.fallbacks = 0

    def build(self, A):
        """(sorted pattern indptr, indices, factor, diagonal positions) of A, or None."""
        A = A if A.has_sorted_indices else A.sorted_indices()
        pos = diagonal_positions(A.indptr, A.indices)
        if (pos < 0).any():
            return None
        f, ok = incomplete_factor(A.indptr, A.indices, A.data, pos, self.omega)
        if not ok and self.omega != 0.0:
            self.fallbacks += 1
            f, ok = incomplete_factor(A.indptr, A.indices, A.data, pos, 0.0)
        return (A.indptr.copy(), A.indices.copy(), f, pos) if ok else None

    def cg(self, M, A, b, x0):
        x = np.zeros(b.shape[0]) if x0 is None else np.array(x0, dtype=np.float64)
        if M is None:  # no positive incomplete factor: the robust fallback
            self.fallbacks += 1
            its, ok = pcg(A.indptr, A.indices, A.data, 1.0 / A.diagonal(), b, x, self.tolerance, self.maxiter)
        else:
            indptr, indices, f, pos = M
            its, ok = iccg(A.indptr, A.indices, A.data, indptr, indices, f, pos, b, x, self.tolerance, self.maxiter)
        return x, its, 0 if ok else max(its, 1)


class IncompleteCholeskyCG(_IncompleteCholeskyPreconditioner, CGSolver):
    """ICCG in numba: a (relaxed, modified) incomplete-Cholesky factor built every step.

    ``omega``: 0 = IC(0), 1 = MIC(0). ``setup_s`` accumulates the factorisation
    time, ``builds`` the factorisations, ``fallbacks`` the solves that had to use
    omega = 0 or Jacobi because a pivot was not positive.
    """

    def __init__(self, tolerance, maxiter, omega=0.97):
        super().__init__(tolerance, maxiter)
        self._init_factor(omega)

    def _solve(self, A, b, diag, x0, key):
        t0 = _time.perf_counter()
        M = self.build(A)
        self.setup_s += _time.perf_counter() - t0
        self.builds += 1
        return self.cg(M, A, b, x0)


class ReusedIncompleteCholeskyCG(_IncompleteCholeskyPreconditioner, ReusedPreconditionerCG):
    """ICCG with the incomplete factor kept across steps (the rule of
    :class:`~mpsframe.pressure.amg_reuse.ReusedPreconditionerCG`, on the fixed-size system).

    A matrix with no positive factor is solved with Jacobi CG (``fallbacks`` counts it).
    """

    def __init__(self, tolerance, maxiter, omega=0.97, rebuild_ratio=1.5):
        super().__init__(tolerance, maxiter, rebuild_ratio)
        self._init_factor(omega)
