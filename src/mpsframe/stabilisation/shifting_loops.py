"""Neighbour loop of particle shifting: a loop template (conventions of :mod:`mpsframe.operators.mps`; loaded with
:func:`mpsframe.operators.generate.load_loops`, never imported directly)."""

import numpy as np
from numba import njit, prange

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT
from mpsframe.operators.pairs import FLUID, sep3

#: fast-math flags of the parallel loops (see FASTMATH in :mod:`mpsframe.operators.mps`)
FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def particle_shift(pos, kind, n, start, end, index, targets, re, n0, diffusivity, surface, max_shift, period, out):
    """Fickian particle shift dr_i = -D <grad C>_i, written to ``out`` (not applied).

    C_i = n_i/n0 (C_j = 1 for wall and ghost particles) and
    <grad C>_i = (d/n0) sum_j (C_i + C_j) r_ij w / r**2, so particles move down the
    concentration gradient, away from crowded neighbourhoods (Lind et al. 2012, in the
    MPS form of Jandaghian & Shakibaeinia 2020); D = ``diffusivity`` [m2]. Where
    n_i < ``surface`` (a free-surface neighbourhood) only the part tangential to the
    surface is kept, the normal being -sum_j r_ij w / r normalised (Lind et al. 2012),
    so that the surface is not pulled outwards. |dr_i| is capped at ``max_shift`` [m].
    """
    re2 = re * re
    d = pos.shape[1]
    c = d / n0
    for t in prange(targets.shape[0]):
        i = targets[t]
        ci = n[i] / n0
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            x, y, z, r2 = sep3(pos, i, j, period)
            if r2 < re2 and r2 > 0.0:
                r = np.sqrt(r2)
                w = weight(r, re)
                cj = n[j] / n0 if kind[j] == FLUID else 1.0
                f = (ci + cj) * w / r2
                g0 += f * x
                g1 += f * y
                g2 += f * z
                f = w / r
                s0 += f * x
                s1 += f * y
                s2 += f * z
        k = -diffusivity * c
        d0 = k * g0
        d1 = k * g1
        d2 = k * g2
        if n[i] < surface:
            sn = np.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
            if sn > 0.0:
                dot = -(d0 * s0 + d1 * s1 + d2 * s2) / sn
                d0 += dot * s0 / sn
                d1 += dot * s1 / sn
                d2 += dot * s2 / sn
        a = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if a > max_shift:
            f = max_shift / a
            d0 *= f
            d1 *= f
            d2 *= f
        out[i, 0] = d0
        out[i, 1] = d1
        if d == 3:
            out[i, 2] = d2
