"""Solid walls with a wall layer and ghost layers (seed section 3.4.2)."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from mpsframe.components import BoundaryHandler, Params
from mpsframe.errors import ConfigError
from mpsframe.operators.generate import load_loops
from mpsframe.state import GHOST, WALL


class WallParams(Params):
    slip: Literal["no_slip", "free_slip"] = Field(
        "no_slip", description="no_slip: wall particles (zero velocity) enter the viscous Laplacian; free_slip: they do not"
    )
    pressure: Literal["extrapolated", "solver"] = Field(
        "extrapolated",
        description="wall-layer pressure: kernel-weighted hydrostatic extrapolation of the fluid pressure (PolyMPS), or computed by the pressure solver itself (EOS on the wall particle n*, or the PPE unknown)",
    )
    ghost_pressure: Literal["hydrostatic", "copy"] = Field(
        "hydrostatic", description="ghost pressure from its wall-layer parent: copied, or plus rho g times the depth below it"
    )


LOOPS = Path(__file__).with_name("wall_loops.py")


@njit(cache=True)
def _ghost_pressure(pos, ghosts, parent, p, rho, gvec, hydrostatic):
    d = pos.shape[1]
    for t in range(ghosts.shape[0]):
        i = ghosts[t]
        w = parent[i]
        v = p[w]
        if hydrostatic:
            # p_g = p_w - rho g.(r_w - r_g)
            for k in range(d):
                v -= rho * gvec[k] * (pos[w, k] - pos[i, k])
        out = v if v > 0.0 else 0.0
        p[i] = out


class WallBoundary(BoundaryHandler):
    """Fixed solid walls: wall layer plus ghost layers, zero wall velocity.

    The wall layer's pressure is computed (extrapolated from the fluid, or from the
    EOS), and each ghost takes its wall-layer parent's pressure, copied or
    extrapolated hydrostatically, so that the pressure gradient repels fluid
    particles from the wall (seed section 3.4.2; Shakibaeinia & Jin 2010).
    """

    name = "wall"
    Params = WallParams
    #: the tiny dam break with the wall section given
    example_config = {"scene": {"name": "dam_break", "spacing": 0.05715 / 10},
                      "boundaries": {"wall": {"slip": "no_slip", "ghost_pressure": "hydrostatic"}}}
    hook_names = {**BoundaryHandler.hook_names, "after_pressure": "wall-layer and ghost pressures"}

    def setup(self, sim) -> None:
        self.loops = load_loops(LOOPS, sim.kernel)
        kind = sim.state.kind
        self.walls = np.nonzero(kind == WALL)[0]
        self.ghosts = np.nonzero(kind == GHOST)[0]
        sim.couplings.no_slip = self.params.slip == "no_slip"
        owner = sim.couplings.wall_pressure_owner
        if owner is not None and self.params.pressure != "solver":
            if "pressure" in self.params.model_fields_set:
                raise ConfigError(
                    f'boundaries.wall.pressure: given "{self.params.pressure}"; the {owner} computes the wall-layer '
                    'pressure itself (an unknown of the Poisson equation): allowed "solver"')
            self.params = self.params.model_copy(update={"pressure": "solver"})
        if self.params.pressure == "solver":
            sim.couplings.add_number_density_targets(self.walls)
            sim.couplings.add_pressure_targets(self.walls)

    def after_pressure(self, sim) -> None:
        st = sim.state
        rho = self.config.fluid.density
        if self.params.pressure == "extrapolated":
            self.loops.wall_pressure_extrapolated(st.position, st.kind, sim.nl.start, sim.nl.short_end, sim.nl.index, self.walls,
                                               st.pressure, rho, sim.gvec, sim.re, sim.period, st.pressure)
        p_s = sim.couplings.surface_pressure
        if p_s > 0.0:
            st.pressure[self.walls] = np.maximum(st.pressure[self.walls], p_s)
        _ghost_pressure(st.position, self.ghosts, st.ghost_parent, st.pressure, rho, sim.gvec,
                        self.params.ghost_pressure == "hydrostatic")
