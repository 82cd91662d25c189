"""Kernel-independent inline helpers of the loop templates (pair separations, p_hat).

Every loop template (see :mod:`mpsframe.operators.generate`) may import these;
their source is part of each generated module's cache key.
"""

import numpy as np
from numba import njit

FLUID = 0
WALL = 1
GHOST = 2
STORAGE = 3


@njit(cache=True, inline="always")
def sep(pos, i, j, period, dx):
    """Fill dx = r_j - r_i (minimum image) and return |dx|**2."""
    r2 = 0.0
    for k in range(pos.shape[1]):
        t = pos[j, k] - pos[i, k]
        if period[k] > 0.0:
            t -= period[k] * np.rint(t / period[k])
        dx[k] = t
        r2 += t * t
    return r2


@njit(cache=True, inline="always")
def sep3(pos, i, j, period):
    """(x, y, z, r**2) of r_ij = r_j - r_i (minimum image; z = 0 in 2D), as scalars so
    that parallel loops need no shared scratch array."""
    x = pos[j, 0] - pos[i, 0]
    if period[0] > 0.0:
        x -= period[0] * np.rint(x / period[0])
    y = pos[j, 1] - pos[i, 1]
    if period[1] > 0.0:
        y -= period[1] * np.rint(y / period[1])
    z = 0.0
    if pos.shape[1] == 3:
        z = pos[j, 2] - pos[i, 2]
        if period[2] > 0.0:
            z -= period[2] * np.rint(z / period[2])
    return x, y, z, x * x + y * y + z * z


@njit(cache=True, inline="always")
def p_hat(pos, i, first, last, index, p, re2, period):
    """p_hat_i = min(p_i, p_j for index[first:last] within re) (Koshizuka et al. 1998).

    A scalar sweep: the separation is needed only for the few j with p_j below the
    running minimum (a min-reduction would keep a summing loop from vectorising)."""
    ph = p[i]
    for m in range(first, last):
        j = index[m]
        if p[j] < ph:
            x, y, z, r2 = sep3(pos, i, j, period)
            if r2 < re2:
                ph = p[j]
    return ph


@njit(cache=True, inline="always")
def approach(vel, j, u0, u1, u2, x, y, z, d):
    """u_ij . r_ij of the pair (i, j), with u_i = (u0, u1, u2): negative when approaching."""
    dot = (vel[j, 0] - u0) * x + (vel[j, 1] - u1) * y
    if d == 3:
        dot += (vel[j, 2] - u2) * z
    return dot


@njit(cache=True, inline="always")
def artificial_pair(k, dot, w, r2, eps):
    """-(d/n0) Pi_ij w / r**2 of the artificial viscosity for an approaching pair, with
    k = (d/n0) alpha c0 l0, Pi_ij = -alpha c0 l0 dot / (r**2 + eps) and w = w(r, re) (Monaghan 1992)."""
    return k * dot / (r2 + eps) * w / r2
