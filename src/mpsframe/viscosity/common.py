"""What the viscosity models share: their loop template and the near-wall neighbour sublists."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numba import njit

from mpsframe.state import FLUID

#: the neighbour loops of the viscosity models (a template specialised per kernel)
LOOPS = Path(__file__).with_name("loops.py")


@njit(cache=True)
def fluid_near_walls(kind, start, index, fluid):
    """The fluid particles with a wall or ghost particle in their neighbour list
    (the only ones that reach a wall within the Laplacian radius)."""
    out = np.empty(fluid.shape[0], np.int64)
    n = 0
    for t in range(fluid.shape[0]):
        i = fluid[t]
        for m in range(start[i], start[i + 1]):
            if kind[index[m]] != FLUID:
                out[n] = i
                n += 1
                break
    return out[:n]


@njit(cache=True)
def nonfluid_sublist(kind, start, index, near, n):
    """CSR rows (by particle, ``n`` + 1 offsets) holding, for the particles in ``near``,
    only their wall and ghost neighbours, in the order of the full list (other rows
    empty). Loops that scatter from the fluid onto the walls (``wall_shepard``) visit
    these few pairs instead of every pair, with the same sums in the same order."""
    count = np.zeros(n + 1, np.int64)
    for t in range(near.shape[0]):
        i = near[t]
        c = 0
        for m in range(start[i], start[i + 1]):
            if kind[index[m]] != FLUID:
                c += 1
        count[i + 1] = c
    for i in range(n):
        count[i + 1] += count[i]
    sub = np.empty(count[n], index.dtype)
    for t in range(near.shape[0]):
        i = near[t]
        p = count[i]
        for m in range(start[i], start[i + 1]):
            j = index[m]
            if kind[j] != FLUID:
                sub[p] = j
                p += 1
    return count, sub
