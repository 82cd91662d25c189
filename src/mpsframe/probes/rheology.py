"""Probes of the rheology cases: dimensionless run-out and channel velocity profile."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from mpsframe.components import Params, Probe
from mpsframe.probes.basic import body_mask
from mpsframe.state import FLUID


class RunoutParams(Params):
    radius: float = Field(1.5, gt=0, description="neighbour radius of the body test [spacings] (as the front probe)")
    min_neighbours: int = Field(2, ge=0, description="fluid neighbours a particle needs to count as body")


class RunoutProbe(Probe):
    """Dimensionless run-out of a dam break (seed Figures 4-2 and 4-11):

    runout_distance x' = (x_front - L)/H and runout_time T = t (g/H)**0.5,
    with x_front the front of the connected body (definition of the ``front``
    probe: largest x of the particles with >= ``min_neighbours`` fluid neighbours
    within ``radius`` spacings, plus half a spacing), L the initial column length
    (``scene.column_width``) and H its height (``scene.column_height``).
    """

    name = "runout"
    Params = RunoutParams
    #: needs the dam break (scene.column_width and column_height)
    example_config = {"scene": {"name": "dam_break", "spacing": 0.05715 / 10}, "probes": [{"name": "runout"}]}

    def setup(self, sim):
        info = sim.layout.info
        self.L = info["column_width"]
        self.H = info["column_height"]
        self.g = self.config.fluid.gravity

    def variables(self, sim):
        return {
            "runout_distance": ((), {}, {"units": "1", "long_name": "dimensionless run-out x' = (x_front - L)/H"}),
            "runout_time": ((), {}, {"units": "1", "long_name": "dimensionless time T = t (g/H)^0.5"}),
        }

    def sample(self, sim):
        pos = sim.state.position[sim.state.kind == FLUID]
        mask = body_mask(pos, sim.l0, self.params.radius, self.params.min_neighbours)
        x = pos[mask, 0].max() + 0.5 * sim.l0 if mask.any() else np.nan
        return {"runout_distance": (x - self.L) / self.H, "runout_time": sim.time * np.sqrt(self.g / self.H)}


class ChannelProfileParams(Params):
    pass


class ChannelProfileProbe(Probe):
    """Streamwise velocity of a channel averaged over bands one spacing thick.

    profile_velocity(time, band) [m s-1]: mean u_x of the fluid particles whose
    height above the lower plate lies in [k l0, (k+1) l0) (band k);
    profile_height(time, band) [m]: the band centres (k + 1/2) l0 (constant).
    For the ``channel`` scene.
    """

    name = "channel_profile"
    Params = ChannelProfileParams
    #: needs the channel scene (its channel_height)
    example_config = {"scene": {"name": "channel", "spacing": 0.001, "channel_length": 0.012, "channel_height": 0.01,
                                "body_force": 0.08},
                      "fluid": {"gravity": 0.0}, "viscosity": {"model": "newtonian", "mu": 0.1},
                      "probes": [{"name": "channel_profile"}], "time": {"end": 0.02}, "output": {"every": 0.01}}

    def setup(self, sim):
        self.height = sim.layout.info["channel_height"]
        self.nb = int(round(self.height / sim.l0))
        self.centres = (np.arange(self.nb) + 0.5) * sim.l0

    def variables(self, sim):
        dims = {"band": self.nb}
        return {
            "profile_velocity": (("band",), dims, {"units": "m s-1", "long_name": "band-averaged streamwise velocity"}),
            "profile_height": (("band",), dims, {"units": "m", "long_name": "band centre height above the lower plate"}),
        }

    def sample(self, sim):
        st = sim.state
        fl = sim.fluid_idx
        z = st.position[fl, -1]
        idx = np.clip(np.floor(z / sim.l0).astype(np.int64), 0, self.nb - 1)
        count = np.bincount(idx, minlength=self.nb)
        u = np.bincount(idx, weights=st.velocity[fl, 0], minlength=self.nb) / np.maximum(count, 1)
        return {"profile_velocity": u, "profile_height": self.centres}
