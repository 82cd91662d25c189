"""Neighbour loop of the artificial viscosity: a loop template (conventions of :mod:`mpsframe.operators.mps`; loaded with
:func:`mpsframe.operators.generate.load_loops`, never imported directly)."""

import numpy as np
from numba import njit, prange

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT
from mpsframe.operators.pairs import approach, artificial_pair, sep3

#: fast-math flags of the parallel loops (see FASTMATH in :mod:`mpsframe.operators.mps`)
FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def artificial_viscosity(pos, vel, kind, start, end, index, targets, alpha, c0, l0, re, n0, period, acc):
    """Add the MPS form of Monaghan's artificial viscosity to ``acc``.

    a_i = -(d/n0) sum_j Pi_ij r_ij w / r**2, Pi_ij = -alpha c0 l0 (u_ij.r_ij)/(r**2 + 0.01 l0**2)
    for approaching pairs (u_ij.r_ij < 0), else 0 (Monaghan 1992, with the MPS gradient
    in place of the SPH kernel gradient). Pi_ij is a pressure per density [m2 s-2]:
    it damps the relative normal motion of close pairs (acoustic noise).
    """
    d = pos.shape[1]
    re2 = re * re
    c = d / n0
    eps = 0.01 * l0 * l0
    k = c * alpha * c0 * l0
    for t in prange(targets.shape[0]):
        i = targets[t]
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        u0 = vel[i, 0]
        u1 = vel[i, 1]
        u2 = vel[i, 2] if d == 3 else 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            x, y, z, r2 = sep3(pos, i, j, period)
            if r2 >= re2:
                continue
            dot = approach(vel, j, u0, u1, u2, x, y, z, d)
            if dot >= 0.0:
                continue
            f = artificial_pair(k, dot, weight(np.sqrt(r2), re), r2, eps)
            a0 += f * x
            a1 += f * y
            a2 += f * z
        acc[i, 0] += a0
        acc[i, 1] += a1
        if d == 3:
            acc[i, 2] += a2
