"""Cell-linked-list neighbour search (O(N)), producing a CSR neighbour list.

Particles are binned into cubic cells of side >= radius / reach (reach 2 by default);
each particle scans the (2 reach + 1)**d surrounding cells once per build, reading the
candidates' positions from a copy sorted by cell (contiguous per cell). With reach 2 the
scanned area is 6.25 radius**2 in 2D instead of 9 (reach 1): 30 % fewer candidates,
and a 2D build at 20k particles takes 5 ms instead of 17 ms (README, Speed). The
resulting list (``start``, ``index``) holds every j != i with |r_j - r_i| < radius and
is reused by every operator of the step (a Verlet list with a skin), so the cells are
visited once per build, not once per operator. Periodic axes (``period[k] > 0``) wrap both the cells and the distances
(minimum image).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@njit(cache=True)
def _cell_coords(pos, active, lo, inv_cell, ncell):
    n, d = pos.shape
    cell = np.full(n, -1, np.int64)
    for i in range(n):
        if not active[i]:
            continue
        c = 0
        for k in range(d):
            ck = int(np.floor((pos[i, k] - lo[k]) * inv_cell[k]))
            if ck < 0:
                ck = 0
            elif ck >= ncell[k]:
                ck = ncell[k] - 1
            c = c * ncell[k] + ck
        cell[i] = c
    return cell


@njit(cache=True)
def _bin(cell, ntotal):
    n = cell.shape[0]
    counts = np.zeros(ntotal + 1, np.int64)
    for i in range(n):
        if cell[i] >= 0:
            counts[cell[i] + 1] += 1
    for c in range(ntotal):
        counts[c + 1] += counts[c]
    fill = counts[:-1].copy()
    order = np.empty(counts[ntotal], np.int64)
    for i in range(n):
        c = cell[i]
        if c >= 0:
            order[fill[c]] = i
            fill[c] += 1
    return counts, order


@njit(cache=True)
def _scan(pos, spos, query, cell, counts, order, ncell, period, r2max, start, index, r2short, short_end, buf, reach):
    """One pass over the query particles (in index order), appending their neighbours.

    Candidates are read from ``spos``, the positions sorted by cell (``spos[m] =
    pos[order[m]]``), so each cell's candidates are contiguous in memory. Each
    candidate's distance is computed once and decides, without a branch, whether it
    goes to the front of the row (closer than sqrt(r2short)) or to ``buf`` (the rest
    of the row, copied after it): loops at the small radius stop at ``short_end[i]``,
    loops at the large radius run to ``start[i + 1]``.
    Returns the number of pairs, or -1 when ``index`` is too small (the caller
    grows it and retries).
    """
    n, d = pos.shape
    cap = index.shape[0]
    total = 0
    nx = ncell[0]
    ny = ncell[1]
    nz = ncell[2] if d == 3 else 1
    periodic = False
    for k in range(d):
        if period[k] > 0.0:
            periodic = True
    w = 2 * reach + 1
    cells = np.empty(w ** d, np.int64)
    for i in range(n):
        start[i] = total
        short_end[i] = total
        ci = cell[i]
        if ci < 0 or not query[i]:
            continue
        if d == 2:
            cx = ci // ny
            cy = ci % ny
            cz = 0
        else:
            cx = ci // (ny * nz)
            cy = (ci // nz) % ny
            cz = ci % nz
        nc = 0
        ncand = 0
        for ox in range(-reach, reach + 1):
            x = cx + ox
            if x < 0 or x >= nx:
                if period[0] > 0.0:
                    x = (x + nx) % nx
                else:
                    continue
            for oy in range(-reach, reach + 1):
                y = cy + oy
                if y < 0 or y >= ny:
                    if period[1] > 0.0:
                        y = (y + ny) % ny
                    else:
                        continue
                for oz in range(-reach if d == 3 else 0, reach + 1 if d == 3 else 1):
                    z = cz + oz
                    if d == 3 and (z < 0 or z >= nz):
                        if period[2] > 0.0:
                            z = (z + nz) % nz
                        else:
                            continue
                    c = (x * ny + y) * nz + z
                    cells[nc] = c
                    nc += 1
                    ncand += counts[c + 1] - counts[c]
        if total + ncand > cap:
            return -1
        xi = pos[i, 0]
        yi = pos[i, 1]
        zi = pos[i, 2] if d == 3 else 0.0
        ns = 0
        nb = 0
        for q in range(nc):
            c = cells[q]
            for m in range(counts[c], counts[c + 1]):
                dx = spos[m, 0] - xi
                dy = spos[m, 1] - yi
                dz = spos[m, 2] - zi if d == 3 else 0.0
                if periodic:
                    if period[0] > 0.0:
                        dx -= period[0] * np.rint(dx / period[0])
                    if period[1] > 0.0:
                        dy -= period[1] * np.rint(dy / period[1])
                    if d == 3 and period[2] > 0.0:
                        dz -= period[2] * np.rint(dz / period[2])
                r2 = dx * dx + dy * dy + dz * dz
                j = order[m]
                inside = (r2 < r2max) and (j != i)
                near = r2 < r2short
                # both slots are written; only the one the pair belongs to advances
                index[total + ns] = j
                buf[nb] = j
                ns += 1 if (inside and near) else 0
                nb += 1 if (inside and not near) else 0
        for q in range(nb):
            index[total + ns + q] = buf[q]
        short_end[i] = total + ns
        total += ns + nb
    start[n] = total
    return total


@dataclass
class NeighborList:
    """CSR neighbour list: neighbours of i are ``index[start[i]:start[i+1]]``; those
    closer than ``short_radius`` (at build time) come first and end at ``short_end[i]``."""

    start: np.ndarray
    index: np.ndarray
    radius: float
    reference_position: np.ndarray  # positions at build time, for the skin check
    short_end: np.ndarray = None
    short_radius: float = 0.0

    @property
    def pairs(self) -> int:
        return int(self.start[-1])


_capacity_per_particle = 32.0
#: cell side radius / reach by dimension (measured fastest: docs in the README's Speed section)
_DEFAULT_REACH = {2: 2, 3: 2}


def build_neighbor_list(pos, active, radius, lo, hi, period=None, query=None, short_radius=None, reach=None) -> NeighborList:
    """Build the CSR list of all pairs closer than ``radius`` among active particles.

    Parameters
    ----------
    pos : (N, d) positions [m]
    active : (N,) bool, particles taking part (storage slots do not)
    radius : search radius [m]
    lo, hi : (d,) corners of the box that holds the cell grid [m]; particles
        outside are clamped into the border cells (still found, just slower).
    period : (d,) period lengths [m], 0 for non-periodic axes.
    query : (N,) bool, particles whose neighbours are wanted (default: ``active``);
        the others are only found as neighbours (e.g. ghost particles).
    short_radius : neighbours closer than this come first in each row (default: radius).
    reach : cells of side radius / reach, each particle scanning (2 reach + 1)**d of them
        (default 2: 6.25 radius**2 of candidates in 2D against 9 with reach 1).
    """
    d = pos.shape[1]
    reach = _DEFAULT_REACH[d] if reach is None else int(reach)
    if period is None:
        period = np.zeros(d)
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    side = radius / reach
    ncell = np.maximum(1, np.floor((hi - lo) / side)).astype(np.int64)
    ncell = np.concatenate([ncell, np.ones(3 - d, np.int64)]) if d < 3 else ncell
    inv_cell = np.full(d, 1.0 / side)
    for k in range(d):
        if period[k] > 0:
            if period[k] < 3 * radius:
                raise ValueError(
                    f"periodic length {period[k]} m along axis {k} is shorter than 3 search radii ({3 * radius} m)"
                )
            # a periodic axis is tiled exactly by cells of size period/ncell >= radius/reach
            # (at least 3 reach of them, so no cell is visited twice)
            ncell[k] = int(np.floor(period[k] / side))
            inv_cell[k] = ncell[k] / period[k]
    cell = _cell_coords(pos, active, lo, inv_cell, ncell)
    counts, order = _bin(cell, int(np.prod(ncell)))
    spos = np.ascontiguousarray(pos[order])
    # scratch for the far part of one row: at most the candidates of (2 reach + 1)**d cells
    occupancy = np.diff(counts)
    buf = np.empty(max(1, int(occupancy.max(initial=0)) * (2 * reach + 1) ** d), np.int32)
    n = pos.shape[0]
    start = np.empty(n + 1, np.int64)
    query = active if query is None else query
    short = radius if short_radius is None else short_radius
    short_end = np.empty(n + 1, np.int64)
    global _capacity_per_particle
    while True:
        index = np.empty(max(16, int(_capacity_per_particle * n)), np.int32)
        total = _scan(pos, spos, query, cell, counts, order, ncell, period, radius * radius, start, index,
                      short * short, short_end, buf, reach)
        if total >= 0:
            break
        _capacity_per_particle *= 2.0
    index = index[:total]
    short_end[n] = total
    return NeighborList(start, index, radius, pos.copy(), short_end, short)


def brute_force_neighbors(pos, active, radius, period=None):
    """O(N^2) reference: list of sorted neighbour arrays, for tests."""
    d = pos.shape[1]
    period = np.zeros(d) if period is None else np.asarray(period, float)
    out = []
    for i in range(pos.shape[0]):
        if not active[i]:
            out.append(np.empty(0, np.int64))
            continue
        dx = pos - pos[i]
        for k in range(d):
            if period[k] > 0:
                dx[:, k] -= period[k] * np.rint(dx[:, k] / period[k])
        r = np.linalg.norm(dx, axis=1)
        sel = np.nonzero((r < radius) & active)[0]
        out.append(sel[sel != i])
    return out
