"""Matrix assembly of the pressure Poisson equation: a loop template (conventions of :mod:`mpsframe.operators.mps`; loaded with
:func:`mpsframe.operators.generate.load_loops`, never imported directly)."""

import numpy as np
from numba import njit

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT
from mpsframe.operators.pairs import FLUID, WALL, sep

#: fast-math flags of the parallel loops (see FASTMATH in :mod:`mpsframe.operators.mps`)
FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS


@njit(cache=True)
def ppe_matrix(pos, kind, start, index, rows, row_of, re, coef, period):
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

    Returns (indptr int64, indices int32, data, diag, touches): the diagonal is
    the first entry of each row and is also returned in ``diag``; ``touches[t]``
    says whether row t has a Dirichlet neighbour with w > 0.
    """
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    m = rows.shape[0]
    indptr = np.empty(m + 1, np.int64)
    indptr[0] = 0
    for t in range(m):
        i = rows[t]
        c = 1
        for q in range(start[i], start[i + 1]):
            j = index[q]
            if row_of[j] >= 0 and sep(pos, i, j, period, dx) < re2:
                c += 1
        indptr[t + 1] = indptr[t] + c
    nnz = indptr[m]
    indices = np.empty(nnz, np.int32)
    data = np.empty(nnz)
    diag = np.empty(m)
    touches = np.zeros(m, np.bool_)
    for t in range(m):
        i = rows[t]
        p = indptr[t]
        indices[p] = t
        p += 1
        s = 0.0
        for q in range(start[i], start[i + 1]):
            j = index[q]
            kj = kind[j]
            if kj != FLUID and kj != WALL:
                continue
            r2 = sep(pos, i, j, period, dx)
            if r2 >= re2:
                continue
            w = weight(np.sqrt(r2), re)
            s += w
            u = row_of[j]
            if u >= 0:
                indices[p] = u
                data[p] = -coef * w
                p += 1
            elif w > 0.0:
                touches[t] = True
        diag[t] = coef * s
        data[indptr[t]] = coef * s
    return indptr, indices, data, diag, touches


# --------------------------------------------------------------------------- rheology
# Loops of the non-Newtonian viscosity models (mpsframe.viscosity.rheology).
