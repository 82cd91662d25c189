"""In-tree copy of plugins/mpsframe-xsph/src/mpsframe_xsph/xsph_loops.py for bench_plugin_stabiliser.py.

The same loop template, character for character below this paragraph, placed outside the
plugin package (standing in for a loop that lives in the mpsframe tree); registered as
stabiliser ``xsph_intree`` by ``plugin_xsph_intree.py``.

Numba loops of the XSPH correction (a loop template).

``mpsframe.operators.generate.load_loops`` writes one copy of this file per kernel,
with the line marked KERNEL-IMPORT importing the chosen kernel's weight function
as ``weight`` (inlined into the loop), and imports that copy; do not import this
module directly.

Notation as in ``mpsframe.operators.mps``: r_ij = r_j - r_i (periodic minimum image
where ``period[k] > 0``), r = |r_ij|, w = weight(r, re). Rows of the neighbour list
are visited up to ``short_end[i]`` (neighbours within re + skin come first).
"""

import numpy as np
from numba import njit, prange

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT
from mpsframe.operators.pairs import FLUID, sep3  # kernel-free helpers: pair separation with the minimum image

#: LLVM fast-math flags of the parallel neighbour loop (as in mpsframe.operators.mps);
#: MPSFRAME_FASTMATH=0 generates strict IEEE loops instead.
FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def xsph_correction(pos, vel, kind, start, end, index, targets, epsilon, re, n0, period, du):
    """du_i = (epsilon / n0) sum_j (u_j - u_i) w(r_ij, re) over fluid j with r_ij < re.

    Fills ``du[i]`` [m s-1] for every i in ``targets`` and changes nothing else (the
    displacement is applied by :func:`apply_correction`, so the result does not
    depend on the order of the targets).
    """
    d = pos.shape[1]
    re2 = re * re
    c = epsilon / n0
    for t in prange(targets.shape[0]):
        i = targets[t]
        u0 = vel[i, 0]
        u1 = vel[i, 1]
        u2 = vel[i, 2] if d == 3 else 0.0
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for m in range(start[i], end[i]):
            j = index[m]
            if kind[j] != FLUID:
                continue
            x, y, z, r2 = sep3(pos, i, j, period)
            if r2 >= re2:
                continue
            w = weight(np.sqrt(r2), re)
            s0 += (vel[j, 0] - u0) * w
            s1 += (vel[j, 1] - u1) * w
            if d == 3:
                s2 += (vel[j, 2] - u2) * w
        du[i, 0] = c * s0
        du[i, 1] = c * s1
        if d == 3:
            du[i, 2] = c * s2


@njit(cache=True, parallel=True)
def apply_correction(pos, du, targets, dt, magnitude):
    """r_i += dt du_i [m] (the particle moves with the smoothed velocity u_i + du_i) and
    magnitude_i = |du_i| [m s-1], for i in ``targets``."""
    d = pos.shape[1]
    for t in prange(targets.shape[0]):
        i = targets[t]
        s = 0.0
        for k in range(d):
            pos[i, k] += dt * du[i, k]
            s += du[i, k] * du[i, k]
        magnitude[i] = np.sqrt(s)
