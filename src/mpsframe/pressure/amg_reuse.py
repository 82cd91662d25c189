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
fixed-size system, one row per pressure target, the free-surface (Dirichlet) targets
as identity rows d e_i with a zero right-hand side and empty columns, d the mean
diagonal of the unknowns; it is symmetric positive definite and its unknown block is
the matrix of the unknowns unchanged. The PPE assembles it directly
(:func:`mpsframe.pressure.ppe.assemble` with ``unknown``).
"""

from __future__ import annotations

import time as _time

import numpy as np

from mpsframe.pressure.cg import CGSolver, amg_preconditioner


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
