"""Wall-layer pressure loop of the wall handler: a loop template (conventions of :mod:`mpsframe.operators.mps`; loaded with
:func:`mpsframe.operators.generate.load_loops`, never imported directly)."""

import numpy as np
from numba import njit

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT
from mpsframe.operators.pairs import FLUID, sep3

#: fast-math flags of the parallel loops (see FASTMATH in :mod:`mpsframe.operators.mps`)
FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS


@njit(cache=True, fastmath=FASTMATH)
def wall_pressure_extrapolated(pos, kind, start, end, index, walls, p, rho, gvec, re, period, out):
    """p_w = sum_fluid (p_j - rho g.(r_j - r_w)) w / sum_fluid w, clipped at >= 0.

    Kernel-weighted hydrostatic extrapolation of fluid pressure onto the wall
    layer (PolyMPS form, shared/reference/mps-formulas.md section 3). A wall
    particle with no fluid neighbour gets p = 0.
    """
    d = pos.shape[1]
    re2 = re * re
    g0 = gvec[0]
    g1 = gvec[1]
    g2 = gvec[2] if d == 3 else 0.0
    for t in range(walls.shape[0]):  # serial: a few wall particles, not worth a parallel region
        i = walls[t]
        sw = 0.0
        sp = 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            if kind[j] != FLUID:
                continue
            x, y, z, r2 = sep3(pos, i, j, period)
            if r2 < re2:
                w = weight(np.sqrt(r2), re)
                sw += w
                sp += (p[j] - rho * (g0 * x + g1 * y + g2 * z)) * w
        v = sp / sw if sw > 0.0 else 0.0
        out[i] = v if v > 0.0 else 0.0
