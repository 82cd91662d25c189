"""Periodic boundaries: the domain repeats along chosen axes."""

from __future__ import annotations

from typing import Optional

import numpy as np
from pydantic import Field

from mpsframe.components import BoundaryHandler, Params


class PeriodicParams(Params):
    lengths: Optional[list[float]] = Field(
        None, description="period length per axis [m] (0 = not periodic), e.g. [0.02, 0] for x in 2D; default: the scene's (scene.channel_length for the channel)")
    origin: Optional[list[float]] = Field(
        None, description="lower corner of the periodic box per axis [m]; default: the scene's (0)")


class PeriodicBoundary(BoundaryHandler):
    """Periodic axes: minimum-image neighbours and positions wrapped into the box.

    :meth:`period` returns the period vector, which the Simulation passes to the
    neighbour search (cells wrap) and to every operator loop (minimum image of
    r_ij), so a particle near x = 0 sees its neighbours near x = L. After the
    positions are updated, :meth:`after_positions` maps x back into
    [origin, origin + L) along each periodic axis. Periods and origin come from the
    params or from the scene (``layout.info["period"]``, ``["period_origin"]``).
    The scene's grid must start at the origin along a periodic axis and the period
    must hold at least 3 search radii.
    """

    name = "periodic"
    Params = PeriodicParams
    #: the channel scene (periodic along x), its period given explicitly
    example_config = {"scene": {"name": "channel", "spacing": 0.001, "channel_length": 0.012, "channel_height": 0.01,
                                "body_force": 0.08},
                      "fluid": {"gravity": 0.0}, "viscosity": {"model": "newtonian", "mu": 0.1},
                      "boundaries": {"periodic": {"lengths": [0.012, 0.0]}},
                      "time": {"end": 0.02}, "output": {"every": 0.01}}

    def _resolve(self, sim):
        d = sim.dim
        info = sim.layout.info
        lengths = self.params.lengths if self.params.lengths is not None else info.get("period")
        if lengths is None:
            raise ValueError("boundaries.periodic.lengths: required for a scene that declares no period")
        lengths = np.asarray(lengths, float)
        if lengths.shape != (d,) or (lengths < 0).any():
            raise ValueError(f"boundaries.periodic.lengths: given {lengths.tolist()}; expected {d} lengths >= 0 [m]")
        origin = self.params.origin if self.params.origin is not None else info.get("period_origin", np.zeros(d))
        origin = np.asarray(origin, float)
        if origin.shape != (d,):
            raise ValueError(f"boundaries.periodic.origin: given {origin.tolist()}; expected {d} values [m]")
        return lengths, origin

    def setup(self, sim) -> None:
        self.lengths, self.origin = self._resolve(sim)
        self.axes = np.nonzero(self.lengths > 0)[0]

    def period(self, sim):
        return self.lengths

    def after_positions(self, sim) -> None:
        st = sim.state
        active = sim.fluid_idx
        pos = st.position
        for k in self.axes:
            L, o = self.lengths[k], self.origin[k]
            x = pos[active, k]
            out = (x < o) | (x >= o + L)
            if out.any():
                idx = active[out]
                w = o + np.mod(pos[idx, k] - o, L)
                w[w >= o + L] = o  # np.mod can round up to L
                pos[idx, k] = w

