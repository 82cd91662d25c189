"""The geometry scene's particles: one lattice, classified by the fluid regions and the solids.

The lattice has cell centres lo + (i + 1/2) l0, lo the domain's lower corner, over
the lattice box: the domain grown by wall_layers l0 on each side that has a tank
wall or that a solid reaches beyond. A lattice point is

- FLUID when it lies inside the domain, inside a fluid region and inside no solid;
- a boundary particle when it lies inside a solid (the tank is the solid ``tank``)
  at a depth d = -phi < wall_layers l0 below the surface, phi the signed distance
  of the union of the solids (min over the solids); its layer is
  rint((d - l0/2) / l0), clipped at 0: layer 0 is WALL, deeper layers GHOST, each
  ghost's parent the nearest WALL particle (as :func:`mpsframe.scenes.layout.tank_walls`);
- no particle otherwise (deeper inside a solid, or empty space).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mpsframe.scenes.geometry.spec import AXES
from mpsframe.state import FLUID, GHOST, WALL


@dataclass
class Region:
    """A shape of the config: its dotted key (``scene.fluid.0``, ``scene.solids.NAME``,
    ``scene.tank``), the shape, its name (a solid's name in ``scene.solids``, ``tank``) and,
    for a fluid region, its velocity."""

    key: str
    shape: object
    name: str = ""
    velocity: np.ndarray | None = None


@dataclass
class Lattice:
    """Cell centres lo + (i + 1/2) l0 for i_lo <= i < i_hi on each axis; the domain holds 0 <= i < n_in."""

    lo: np.ndarray
    l0: float
    i_lo: np.ndarray
    i_hi: np.ndarray
    n_in: np.ndarray

    @property
    def box_lo(self):
        return self.lo + self.i_lo * self.l0

    @property
    def box_hi(self):
        return self.lo + self.i_hi * self.l0

    def indices(self) -> np.ndarray:
        axes = [np.arange(a, b) for a, b in zip(self.i_lo, self.i_hi)]
        grid = np.meshgrid(*axes, indexing="ij")
        return np.stack([g.ravel() for g in grid], axis=1)

    def positions(self, idx) -> np.ndarray:
        return self.lo + (idx + 0.5) * self.l0


@dataclass
class GeometryParticles:
    """The classified lattice, before the pressure preparation.

    Arrays hold the fluid first, then the boundary particles, each in lattice order.
    """

    lattice: Lattice
    index: np.ndarray  # (N, d) lattice indices
    position: np.ndarray  # (N, d) uniform lattice positions [m]
    kind: np.ndarray  # int8
    parent: np.ndarray  # int64, into these arrays; -1 but for ghosts
    velocity: np.ndarray  # (N, d) [m/s]
    n_fluid: int
    layers: int
    report: dict = field(default_factory=dict)

    @property
    def fluid_height(self) -> float:
        """H [m]: top of the highest fluid cell minus bottom of the lowest."""
        z = self.index[: self.n_fluid, -1]
        return float((z.max() - z.min() + 1) * self.lattice.l0)


def inner_cells(lo, hi, l0: float) -> np.ndarray:
    """Cells n_k of the domain along each axis: the centres lo + (i + 1/2) l0 < hi, i < n_k
    (a centre on the face, to 1e-9 l0, counts as outside)."""
    return np.ceil((np.asarray(hi, float) - np.asarray(lo, float)) / l0 - 0.5 - 1e-9).astype(np.int64)


def _box_text(lo, hi, dim) -> str:
    return ", ".join(f"{a} [{lo[k]:.6g}, {hi[k]:.6g}]" for k, a in enumerate(AXES[dim]))


def build_particles(domain_lo, domain_hi, l0: float, layers: int, fluid: list, solids: list, walled: set,
                    re_laplacian: float) -> GeometryParticles:
    """Classify the lattice of a geometry.

    Parameters
    ----------
    domain_lo, domain_hi : (dim,) the domain box [m]
    l0 : the spacing [m]
    layers : wall + ghost layers
    fluid : list of :class:`Region` (the fluid regions, with velocity)
    solids : list of :class:`Region` (the solids, the tank among them, named ``tank``)
    walled : names of the faces with tank walls (``x_min`` ...)
    re_laplacian : re_laplacian / l0 (the thinnest solid allowed is re_laplacian l0 thick)

    Raises
    ------
    ValueError
        One line naming the region's key: a fluid region beyond the domain, without
        particles or inside solids; a solid outside the lattice box or too thin.
    """
    lo, hi = np.asarray(domain_lo, float), np.asarray(domain_hi, float)
    dim = lo.size
    names = AXES[dim]
    tol = 1e-6 * l0
    n_in = inner_cells(lo, hi, l0)
    grown_lo, grown_hi = lo - layers * l0, hi + layers * l0
    grow_lo = np.array([f"{names[k]}_min" in walled for k in range(dim)])
    grow_hi = np.array([f"{names[k]}_max" in walled for k in range(dim)])
    for s in solids:
        if s.name == "tank":
            continue
        a, b = s.shape.bounds(grown_lo, grown_hi)
        if np.all(a <= b):
            grow_lo |= a < lo - tol
            grow_hi |= b > hi + tol
    lat = Lattice(lo, l0, np.where(grow_lo, -layers, 0), n_in + np.where(grow_hi, layers, 0), n_in)
    idx = lat.indices()
    pos = lat.positions(idx)
    in_domain = np.all((idx >= 0) & (idx < n_in), axis=1)
    box = _box_text(lat.box_lo, lat.box_hi, dim)

    cap = (max(layers, re_laplacian) + 1.0) * l0
    phi = np.full(len(pos), np.inf)
    solid_phi = {}
    for s in solids:
        f = s.shape.signed_distance(pos, cap)
        inside = f < 0.0
        if not np.any(inside):
            a, b = s.shape.bounds(lat.box_lo, lat.box_hi)
            where = "lies outside" if not np.all(a < b) else "holds no lattice point of"
            raise ValueError(f"{s.key}: {where} the lattice box {box} m (the domain grown by wall_layers x scene.spacing "
                             f"= {layers * l0:.6g} m on the sides with walls or solids); move it into the domain or "
                             f"make it larger than one spacing")
        deepest = float(-f[inside].min())
        # on the lattice the solid is at most 2 d + l0 thick, d the depth of its deepest point
        if s.name != "tank" and 2.0 * deepest + l0 < re_laplacian * l0 * (1 - 1e-9):
            raise ValueError(f"{s.key}: too thin: its deepest lattice point lies {deepest:.4g} m inside, so it is at most "
                             f"{2 * deepest + l0:.4g} m thick on the lattice, less than kernel.re_laplacian x scene.spacing "
                             f"= {re_laplacian * l0:.4g} m: the fluid on either side would see through it")
        solid_phi[s.key] = f
        np.minimum(phi, f, out=phi)
    in_solid = phi < 0.0

    owner = np.full(len(pos), -1)
    for r, reg in enumerate(fluid):
        a, b = reg.shape.bounds()
        over = np.concatenate([np.where(np.isfinite(a), lo - a, 0.0), np.where(np.isfinite(b), b - hi, 0.0)])
        if over.max() > tol:
            j = int(np.argmax(over))
            k, side = j % dim, ("min" if j < dim else "max")
            edge = (a if side == "min" else b)[k]
            bound = (lo if side == "min" else hi)[k]
            raise ValueError(f"{reg.key}: extends {over[j]:.6g} m beyond the domain along {names[k]} "
                             f"({'lower' if side == 'min' else 'upper'} edge {edge:.6g} m, scene.domain.{'lo' if side == 'min' else 'hi'} "
                             f"{bound:.6g} m); a fluid region must lie inside scene.domain")
        cand = np.nonzero(in_domain)[0]
        mine = cand[reg.shape.contains(pos[cand])]
        if not len(mine):
            raise ValueError(f"{reg.key}: holds no lattice point of the domain {_box_text(lo, hi, dim)} m "
                             f"(smaller than one spacing scene.spacing = {l0:g} m, or outside the domain)")
        free = mine[~in_solid[mine]]
        if not len(free):
            by = [k for k, f in solid_phi.items() if np.any(f[mine] < 0.0)]
            raise ValueError(f"{reg.key}: lies entirely inside the solids {', '.join(by)}: no fluid particle")
        new = free[owner[free] < 0]
        owner[new] = r
    is_fluid = owner >= 0
    is_boundary = in_solid & (-phi < layers * l0)
    layer = np.maximum(np.rint((-phi - 0.5 * l0) / l0), 0.0)

    f_idx = np.nonzero(is_fluid)[0]
    b_idx = np.nonzero(is_boundary)[0]
    take = np.concatenate([f_idx, b_idx])
    kind = np.concatenate([np.full(len(f_idx), FLUID, np.int8),
                           np.where(layer[b_idx] == 0, WALL, GHOST).astype(np.int8)])
    parent = np.full(len(take), -1, np.int64)
    walls = np.nonzero(kind == WALL)[0]
    ghosts = np.nonzero(kind == GHOST)[0]
    if len(ghosts):
        from scipy.spatial import cKDTree

        _, nearest = cKDTree(pos[take[walls]]).query(pos[take[ghosts]])
        parent[ghosts] = walls[nearest]
    velocity = np.zeros((len(take), dim))
    for r, reg in enumerate(fluid):
        if reg.velocity is not None:
            velocity[: len(f_idx)][owner[f_idx] == r] = reg.velocity
    out = GeometryParticles(lat, idx[take], pos[take], kind, parent, velocity, len(f_idx), layers)
    out.report = _report(out, fluid, solids, solid_phi, owner, take, lo, hi)
    return out


def _report(geo, fluid, solids, solid_phi, owner, take, lo, hi) -> dict:
    """Per region: particles of each kind, and how far the particles' extent (cells of
    size l0 around them) lies from the shape's extent (clipped to the domain for a
    fluid region, to the lattice box for a solid), per axis as (lower, upper) [m]."""
    l0, lat = geo.lattice.l0, geo.lattice
    nf = geo.n_fluid
    out = {}

    def shift(sel, a, b):
        p = geo.position[sel]
        return [[float(p[:, k].min() - 0.5 * l0 - a[k]), float(p[:, k].max() + 0.5 * l0 - b[k])] for k in range(p.shape[1])]

    fluid_owner = owner[take[:nf]]
    for r, reg in enumerate(fluid):
        inside = np.zeros(len(take), bool)
        inside[:nf] = reg.shape.contains(geo.position[:nf])
        a, b = reg.shape.bounds(lo, hi)
        out[reg.key] = {"shape": reg.shape.label, "particles": {"fluid": int(inside.sum())},
                        "owned": int(np.sum(fluid_owner == r)), "extent": [a.tolist(), b.tolist()],
                        "shift": shift(inside, a, b)}
    bnd = np.arange(len(take)) >= nf
    for s in solids:
        inside = bnd & (solid_phi[s.key][take] < 0.0)
        a, b = s.shape.bounds(lat.box_lo, lat.box_hi)
        counts = {"wall": int(np.sum(inside & (geo.kind == WALL))), "ghost": int(np.sum(inside & (geo.kind == GHOST)))}
        out[s.key] = {"shape": s.shape.label, "particles": counts, "extent": [a.tolist(), b.tolist()],
                      "shift": shift(inside, a, b) if inside.any() else None}
    return out


def report_text(report: dict, dim: int) -> str:
    """The report as lines: region, shape, particles by kind, extent shift per axis."""
    lines = []
    width = max(len(k) for k in report)
    for key, r in report.items():
        counts = " ".join(f"{k} {v}" for k, v in r["particles"].items())
        sh = None if r["shift"] is None else [[0.0 if abs(v) < 1e-12 else v for v in s] for s in r["shift"]]
        moved = "" if sh is None else "  extent off by " + ", ".join(
            f"{AXES[dim][k]} {s[0]:+.3g}/{s[1]:+.3g}" for k, s in enumerate(sh)) + " m (lower/upper edge)"
        lines.append(f"  {key:<{width}}  {r['shape']:<12} {counts}{moved}")
    return "\n".join(lines)
