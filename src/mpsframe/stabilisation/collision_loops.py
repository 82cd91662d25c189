"""The neighbour loop of the collision model (kernel-free: a plain numba module, compiled once for every kernel)."""

import numpy as np
from numba import njit

from mpsframe.operators.pairs import FLUID, sep


@njit(cache=True)
def collision(pos, vel, kind, start, index, targets, distance, restitution, dt, period):
    """Pairwise collision of Koshizuka et al.: for r < distance and approaching pairs,
    exchange the impulse J = (1 + e) m/2 (u_i - u_j).e_ij (equal masses; walls are
    infinitely heavy and take the full impulse), then move r_i by dt times the
    velocity change. Acts on ``targets`` (fluid), reading current velocities.
    """
    d = pos.shape[1]
    dx = np.empty(d)
    d2 = distance * distance
    for t in range(targets.shape[0]):
        i = targets[t]
        for m in range(start[i], start[i + 1]):
            j = index[m]
            r2 = sep(pos, i, j, period, dx)
            if r2 >= d2 or r2 == 0.0:
                continue
            r = np.sqrt(r2)
            approach = 0.0
            for k in range(d):
                approach += (vel[i, k] - vel[j, k]) * dx[k] / r
            if approach <= 0.0:
                continue
            share = 0.5 if kind[j] == FLUID else 1.0
            jimp = (1.0 + restitution) * share * approach
            for k in range(d):
                dv = -jimp * dx[k] / r
                vel[i, k] += dv
                pos[i, k] += dt * dv
                if kind[j] == FLUID:
                    vel[j, k] -= dv
                    pos[j, k] -= dt * dv
