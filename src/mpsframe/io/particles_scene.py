"""The ``particles`` scene: the initial particles read from a file.

A layout made elsewhere (a CSV table, a frame of an mpsframe output file or
of any netCDF file with its variables, a VTK file) becomes the initial state:
positions, kinds and, where the file has them, velocities and pressures
(:mod:`mpsframe.io.particle_files` for the formats). The scene lives in
:mod:`mpsframe.io` rather than :mod:`mpsframe.scenes` because it reads output
files through :mod:`mpsframe.io.reader` (the import layers put I/O above the scenes).

Rules
-----
- ghosts take their pressure from the nearest wall-layer particle (as the tank
  scenes' walls do);
- the fluid box (a fluid particle outside it has crossed a wall or left the
  domain: a numerical failure) is the bounding box of the boundary (wall and
  ghost) particles and the initial fluid, its top raised to
  ``bottom + 2 (top - bottom) + margin`` of all particles so that the fluid
  may rise; without boundary particles, the fluid's bounding box grown on
  every side by its largest extent plus ten spacings;
- the neighbour-search grid is the bounding box of all particles grown by the
  margin (ceil(re_laplacian) + 1) l0, at least 4 l0, its top as the fluid
  box's (no boundary particles: the fluid box);
- the length scale H is the height of the fluid, top - bottom + l0; the
  velocity scale U = max(sqrt(2 g H), largest fluid speed) unless
  ``scene.velocity_scale`` is given (1 m/s when both are 0).

Checks (each one line naming the key): non-finite values (which line or
particle), no fluid, ghosts without walls, two particles closer than
half a spacing (which two, how far apart, and the spacing measured from the
nearest-neighbour distances when it differs from ``scene.spacing``), a fluid
whose median nearest-neighbour distance is more than 1.5 times above or below
the spacing (a layout at another spacing).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Literal, Optional

import numpy as np
from pydantic import Field

from mpsframe.components import Params, Scene
from mpsframe.scenes.layout import SceneLayout
from mpsframe.state import FLUID, GHOST, WALL, ParticleState

#: the example: a water column beside a step in a small tank, l0 = 0.01 m (made by
#: tests/test_particles_file.py::step_tank, which checks that this file is what it makes)
EXAMPLE_FILE = Path(__file__).resolve().parents[1] / "data" / "particles_step_tank.csv"
#: two particles closer than this many spacings: a layout at another spacing (or duplicates)
MIN_DISTANCE = 0.5
#: a fluid whose median nearest-neighbour distance is more than this factor above or below
#: the spacing: a layout at another spacing
SPACING_RATIO = 1.5


class ParticlesParams(Params):
    dim: Literal[2, 3] = Field(2, description="spatial dimension; the last axis is vertical")
    spacing: float = Field(..., gt=0, description="particle spacing l0 of the layout [m] (MPS needs it: the kernel radii "
                                                  "and n0 follow from it)")
    path: str = Field(..., min_length=1, json_schema_extra={"file": True},
                      description="particle file: .csv, .nc (an mpsframe output file, or any netCDF file with its "
                                  "variables), .vtu or .vtk; a relative path in a config file is read from that file's folder")
    frame: int = Field(-1, description="netCDF: the complete frame to read (index; -1 the last)")
    velocity_scale: Optional[float] = Field(None, gt=0, description="U [m/s] for the default sound speed and dt_max; "
                                                                    "default max(sqrt(2 g H), largest fluid speed), "
                                                                    "H = fluid top - bottom + l0")


class ParticlesFromFile(Scene):
    """Particles read from a file: a layout made elsewhere (CSV, netCDF, VTK).

    Positions, kinds (``fluid``, ``wall``, ``ghost``) and optional velocities and
    pressures come from ``path``; a netCDF file is read at complete frame
    ``frame`` (an mpsframe output file continues as a new run). Ghosts take
    their pressure from the nearest wall particle. Boundaries: ``wall``; no
    default probes. Velocity scale U = max(sqrt(2 g H), largest fluid speed),
    H the height of the fluid (top - bottom + l0), unless
    ``velocity_scale`` is given. A restart reads the file again.
    """

    name = "particles"
    Params = ParticlesParams
    #: a water column beside a step in a small tank (60 fluid particles, l0 = 0.01 m)
    example_config = {"scene": {"name": "particles", "spacing": 0.01, "path": str(EXAMPLE_FILE)}}

    def __init__(self, params, config):
        super().__init__(params, config)
        self._table = None

    # ---------------------------------------------------------------- reading
    def _error(self, key: str, message: str) -> ValueError:
        given = json.dumps(getattr(self.params, key))
        return ValueError(f"scene.{key}: given {given}; {message}")

    def table(self):
        """The checked particles of the file (read once)."""
        if self._table is None:
            from mpsframe.io.particle_files import ParticleFileError, read_particles

            pr = self.params
            if pr.frame != -1 and not pr.path.lower().endswith(".nc"):
                raise self._error("frame", "a frame is chosen in a netCDF (.nc) file only; scene.path is not one")
            try:
                table = read_particles(pr.path, pr.dim, pr.frame)
            except ParticleFileError as exc:
                raise self._error(exc.key, str(exc)) from None
            self._check(table)
            self._table = table
        return self._table

    def _check(self, t) -> None:
        pr = self.params
        l0 = pr.spacing
        for name, values in (("position", t.position), ("velocity", t.velocity), ("pressure", t.pressure)):
            bad = ~np.isfinite(values.reshape(len(values), -1)).all(axis=1)
            if bad.any():
                i = int(np.argmax(bad))
                shown = ", ".join(f"{v:.6g}" for v in np.atleast_1d(values[i]))
                raise self._error("path", f"{t.label(i)}: {name} ({shown}) is not finite")
        if not (t.kind == FLUID).any():
            raise self._error("path", "no fluid particle (kinds found: "
                                      + ", ".join(sorted({('fluid', 'wall', 'ghost')[k] for k in t.kind.tolist()})) + ")")
        if (t.kind == GHOST).any() and not (t.kind == WALL).any():
            raise self._error("path", "ghost particles but no wall particle (a ghost takes the pressure of its nearest wall particle)")
        if len(t.position) < 2:
            return
        from scipy.spatial import cKDTree

        dist, nearest = cKDTree(t.position).query(t.position, k=2)
        dist, nearest = dist[:, 1], nearest[:, 1]
        fluid = t.kind == FLUID
        measured = float(np.median(dist[fluid])) if fluid.sum() > 1 else float(np.median(dist))
        other = abs(measured - l0) > 0.1 * l0
        hint = (f"the layout's spacing measured from the nearest-neighbour distances (their median over the fluid) is "
                f"{measured:.6g} m: set scene.spacing to the spacing the layout was made at") if other else ""
        i = int(np.argmin(dist))
        if dist[i] < MIN_DISTANCE * l0:
            j = int(nearest[i])
            i, j = min(i, j), max(i, j)
            what = f"{t.label(i)} and {t.label(j)} are {dist[i]:.6g} m apart, closer than {MIN_DISTANCE} spacing"
            if other:
                raise self._error("spacing", f"{what}; {hint}")
            raise self._error("path", f"{what} (particles on top of each other?)")
        if fluid.sum() > 1 and not l0 / SPACING_RATIO <= measured <= SPACING_RATIO * l0:
            raise self._error("spacing", f"the fluid particles are {measured / l0:.3g} spacings apart (median "
                                         f"nearest-neighbour distance; allowed {1 / SPACING_RATIO:.3g} to "
                                         f"{SPACING_RATIO:.3g}); {hint}")

    def fluid_height(self) -> float:
        """H = top - bottom + l0 of the fluid particles [m]."""
        t = self.table()
        y = t.position[t.kind == FLUID, -1]
        return float(y.max() - y.min() + self.params.spacing)

    def velocity_scale(self, sim) -> float:
        """U = ``scene.velocity_scale``, else max(sqrt(2 g H), largest fluid speed), H the
        fluid height (top - bottom + l0); 1 m/s when both are 0."""
        if self.params.velocity_scale is not None:
            return float(self.params.velocity_scale)
        t = self.table()
        g = self.config.fluid.gravity
        speed = float(np.sqrt((t.velocity[t.kind == FLUID] ** 2).sum(axis=1)).max())
        return max(math.sqrt(2.0 * g * self.fluid_height()) if g > 0 else 0.0, speed) or 1.0

    # ---------------------------------------------------------------- layout
    def build(self, ctx):
        from scipy.spatial import cKDTree

        t = self.table()
        l0 = self.params.spacing
        pos = t.position
        parent = np.full(len(pos), -1, np.int32)
        walls = np.nonzero(t.kind == WALL)[0]
        ghosts = np.nonzero(t.kind == GHOST)[0]
        if len(ghosts):
            _, near = cKDTree(pos[walls]).query(pos[ghosts])
            parent[ghosts] = walls[near]
        state = ParticleState.from_arrays(pos.copy(), t.kind.copy(), velocity=t.velocity.copy(),
                                          pressure=t.pressure.copy(), ghost_parent=parent)

        fluid = t.kind == FLUID
        lo_all, hi_all = pos.min(axis=0), pos.max(axis=0)
        margin = max(4, int(math.ceil(ctx.re_lap_factor)) + 1) * l0
        top = lo_all[-1] + 2.0 * (hi_all[-1] - lo_all[-1]) + margin
        if (~fluid).any():
            fluid_lo = np.minimum(pos[~fluid].min(axis=0), pos[fluid].min(axis=0))
            fluid_hi = np.maximum(pos[~fluid].max(axis=0), pos[fluid].max(axis=0))
            fluid_hi[-1] = max(fluid_hi[-1], top)
            grid_lo, grid_hi = lo_all - margin, hi_all + margin
            grid_hi[-1] = fluid_hi[-1]
        else:
            flo, fhi = pos.min(axis=0), pos.max(axis=0)
            grow = float((fhi - flo).max()) + 10 * l0
            fluid_lo, fluid_hi = flo - grow, fhi + grow
            grid_lo, grid_hi = fluid_lo.copy(), fluid_hi.copy()
        H = self.fluid_height()
        info = {"source": t.source, "fluid_height": H}
        return SceneLayout(state, grid_lo, grid_hi, fluid_lo, fluid_hi, self.velocity_scale(ctx), H,
                           boundaries=["wall"], probes=[], info=info, sortable=True)
