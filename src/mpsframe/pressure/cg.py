"""Conjugate-gradient solvers of the pressure Poisson equation behind one interface.

A solver takes the assembled SPD matrix of one step and returns the solution; it
may keep state between steps (a preconditioner built on an earlier matrix).
:func:`mpsframe.pressure.solvers.make_solver` picks the backend from
``pressure.preconditioner`` and ``pressure.cg_backend``; a new backend subclasses
:class:`CGSolver`.

Backends here: Jacobi or no preconditioner (scipy or the numba CG below) and
pyamg smoothed aggregation rebuilt every step; the reused hierarchy is in
:mod:`mpsframe.pressure.amg_reuse`.
"""

from __future__ import annotations

import time as _time

import numpy as np
from numba import get_num_threads, njit, prange


def import_pyamg():
    """The pyamg module, or None where the optional package is not installed."""
    try:
        import pyamg
    except ImportError:
        return None
    return pyamg


#: the sums of the gather loops may be reassociated (and fused into multiply-adds); NaN and
#: infinity keep their meaning, so the CG's breakdown tests still see them
SUM_FASTMATH = {"reassoc", "contract"}


@njit(cache=True, fastmath=SUM_FASTMATH)
def _csr_matvec(indptr, indices, data, x, out):
    """out = A x for the CSR matrix A (``indptr, indices, data``).

    The positions and columns are read as unsigned integers: numba then drops its
    negative-index wraparound from the inner loop, which lets the row sum run about
    twice as fast (measured on PPE matrices of 5,000 rows, 28 entries per row).
    """
    lo = np.uint64(indptr[0])
    for r in range(indptr.shape[0] - 1):
        hi = np.uint64(indptr[r + 1])
        s = 0.0
        q = lo
        while q < hi:
            s += data[q] * x[np.uint64(indices[q])]
            q += np.uint64(1)
        out[r] = s
        lo = hi


def _pcg(indptr, indices, data, inv_diag, b, x, tol, maxiter):
    """Preconditioned conjugate gradient for the SPD CSR matrix A, M = diag(inv_diag).

    Hestenes & Stiefel (1952), preconditioned form (e.g. Saad, Iterative Methods
    for Sparse Linear Systems, alg. 9.1). Solves A x = b in place from the initial
    guess ``x``; stops when ||b - A x|| <= tol ||b|| (the recursive residual, as
    scipy.sparse.linalg.cg does). Returns (iterations, converged).

    One source, compiled twice: :func:`pcg` (serial) and :func:`pcg_threaded` (every
    loop over the rows a ``prange``). The product has one site, A p, which is A x on
    the pass before the first iteration (p = x there), so both builds share every
    line; an iteration makes three passes over the rows (A p with p.Ap; x, r, r.r and
    r.z; p), so that the threaded build starts three parallel loops, not six.
    """
    n = b.shape[0]
    r = np.empty(n)
    ap = np.empty(n)
    p = x.copy()
    one = np.uint64(1)
    stop = 0.0
    rz = 0.0
    for it in range(maxiter + 1):
        pap = 0.0
        for row in prange(n):  # ap = A p and p.A p (unsigned indices: see _csr_matvec)
            s = 0.0
            q = np.uint64(indptr[row])
            hi = np.uint64(indptr[row + 1])
            while q < hi:
                s += data[q] * p[np.uint64(indices[q])]
                q += one
            ap[row] = s
            pap += p[row] * s
        rn = 0.0
        rz_new = 0.0
        if it == 0:  # r = b - A x, z = M^-1 r
            bn = 0.0
            for k in prange(n):
                rk = b[k] - ap[k]
                r[k] = rk
                bn += b[k] * b[k]
                rn += rk * rk
                rz_new += rk * rk * inv_diag[k]
            stop = tol * tol * bn
            if rn <= stop:
                return 0, True
        else:
            if pap <= 0.0:  # not positive definite (or breakdown)
                return it, False
            alpha = rz / pap
            for k in prange(n):
                x[k] += alpha * p[k]
                rk = r[k] - alpha * ap[k]
                r[k] = rk
                rn += rk * rk
                rz_new += rk * rk * inv_diag[k]
            if rn <= stop:
                return it, True
        beta = rz_new / rz if it > 0 else 0.0
        rz = rz_new
        for k in prange(n):  # p = z + beta p, z = M^-1 r never stored
            p[k] = r[k] * inv_diag[k] + beta * p[k]
    return maxiter, False


#: :func:`_pcg` compiled serial
pcg = njit(cache=True, fastmath=SUM_FASTMATH)(_pcg)
#: :func:`_pcg` compiled with threads (numba's parallel backend, ``NUMBA_NUM_THREADS``)
pcg_threaded = njit(cache=True, parallel=True, fastmath=SUM_FASTMATH)(_pcg)


class CGSolver:
    """Interface of a PPE solver: ``solve(A, b, diag, x0, key)`` for one step.

    ``A``: scipy CSR matrix (SPD), ``b``: right-hand side, ``diag``: the diagonal
    of A, ``x0``: initial guess or None, ``key``: the particle index of every row
    (a solver that keeps a preconditioner checks that the rows are the same).
    Returns (x, iterations, relative residual ||b - A x||/||b||, info), info 0 on
    convergence. ``setup_s`` (preconditioner set-up wall time [s]) and ``builds``
    (preconditioner builds) accumulate over the run.
    """

    #: the system passed to solve() has one row per pressure target, surface rows as identity rows
    fixed_size = False

    def __init__(self, tolerance: float, maxiter: int):
        self.tolerance = tolerance
        self.maxiter = maxiter
        self.setup_s = 0.0
        self.builds = 0

    def solve(self, A, b, diag, x0, key):
        m = b.shape[0]
        bn = float(np.linalg.norm(b))
        if bn == 0.0:
            return np.zeros(m), 0, 0.0, 0
        x, its, info = self._solve(A, b, diag, x0, key)
        res = float(np.linalg.norm(b - A @ x)) / bn
        return x, its, res, info

    def _solve(self, A, b, diag, x0, key):
        raise NotImplementedError

    def _scipy_cg(self, A, b, x0, M):
        """scipy.sparse.linalg.cg with preconditioner M; returns (x, iterations, info)."""
        from scipy.sparse.linalg import cg

        count = [0]

        def callback(xk):
            count[0] += 1

        x, info = cg(A, b, x0=x0, rtol=self.tolerance, atol=0.0, maxiter=self.maxiter, M=M, callback=callback)
        return x, count[0], info


class ScipyCG(CGSolver):
    """scipy.sparse.linalg.cg, Jacobi (M = diag(A)^-1) or no preconditioner."""

    def __init__(self, tolerance, maxiter, jacobi=True):
        super().__init__(tolerance, maxiter)
        self.jacobi = jacobi

    def _solve(self, A, b, diag, x0, key):
        from scipy.sparse.linalg import LinearOperator

        M = None
        if self.jacobi:
            inv = 1.0 / diag
            M = LinearOperator(A.shape, matvec=lambda v: inv * np.ravel(v), dtype=np.float64)
        return self._scipy_cg(A, b, x0, M)


class NumbaCG(CGSolver):
    """The same preconditioned CG compiled with numba, Jacobi or none: :func:`pcg` on one
    numba thread, :func:`pcg_threaded` when numba has more (``NUMBA_NUM_THREADS``)."""

    def __init__(self, tolerance, maxiter, jacobi=True):
        super().__init__(tolerance, maxiter)
        self.jacobi = jacobi

    def _solve(self, A, b, diag, x0, key):
        m = b.shape[0]
        x = np.zeros(m) if x0 is None else np.array(x0, dtype=np.float64)
        inv = 1.0 / diag if self.jacobi else np.ones(m)
        solve = pcg_threaded if get_num_threads() > 1 else pcg
        its, ok = solve(A.indptr, A.indices, A.data, inv, b, x, self.tolerance, self.maxiter)
        return x, its, 0 if ok else max(its, 1)


def amg_preconditioner(A):
    """pyamg smoothed-aggregation hierarchy of A as a V-cycle preconditioner.

    Smoothed aggregation (Vanek, Mandel & Brezina 1996) with pyamg's defaults for a
    symmetric matrix (symmetric Gauss-Seidel smoothing before and after): the
    V-cycle is a symmetric positive-definite operator, as CG needs.
    """
    pyamg = import_pyamg()
    A.sort_indices()
    return pyamg.smoothed_aggregation_solver(A, symmetry="symmetric").aspreconditioner(cycle="V")


class AMGRebuildCG(CGSolver):
    """scipy CG with a pyamg smoothed-aggregation V-cycle built on every step's matrix."""

    def _solve(self, A, b, diag, x0, key):
        t0 = _time.perf_counter()
        M = amg_preconditioner(A)
        self.setup_s += _time.perf_counter() - t0
        self.builds += 1
        return self._scipy_cg(A, b, x0, M)
