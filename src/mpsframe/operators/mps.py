"""The core MPS operator loops (template; specialised per kernel by :mod:`.generate`).

The number density (and the surface asymmetry), and the gradient, divergence and
Laplacian operators of Koshizuka & Oka (1996) that any component may use. Each
component's own loops live beside it (``viscosity/loops.py``,
``stabilisation/*_loops.py``, ``pressure/*_loops.py``, ``boundaries/wall_loops.py``),
in templates specialised the same way (:func:`.generate.load_loops`).

Loops that take ``end`` visit index[start[i]:end[i]]: pass ``nl.short_end`` for the
short radius (neighbours within re + skin come first in each row) or
``nl.start[1:]`` for the whole row.

Notation (shared/reference/mps-formulas.md section 2): r_ij = r_j - r_i,
r = |r_ij|, w = weight(r, re), d the dimension, n0 and lambda the lattice
constants. Every loop runs over ``targets`` (indices of the particles that need
the result) and over the CSR neighbour list (``start``, ``index``), skipping
pairs with r >= re. ``period[k] > 0`` applies the minimum image along axis k.

Do not import this module directly: the line marked KERNEL-IMPORT is replaced
by the chosen kernel's import when the module is generated.
"""

import numpy as np
from numba import njit, prange

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT
from mpsframe.operators.pairs import p_hat, sep, sep3

#: LLVM fast-math flags of the parallel neighbour loops (the per-step hot loops). They
#: let LLVM reassociate the neighbour sums and replace divisions by loop-invariant
#: values with multiplications, which is what vectorises those loops (AVX2 gathers,
#: 2-3x faster); results change at round-off level (about 1e-15 relative per pass).
#: No ``nnan``/``ninf``: NaN and Inf propagate as in IEEE arithmetic, so the failure
#: checks still see them. ``MPSFRAME_FASTMATH=0`` generates the module with strict
#: IEEE loops instead (see :mod:`.generate`). Serial loops (matrix assembly, tests'
#: reference operators) are always strict.
FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def number_density(pos, start, end, index, targets, re, period, out):
    """n_i = sum_{j != i} w(r_ij, re)  (Koshizuka & Oka 1996)."""
    re2 = re * re
    for t in prange(targets.shape[0]):
        i = targets[t]
        s = 0.0
        for m in range(start[i], end[i]):
            x, y, z, r2 = sep3(pos, i, index[m], period)
            if r2 < re2:
                s += weight(np.sqrt(r2), re)
        out[i] = s


@njit(cache=True)
def gradient(pos, start, index, targets, phi, re, n0, period, out):
    """<grad phi>_i = (d/n0) sum_j (phi_j - phi_i) r_ij w / r**2."""
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    c = d / n0
    for t in range(targets.shape[0]):
        i = targets[t]
        for k in range(d):
            out[i, k] = 0.0
        for m in range(start[i], start[i + 1]):
            j = index[m]
            r2 = sep(pos, i, j, period, dx)
            if r2 < re2:
                f = c * (phi[j] - phi[i]) * weight(np.sqrt(r2), re) / r2
                for k in range(d):
                    out[i, k] += f * dx[k]


@njit(cache=True)
def divergence(pos, start, index, targets, u, re, n0, period, out):
    """<div u>_i = (d/n0) sum_j (u_j - u_i).r_ij w / r**2."""
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    c = d / n0
    for t in range(targets.shape[0]):
        i = targets[t]
        s = 0.0
        for m in range(start[i], start[i + 1]):
            j = index[m]
            r2 = sep(pos, i, j, period, dx)
            if r2 < re2:
                dot = 0.0
                for k in range(d):
                    dot += (u[j, k] - u[i, k]) * dx[k]
                s += dot * weight(np.sqrt(r2), re) / r2
        out[i] = c * s


@njit(cache=True)
def laplacian(pos, start, index, targets, phi, re, n0, lam, period, out):
    """<lap phi>_i = (2d/(lambda n0)) sum_j (phi_j - phi_i) w(r, re_lap)."""
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    c = 2.0 * d / (lam * n0)
    for t in range(targets.shape[0]):
        i = targets[t]
        s = 0.0
        for m in range(start[i], start[i + 1]):
            j = index[m]
            r2 = sep(pos, i, j, period, dx)
            if r2 < re2:
                s += (phi[j] - phi[i]) * weight(np.sqrt(r2), re)
        out[i] = c * s


@njit(cache=True)
def min_neighbor_pressure(pos, start, index, targets, p, re, period, out):
    """p_hat_i = min(p_i, min_j p_j) over neighbours within re (Koshizuka et al. 1998)."""
    re2 = re * re
    for t in range(targets.shape[0]):
        i = targets[t]
        out[i] = p_hat(pos, i, start[i], start[i + 1], index, p, re2, period)


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def number_density_asymmetry(pos, start, end, index, targets, re, n0, l0, period, n_out, a_out):
    """n_i (as :func:`number_density`) and, in the same neighbour pass, the
    neighbourhood asymmetry a_i = |sum_j r_ij w(r_ij, re)| / (n0 l0) [spacings].

    a_i is zero for a complete (symmetric) neighbourhood and of order 0.3-0.5 at a
    free surface: a second free-surface criterion beside n_i < beta n0, which is
    fooled where dry wall particles fill a surface particle's neighbourhood (after
    the auxiliary criterion of Khayyer, Gotoh & Shao 2009).
    """
    re2 = re * re
    for t in prange(targets.shape[0]):
        i = targets[t]
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        nsum = 0.0
        for m in range(start[i], end[i]):
            x, y, z, r2 = sep3(pos, i, index[m], period)
            if r2 < re2:
                w = weight(np.sqrt(r2), re)
                nsum += w
                s0 += x * w
                s1 += y * w
                s2 += z * w
        n_out[i] = nsum
        a_out[i] = np.sqrt(s0 * s0 + s1 * s1 + s2 * s2) / (n0 * l0)
