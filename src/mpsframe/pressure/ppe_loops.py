"""Matrix assembly of the pressure Poisson equation: a loop template (conventions of :mod:`mpsframe.operators.mps`; loaded with
:func:`mpsframe.operators.generate.load_loops`, never imported directly)."""

import numpy as np
from numba import njit, prange

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT
from mpsframe.operators.pairs import FLUID, WALL, sep3

#: fast-math flags of the parallel loops (see FASTMATH in :mod:`mpsframe.operators.mps`)
FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS


@njit(cache=True, parallel=True)
def ppe_matrix(pos, kind, start, index, rows, row_of, unknown, re, coef, period):
    """CSR matrix of the projection-MPS pressure Poisson equation (without the
    compressibility term and the floating-cluster correction, see pressure/ppe.py).

    For unknown i = rows[t] (row t) and every fluid or wall-layer neighbour j with
    r_ij < re (ghosts are not part of the system, Koshizuka et al. 1998):

        A_tt = coef sum_j w(r_ij, re)          (Dirichlet neighbours included)
        A_tu = -coef w(r_ij, re)               for j = rows[u] an unknown

    i.e. A p = -(1/rho) <lap p> with coef = 2d/(lambda n0 rho) [m kg-1]
    (Koshizuka & Oka 1996; mps-formulas.md section 4 item 5). Dirichlet
    neighbours (fluid/wall with row_of[j] = -1) have p = 0 and add nothing to
    the right-hand side. ``row_of`` maps particle -> row (-1 for not an unknown).
    A row t with ``unknown[t]`` False (a Dirichlet particle kept in a fixed-size
    system) gets its diagonal entry only, left 0 for the caller to set, and counts
    as touching a Dirichlet particle.

    One pass over the neighbours, in parallel over the rows: each row writes its
    entries into its own segment of a buffer sized by its neighbour count, and the
    segments are then packed into CSR arrays (a copy, no second distance pass).
    Every sum runs in the row's own neighbour order, so the matrix does not depend
    on the thread count.

    Returns (indptr int64, indices int32, data, diag, touches): the diagonal is
    the first entry of each row and is also returned in ``diag``; ``touches[t]``
    says whether row t has a Dirichlet neighbour with w > 0.
    """
    re2 = re * re
    m = rows.shape[0]
    bound = np.empty(m + 1, np.int64)
    bound[0] = 0
    for t in range(m):
        i = rows[t]
        bound[t + 1] = bound[t] + 1 + (start[i + 1] - start[i] if unknown[t] else 0)
    seg_indices = np.empty(bound[m], np.int32)
    seg_data = np.empty(bound[m])
    count = np.empty(m, np.int64)
    diag = np.empty(m)
    touches = np.zeros(m, np.bool_)
    for t in prange(m):
        i = rows[t]
        p = bound[t] + 1
        s = 0.0
        dirichlet = not unknown[t]
        last = start[i + 1] if unknown[t] else start[i]
        for q in range(start[i], last):
            j = index[q]
            kj = kind[j]
            if kj != FLUID and kj != WALL:
                continue
            x, y, z, r2 = sep3(pos, i, j, period)
            if r2 >= re2:
                continue
            w = weight(np.sqrt(r2), re)
            s += w
            u = row_of[j]
            if u >= 0:
                seg_indices[p] = u
                seg_data[p] = -coef * w
                p += 1
            elif w > 0.0:
                dirichlet = True
        seg_indices[bound[t]] = t
        seg_data[bound[t]] = coef * s
        diag[t] = coef * s
        touches[t] = dirichlet
        count[t] = p - bound[t]
    indptr = np.empty(m + 1, np.int64)
    indptr[0] = 0
    for t in range(m):
        indptr[t + 1] = indptr[t] + count[t]
    indices = np.empty(indptr[m], np.int32)
    data = np.empty(indptr[m])
    for t in prange(m):
        a = bound[t]
        b = indptr[t]
        for k in range(count[t]):
            indices[b + k] = seg_indices[a + k]
            data[b + k] = seg_data[a + k]
    return indptr, indices, data, diag, touches


# --------------------------------------------------------------------------- rheology
# Loops of the non-Newtonian viscosity models (mpsframe.viscosity.rheology).
