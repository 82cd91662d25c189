"""Built-in probes: the surge front (``front``) and the resting-tank diagnostics (``tank``)."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from mpsframe.components import Params, Probe
from mpsframe.state import FLUID


def body_mask(pos, spacing, radius=1.5, min_neighbours=2):
    """Fluid particles of the connected body: at least ``min_neighbours`` other
    fluid particles within ``radius`` spacings (spray is excluded; DESIGN.md section 6)."""
    from scipy.spatial import cKDTree

    if len(pos) == 0:
        return np.zeros(0, bool)
    tree = cKDTree(pos)
    counts = tree.query_ball_point(pos, radius * spacing, return_length=True) - 1
    return counts >= min_neighbours


class FrontParams(Params):
    radius: float = Field(1.5, gt=0, description="neighbour radius of the body test [spacings]")
    min_neighbours: int = Field(2, ge=0, description="fluid neighbours a particle needs to count as body")


class FrontProbe(Probe):
    """Surge-front position x_front [m]: the largest x of the connected fluid body plus
    half a spacing (the particle's own extent), measured from the left inner wall.
    A particle belongs to the body when it has at least ``min_neighbours`` fluid
    neighbours within ``radius`` spacings, so spray ahead of the front is ignored.
    """

    name = "front"
    Params = FrontParams
    #: the dam break (the scene whose surge it measures)
    example_config = {"scene": {"name": "dam_break", "spacing": 0.05715 / 10}, "probes": [{"name": "front"}]}

    def variables(self, sim):
        return {"front_position": ((), {}, {"units": "m", "long_name": "surge front position (connected body)"})}

    def sample(self, sim):
        pos = sim.state.position[sim.state.kind == FLUID]
        mask = body_mask(pos, sim.l0, self.params.radius, self.params.min_neighbours)
        x = pos[mask, 0].max() + 0.5 * sim.l0 if mask.any() else np.nan
        return {"front_position": x}


class TankParams(Params):
    margin: float = Field(0.25, ge=0, lt=0.5, description="fraction of the tank length excluded at each side wall for the bed-pressure average")


class TankProbe(Probe):
    """Resting-tank diagnostics.

    bed_pressure: mean over bottom-row fluid particles (away from the side walls)
    of p_i + rho g y_i, the pressure extrapolated to the bed y = 0 [Pa];
    bed_pressure_std: its spread over those particles [Pa];
    surface_min / surface_max: lowest and highest top-of-column height (top fluid
    particle of each vertical column + l0/2) [m]; kinetic_energy per unit mass [m2 s-2].
    """

    name = "tank"
    Params = TankParams
    #: a resting tank, 10 x 5 particles
    example_config = {"scene": {"name": "hydrostatic", "spacing": 0.02, "tank_length": 0.2, "water_depth": 0.1,
                                "tank_height": 0.2},
                      "probes": [{"name": "tank"}]}

    def setup(self, sim):
        st = sim.state
        fl = np.nonzero(st.kind == FLUID)[0]
        pos = st.position[fl]
        length = sim.layout.fluid_hi[0] - sim.layout.fluid_lo[0] - sim.l0
        m = self.params.margin * length
        self.bottom = fl[(pos[:, -1] < sim.l0) & (pos[:, 0] > m) & (pos[:, 0] < length - m)]

    def variables(self, sim):
        return {
            "bed_pressure": ((), {}, {"units": "Pa", "long_name": "bed pressure from the bottom fluid row"}),
            "bed_pressure_std": ((), {}, {"units": "Pa", "long_name": "spread of the bed pressure over the bottom row"}),
            "surface_min": ((), {}, {"units": "m", "long_name": "lowest free-surface height"}),
            "surface_max": ((), {}, {"units": "m", "long_name": "highest free-surface height"}),
            "kinetic_energy": ((), {}, {"units": "m2 s-2", "long_name": "mean specific kinetic energy of the fluid"}),
        }

    def sample(self, sim):
        st = sim.state
        rho, g = self.config.fluid.density, self.config.fluid.gravity
        pb = st.pressure[self.bottom] + rho * g * st.position[self.bottom, -1]
        fl = st.kind == FLUID
        pos = st.position[fl]
        # top particle per vertical column: bin horizontal coordinates on the lattice
        cols = np.floor(pos[:, :-1] / sim.l0).astype(np.int64)
        key = cols[:, 0] if cols.shape[1] == 1 else cols[:, 0] * 100003 + cols[:, 1]
        order = np.argsort(key, kind="stable")
        k_sorted = key[order]
        y_sorted = pos[order, -1]
        bounds = np.flatnonzero(np.diff(k_sorted)) + 1
        tops = np.maximum.reduceat(y_sorted, np.r_[0, bounds]) + 0.5 * sim.l0
        v = st.velocity[fl]
        return {
            "bed_pressure": float(pb.mean()) if len(pb) else np.nan,
            "bed_pressure_std": float(pb.std()) if len(pb) else np.nan,
            "surface_min": float(tops.min()),
            "surface_max": float(tops.max()),
            "kinetic_energy": float(0.5 * (v * v).sum(axis=1).mean()),
        }
