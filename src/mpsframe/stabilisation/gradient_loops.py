"""Neighbour loops of the pressure-gradient forms: a loop template (conventions of :mod:`mpsframe.operators.mps`; loaded with
:func:`mpsframe.operators.generate.load_loops`, never imported directly)."""

import numpy as np
from numba import njit, prange

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT
from mpsframe.operators.pairs import p_hat, sep3

#: fast-math flags of the parallel loops (see FASTMATH in :mod:`mpsframe.operators.mps`)
FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def pressure_gradient(pos, start, end, index, targets, p, p_hat, form, re, n0, period, out):
    """<grad p>_i = (d/n0) sum_j P_ij r_ij w / r**2 with the numerator P_ij chosen by ``form``.

    form 0: p_j - p_hat_i (Koshizuka et al. 1998);
    form 1: p_j + p_i (symmetric; Oochi et al. 2010).
    """
    d = pos.shape[1]
    re2 = re * re
    c = d / n0
    for t in prange(targets.shape[0]):
        i = targets[t]
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            x, y, z, r2 = sep3(pos, i, j, period)
            if r2 < re2:
                num = p[j] - p_hat[i] if form == 0 else p[j] + p[i]
                f = c * num * weight(np.sqrt(r2), re) / r2
                g0 += f * x
                g1 += f * y
                g2 += f * z
        out[i, 0] = g0
        out[i, 1] = g1
        if d == 3:
            out[i, 2] = g2


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def pressure_gradient_difference(pos, start, end, index, targets, p, re, n0, period, out):
    """<grad p>_i with the numerator p_j - p_hat_i and p_hat_i = min(p_i, p_j within re)
    computed in the same call (Koshizuka et al. 1998): two sweeps over i's neighbours
    while they are in cache, instead of a separate p_hat pass over all particles. The
    p_hat sweep (:func:`_p_hat`) is scalar; the sum sweep is branch-free and vectorises."""
    d = pos.shape[1]
    re2 = re * re
    c = d / n0
    for t in prange(targets.shape[0]):
        i = targets[t]
        ph = p_hat(pos, i, start[i], end[i], index, p, re2, period)
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            x, y, z, r2 = sep3(pos, i, j, period)
            f = c * (p[j] - ph) * weight(np.sqrt(r2), re) / r2
            f = f if r2 < re2 else 0.0  # branch-free: a pair beyond re adds an exact 0
            g0 += f * x
            g1 += f * y
            g2 += f * z
        out[i, 0] = g0
        out[i, 1] = g1
        if d == 3:
            out[i, 2] = g2


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def pressure_gradient_corrected(pos, start, end, index, targets, p, re, n0, min_det, period, out):
    """Difference-form pressure gradient with the corrective matrix of Khayyer & Gotoh (2011):

    <grad p>_i = A_i^-1 sum_j (p_j - p_hat_i) w r_ij / r**2,  A_i = sum_j w r_ij (x) r_ij / r**2,

    p_hat_i = min(p_i, p_j within re) as in :func:`pressure_gradient_difference`. On a
    complete lattice neighbourhood A_i = (n0/d) I and the result is the standard MPS
    gradient; in a truncated one (free surface) the gradient of a linear field stays
    exact. Where det(A_i) < ``min_det`` (n0/d)**d (a few scattered neighbours) the
    standard (d/n0) normalisation is used instead.
    """
    d = pos.shape[1]
    re2 = re * re
    c = d / n0
    aref = (n0 / d) ** d
    for t in prange(targets.shape[0]):
        i = targets[t]
        ph = p_hat(pos, i, start[i], end[i], index, p, re2, period)
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        axx = 0.0
        axy = 0.0
        axz = 0.0
        ayy = 0.0
        ayz = 0.0
        azz = 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            x, y, z, r2 = sep3(pos, i, j, period)
            wr = weight(np.sqrt(r2), re) / r2
            wr = wr if r2 < re2 else 0.0  # branch-free: a pair beyond re adds an exact 0
            f = (p[j] - ph) * wr
            g0 += f * x
            g1 += f * y
            g2 += f * z
            axx += wr * x * x
            axy += wr * x * y
            axz += wr * x * z
            ayy += wr * y * y
            ayz += wr * y * z
            azz += wr * z * z
        if d == 2:
            det = axx * ayy - axy * axy
            if det > min_det * aref:
                out[i, 0] = (ayy * g0 - axy * g1) / det
                out[i, 1] = (axx * g1 - axy * g0) / det
            else:
                out[i, 0] = c * g0
                out[i, 1] = c * g1
        else:
            c00 = ayy * azz - ayz * ayz
            c01 = axz * ayz - axy * azz
            c02 = axy * ayz - axz * ayy
            c11 = axx * azz - axz * axz
            c12 = axy * axz - axx * ayz
            c22 = axx * ayy - axy * axy
            det = axx * c00 + axy * c01 + axz * c02
            if det > min_det * aref:
                out[i, 0] = (c00 * g0 + c01 * g1 + c02 * g2) / det
                out[i, 1] = (c01 * g0 + c11 * g1 + c12 * g2) / det
                out[i, 2] = (c02 * g0 + c12 * g1 + c22 * g2) / det
            else:
                out[i, 0] = c * g0
                out[i, 1] = c * g1
                out[i, 2] = c * g2
