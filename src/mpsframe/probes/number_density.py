"""The incompressibility error of the particle configuration (``number_density_error``)."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from mpsframe.components import Params, Probe
from mpsframe.state import FLUID


class NumberDensityErrorParams(Params):
    beta: float = Field(0.97, gt=0, lt=1, description="interior test: fluid particles with n >= beta n0 (the PPE's own free-surface threshold)")


class NumberDensityErrorProbe(Probe):
    """Number-density error of the interior fluid at the frame, from the positions reached.

    n_i = sum_{j != i} w(r_ij, re) is recomputed from the particles' positions at the
    frame (after the step's pressure correction), with the kernel and radius of the
    run, over every fluid, wall-layer and ghost neighbour; the interior fluid is the
    particles with n_i >= beta n0 (Koshizuka & Oka 1996's free-surface test). Output:

    - ``number_density_error_rms``: sqrt(mean((n_i/n0 - 1)^2)) over the interior [1];
    - ``number_density_error_mean``: mean(n_i/n0 - 1) (positive: compressed) [1];
    - ``number_density_error_max``: max |n_i/n0 - 1| [1].

    For projection MPS it is what the pressure solve leaves of the density error it
    was asked to remove (the source term gamma (n* - n0)/(n0 dt^2)), so it shows
    what a looser CG tolerance costs; for WC-MPS it is the compression the sound
    speed allows (about (U/c0)^2).
    """

    name = "number_density_error"
    Params = NumberDensityErrorParams
    #: a resting tank, 10 x 5 particles
    example_config = {"scene": {"name": "hydrostatic", "spacing": 0.02, "tank_length": 0.2, "water_depth": 0.1,
                                "tank_height": 0.2},
                      "probes": [{"name": "number_density_error"}]}

    def variables(self, sim):
        return {
            "number_density_error_rms": ((), {}, {"units": "1", "long_name": "RMS of n/n0 - 1 over the interior fluid (n >= beta n0)"}),
            "number_density_error_mean": ((), {}, {"units": "1", "long_name": "mean of n/n0 - 1 over the interior fluid (positive: compressed)"}),
            "number_density_error_max": ((), {}, {"units": "1", "long_name": "largest |n/n0 - 1| over the interior fluid"}),
        }

    def sample(self, sim):
        st = sim.state
        fluid = np.nonzero(st.kind == FLUID)[0]
        nl = sim.nl
        out = np.zeros(st.capacity)
        # the loop and short neighbour list of the step's own number density (every pair within re)
        sim.ops.number_density(st.position, nl.start, nl.short_end, nl.index, fluid, sim.re, sim.period, out)
        err = out[fluid] / sim.n0 - 1.0
        err = err[err >= self.params.beta - 1.0]
        if err.size == 0:
            return {"number_density_error_rms": np.nan, "number_density_error_mean": np.nan,
                    "number_density_error_max": np.nan}
        return {"number_density_error_rms": float(np.sqrt(np.mean(err * err))),
                "number_density_error_mean": float(err.mean()),
                "number_density_error_max": float(np.abs(err).max())}
