"""Continuity number density of the EOS solver: a loop template (conventions of :mod:`mpsframe.operators.mps`; loaded with
:func:`mpsframe.operators.generate.load_loops`, never imported directly)."""

import numpy as np
from numba import njit

from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT
from mpsframe.operators.pairs import FLUID, sep

#: fast-math flags of the parallel loops (see FASTMATH in :mod:`mpsframe.operators.mps`)
FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS


@njit(cache=True)
def continuity_number_density(pos, vel, kind, start, index, targets, n_ev, re, re_lap, n0, n0_lap, lam,
                              kappa, c0, gvec, dt, period):
    """Advance the number density by the continuity equation with a diffusive term.

    dn_i/dt = -n_i <div u>_i + kappa (2d/(lambda n0_lap)) sum_{j fluid} (n_j - n_i - nH_ij) w(r, re_lap),
    nH_ij = (n0/c0**2) g.r_ij (the hydrostatic difference, so a fluid at rest is not
    diffused). The diffusive term is the number-density form of the delta-SPH term
    (Molteni & Colagrossi 2009; PolyMPS number-density diffusion, mps-formulas.md
    section 6). ``n_ev`` is updated in place for ``targets``.
    """
    d = pos.shape[1]
    dx = np.empty(d)
    re2 = re * re
    rl2 = re_lap * re_lap
    cdiv = d / n0
    clap = kappa * 2.0 * d / (lam * n0_lap)
    hyd = n0 / (c0 * c0)
    rate = np.empty(targets.shape[0])
    for t in range(targets.shape[0]):
        i = targets[t]
        div = 0.0
        dif = 0.0
        for m in range(start[i], start[i + 1]):
            j = index[m]
            r2 = sep(pos, i, j, period, dx)
            if r2 < re2:
                dot = 0.0
                for k in range(d):
                    dot += (vel[j, k] - vel[i, k]) * dx[k]
                div += dot * weight(np.sqrt(r2), re) / r2
            if kappa > 0.0 and kind[j] == FLUID and r2 < rl2:
                gr = 0.0
                for k in range(d):
                    gr += gvec[k] * dx[k]
                dif += (n_ev[j] - n_ev[i] - hyd * gr) * weight(np.sqrt(r2), re_lap)
        rate[t] = -n_ev[i] * cdiv * div + clap * dif
    for t in range(targets.shape[0]):
        n_ev[targets[t]] += dt * rate[t]
