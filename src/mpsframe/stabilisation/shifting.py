"""Particle shifting: a stabiliser of the stabilise stage, after the positions are corrected."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydantic import Field

from mpsframe import integrate
from mpsframe import variables as var
from mpsframe.components import Params, Stabiliser
from mpsframe.operators.generate import load_loops
from mpsframe.stages import StageFunction


LOOPS = Path(__file__).with_name("shifting_loops.py")


class ShiftingParams(Params):
    coefficient: float = Field(
        2.0, gt=0, le=10.0,
        description="A in dr_i = -A l0 |u|max dt <grad C>_i, i.e. A l0^2 CFL Ma with CFL = c0 dt/l0 and Ma = |u|max/c0 "
                    "(Skillen et al. 2013; Jandaghian & Shakibaeinia 2020: A = 2, range 1-6)")
    surface_threshold: float = Field(
        0.97, gt=0, le=1.0,
        description="particles with n* < this x n0 shift only tangentially to the free surface (Lind et al. 2012)")
    max_shift: float = Field(0.1, gt=0, le=0.5, description="largest shift of one step [spacings]")


class ParticleShifting(Stabiliser):
    """Fickian shift of the fluid particles.

    dr_i = -A l0 |u|max dt <grad C>_i with C = n*/n0 and
    <grad C>_i = (d/n0) sum_j (C_i + C_j) r_ij w / r**2 (Lind et al. 2012, in the MPS
    form of Jandaghian & Shakibaeinia 2020), tangential only where n* < surface_threshold
    n0, capped at max_shift l0 per step (operator ``particle_shift``). The
    concentration is the number density n* of the step; velocities are not corrected
    (the shift of one step is a small fraction of a spacing).

    Reports ``shift_max`` per frame: the largest shift of one step since the previous
    frame [spacings]. Config: ``stabilisation.shifting.enabled: true`` or
    ``stabilisers: [{name: shifting}]``.
    """

    name = "shifting"
    Params = ShiftingParams
    example_config = {"stabilisers": [{"name": "shifting"}]}

    def setup(self, sim) -> None:
        self.loops = load_loops(LOOPS, sim.kernel)
        self.shift = np.zeros((sim.state.capacity, sim.dim))
        self.shift_max = 0.0

    def stage_functions(self, sim) -> list:
        return [StageFunction("stabilise", "particle shifting", self.apply,
                              reads=("position", "number_density", "neighbours"), writes=("position",))]

    def step_variables(self, sim) -> list:
        return [var.step("shift_max", "1", "largest particle shift of one step since the last frame [spacings]")]

    def step_values(self, sim) -> dict:
        return {"shift_max": self.shift_max}

    def frame_written(self, sim) -> None:
        self.shift_max = 0.0

    def apply(self, sim) -> None:
        """Shift the fluid of ``sim`` once, with the neighbour list of this step."""
        sh, st, nl = self.params, sim.state, sim.nl
        umax = sim.umax  # the largest fluid speed of this step's dt choice
        if umax is None:  # a step not preceded by compute_dt
            umax = float(integrate.max_speed(st.velocity, sim.fluid_idx))
        diffusivity = sh.coefficient * sim.l0 * umax * sim.dt
        self.loops.particle_shift(st.position, st.kind, st.number_density, nl.start, nl.short_end, nl.index, sim.fluid_idx,
                               sim.re, sim.n0, diffusivity, sh.surface_threshold * sim.n0, sh.max_shift * sim.l0,
                               sim.period, self.shift)
        moved = integrate.displace(st.position, self.shift, sim.fluid_idx) / sim.l0
        self.shift_max = max(self.shift_max, moved)
