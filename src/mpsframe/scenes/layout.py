"""Building blocks for initial layouts: fluid lattices, tank walls, prepared pressure."""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from mpsframe.state import FLUID, GHOST, WALL, ParticleState


@dataclass
class SceneLayout:
    """What a scene hands to the simulation.

    state : the particle arrays
    grid_lo, grid_hi : box for the neighbour-search cell grid [m]
    fluid_lo, fluid_hi : fluid particles outside this box have crossed a wall or
        left the domain (a numerical failure)
    velocity_scale : U [m s-1] for the default sound speed and dt_max
    length_scale : H [m] (column or water height), for dimensionless probes
    boundaries : boundary handlers the scene needs by default
    probes : probes the scene samples by default
    info : what components may read about the layout (no particle indices when sortable)
    report : text about the layout, printed by ``mpsframe run --explain`` (empty: none)
    """

    state: ParticleState
    grid_lo: np.ndarray
    grid_hi: np.ndarray
    fluid_lo: np.ndarray
    fluid_hi: np.ndarray
    velocity_scale: float
    length_scale: float
    boundaries: list = field(default_factory=lambda: ["wall"])
    probes: list = field(default_factory=list)
    info: dict = field(default_factory=dict)
    #: the simulation may renumber the particles along a space-filling curve for cache
    #: locality (only layouts whose ``info`` holds no particle indices)
    sortable: bool = False
    report: str = ""


def morton_order(pos, cell):
    """Permutation that sorts positions along the Morton (Z-order) curve of cells of size ``cell``."""
    q = np.floor((pos - pos.min(axis=0)) / cell).astype(np.uint64)
    code = np.zeros(len(pos), np.uint64)
    d = pos.shape[1]
    for bit in range(21 if d == 3 else 31):
        for k in range(d):
            code |= ((q[:, k] >> np.uint64(bit)) & np.uint64(1)) << np.uint64(bit * d + k)
    return np.argsort(code, kind="stable")


def permute_state(state, order):
    """Renumber the particles of ``state`` so that new index i is old index order[i]."""
    inverse = np.empty_like(order)
    inverse[order] = np.arange(len(order))
    state.position = np.ascontiguousarray(state.position[order])
    state.velocity = np.ascontiguousarray(state.velocity[order])
    state.pressure = state.pressure[order].copy()
    state.number_density = state.number_density[order].copy()
    state.kind = state.kind[order].copy()
    parent = state.ghost_parent[order]
    state.ghost_parent = np.where(parent >= 0, inverse[np.maximum(parent, 0)], -1).astype(np.int32)
    for k, v in list(state.extra.items()):
        state.extra[k] = v[order].copy()


def fluid_block(counts, spacing, origin=None, vertical_positions=None) -> np.ndarray:
    """Particles at cell centres of a block of ``counts`` cells of size ``spacing``.

    ``vertical_positions`` (optional, length counts[-1]) replaces the uniform rows
    along the last (vertical) axis, e.g. for a hydrostatically prepared layout.
    """
    d = len(counts)
    origin = np.zeros(d) if origin is None else np.asarray(origin, float)
    axes = [(np.arange(c) + 0.5) * spacing for c in counts]
    if vertical_positions is not None:
        axes[-1] = np.asarray(vertical_positions, float)
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1) + origin


def tank_walls(inner_hi, spacing, layers, open_top=True):
    """Wall layer + ghost layers around the box [0, inner_hi] (bottom and sides).

    Boundary particles sit on the half-spacing lattice outside the box; the layer
    index of a particle is how many spacings it lies beyond the box along the axis
    where it lies farthest out (0 = wall layer). With ``open_top`` no particles are
    placed above the box.

    Returns (positions, kind, parent) where parent is the index (into the returned
    arrays) of the nearest wall-layer particle for each ghost, -1 for walls.
    """
    from scipy.spatial import cKDTree

    inner_hi = np.asarray(inner_hi, float)
    d = inner_hi.size
    axes = []
    for k in range(d):
        n_in = int(round(inner_hi[k] / spacing))
        lo = -layers
        hi = n_in + (0 if (open_top and k == d - 1) else layers)
        axes.append((np.arange(lo, hi) + 0.5) * spacing)
    grid = np.meshgrid(*axes, indexing="ij")
    pts = np.stack([g.ravel() for g in grid], axis=1)
    depth = np.zeros(len(pts))
    outside = np.zeros(len(pts), bool)
    for k in range(d):
        below = -pts[:, k]
        above = pts[:, k] - inner_hi[k]
        dk = np.maximum(below, above)
        out_k = dk > 0
        outside |= out_k
        depth = np.maximum(depth, np.where(out_k, np.rint((dk - 0.5 * spacing) / spacing), 0))
    pts = pts[outside]
    depth = depth[outside]
    kind = np.where(depth == 0, WALL, GHOST).astype(np.int8)
    walls = np.nonzero(kind == WALL)[0]
    parent = np.full(len(pts), -1, np.int64)
    ghosts = np.nonzero(kind == GHOST)[0]
    if len(ghosts):
        _, nearest = cKDTree(pts[walls]).query(pts[ghosts])
        parent[ghosts] = walls[nearest]
    return pts, kind, parent


def hydrostatic_rows(n_rows, spacing, rho, g, density_ratio, strain_of_ratio=None, iterations=4):
    """Row heights of a resting water column prepared for the pressure solver.

    A weakly-compressible fluid at rest is compressed by its own weight: row j at
    pressure p_j = rho g (y_s - y_j) must sit at n/n0 = density_ratio(p_j). Rows are
    compressed vertically: the row spacing is (1 - e_j) l0 with e_j =
    strain_of_ratio(density_ratio(p_j)), the vertical strain at which the discrete
    lattice reaches that number density (:func:`vertical_compression_table`;
    default: e = 1 - 1/ratio, the continuum value). Iterated because p depends on
    the surface height y_s. Returns (y rows, p rows, surface height).
    """
    if strain_of_ratio is None:
        strain_of_ratio = lambda ratio: 1.0 - 1.0 / ratio
    y = (np.arange(n_rows) + 0.5) * spacing
    for _ in range(iterations):
        surface = y[-1] + 0.5 * spacing
        p = rho * g * (surface - y)
        s = spacing * (1.0 - np.asarray(strain_of_ratio(np.asarray(density_ratio(p), float)), float))
        y = np.empty(n_rows)
        y[0] = 0.5 * s[0]
        for j in range(1, n_rows):
            y[j] = y[j - 1] + 0.5 * (s[j - 1] + s[j])
    surface = y[-1] + 0.5 * spacing
    return y, rho * g * (surface - y), surface


def assemble(fluid, walls, wall_kind, wall_parent, dim):
    pos = np.concatenate([fluid, walls]) if len(walls) else fluid
    kind = np.concatenate([np.full(len(fluid), FLUID, np.int8), wall_kind])
    parent = np.concatenate([np.full(len(fluid), -1, np.int64), np.where(wall_parent >= 0, wall_parent + len(fluid), -1)])
    return ParticleState.from_arrays(pos, kind, ghost_parent=parent.astype(np.int32))
