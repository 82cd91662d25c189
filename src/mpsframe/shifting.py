"""Particle shifting: a stabiliser the step applies after the positions are corrected."""

from __future__ import annotations

import numpy as np

from mpsframe import integrate


class ParticleShifting:
    """Fickian shift of the fluid particles (``stabilisation.shifting``).

    dr_i = -A l0 |u|max dt <grad C>_i with C = n*/n0 and
    <grad C>_i = (d/n0) sum_j (C_i + C_j) r_ij w / r**2 (Lind et al. 2012, in the MPS
    form of Jandaghian & Shakibaeinia 2020), tangential only where n* < surface_threshold
    n0, capped at max_shift l0 per step (operator ``particle_shift``). The
    concentration is the number density n* of the step; velocities are not corrected
    (the shift of one step is a small fraction of a spacing).

    Reports ``shift_max`` per frame: the largest shift of one step since the previous
    frame [spacings] (a per-frame statistic, reset through ``frame_written``).
    """

    STEP_VARIABLES = {
        "shift_max": ((), "f8", {"units": "1", "long_name": "largest particle shift of one step since the last frame [spacings]"}),
    }

    def __init__(self, params, sim):
        self.params = params
        self.shift = np.zeros((sim.state.capacity, sim.dim))
        sim.stats["shift_max"] = 0.0

    def step_variables(self) -> dict:
        return dict(self.STEP_VARIABLES)

    def frame_written(self, sim) -> None:
        sim.stats["shift_max"] = 0.0

    def apply(self, sim, dt: float) -> None:
        """Shift the fluid of ``sim`` once, with the neighbour list of this step."""
        sh, st, nl = self.params, sim.state, sim.nl
        umax = sim.umax  # the largest fluid speed of this step's dt choice
        if umax is None:  # a step not preceded by compute_dt
            umax = float(integrate.max_speed(st.velocity, sim.fluid_idx))
        diffusivity = sh.coefficient * sim.l0 * umax * dt
        sim.ops.particle_shift(st.position, st.kind, st.number_density, nl.start, nl.short_end, nl.index, sim.fluid_idx,
                               sim.re, sim.n0, diffusivity, sh.surface_threshold * sim.n0, sh.max_shift * sim.l0,
                               sim.period, self.shift)
        moved = integrate.displace(st.position, self.shift, sim.fluid_idx) / sim.l0
        sim.stats["shift_max"] = max(sim.stats["shift_max"], moved)
