"""The fractional step of MPS itself: the stage functions every run has.

Koshizuka & Oka (1996); seed eqs. 3.7-3.10. The step predicts with the explicit
accelerations, computes the pressure from the predicted state and corrects
with its gradient::

    a   = g + f_body (+ the forces stage's other terms)
    u*  = u^n + dt a ;  r* = r^n + dt u*                       (fluid only)
    n*  = sum_j w(|r*_ij|, re)                                 (seed eq. 3.1)
    u^{n+1} = u* - (dt/rho) <grad p> ;  r^{n+1} = r* + dt (u^{n+1} - u*)

This component also declares the per-particle state variables (position,
velocity, pressure, number density, kind) and the per-frame step record (dt,
the limit that set it, the step count).
"""

from __future__ import annotations

import numpy as np

from mpsframe import integrate
from mpsframe.components import Component
from mpsframe.stages import StageFunction
from mpsframe.state import KIND_NAMES
from mpsframe.timestep import LIMITS
from mpsframe import variables as var


class FractionalStep(Component):
    """The MPS fractional step (always part of the plan; not chosen in the config)."""

    name = "mps"
    particle_variables = (
        var.particle("position", "m", "particle position", ("dim",)),
        var.particle("velocity", "m s-1", "particle velocity", ("dim",)),
        var.particle("pressure", "Pa", "pressure"),
        var.particle("number_density", "1", "particle number density n_i"),
        var.particle("kind", None, "particle kind", dtype="i1", flag_values=np.arange(len(KIND_NAMES), dtype=np.int8),
                     flag_meanings=" ".join(KIND_NAMES)),
    )

    def particle_values(self, sim, name: str):
        st = sim.state
        return {"position": st.position, "velocity": st.velocity, "pressure": st.pressure,
                "number_density": st.number_density, "kind": st.kind}[name]

    def step_variables(self, sim) -> list:
        return [
            var.step("dt", "s", "time step used in the last step before the frame"),
            var.step("dt_limit", None, "limit that set dt", dtype="i1", flag_values=np.arange(len(LIMITS), dtype=np.int8),
                     flag_meanings=" ".join(LIMITS)),
            var.step("step", "1", "steps completed at the frame", dtype="i8"),
        ]

    def step_values(self, sim) -> dict:
        return {"dt": sim.dt, "dt_limit": sim.dt_limit, "step": sim.steps}

    # ---------------------------------------------------------------- the step
    def stage_functions(self, sim) -> list:
        asym = sim.couplings.surface_asymmetry() if sim.couplings.asymmetry_requested else None
        if asym is not None:
            def number_density(s, asym=asym):
                st, nl = s.state, s.nl
                s.ops.number_density_asymmetry(st.position, nl.start, nl.short_end, nl.index, s.density_targets, s.re,
                                               s.n0, s.l0, s.period, st.number_density, asym)
            nd_writes = ("number_density", "surface_asymmetry")
        else:
            def number_density(s):
                st, nl = s.state, s.nl
                s.ops.number_density(st.position, nl.start, nl.short_end, nl.index, s.density_targets, s.re, s.period,
                                     st.number_density)
            nd_writes = ("number_density",)
        return [
            StageFunction("neighbours", "neighbour list (Verlet reuse)", lambda s: s.update_neighbors(),
                          reads=("position",), writes=("neighbours",)),
            StageFunction("forces", "gravity and body force", self._body_force, writes=("acceleration",)),
            StageFunction("predict", "u* = u + dt a, r* = r + dt u*", self._predict,
                          reads=("acceleration", "velocity", "position"), writes=("velocity", "position", "neighbours")),
            StageFunction("number_density", "number density n*", number_density,
                          reads=("position", "neighbours"), writes=nd_writes),
            StageFunction("correct", "u = u* - dt/rho grad p, r = r* + dt du", self._correct,
                          reads=("pressure_gradient", "velocity", "position"), writes=("velocity", "position")),
        ]

    @staticmethod
    def _body_force(sim) -> None:
        integrate.set_body_force(sim.acc, sim.fluid_idx, sim.gvec + sim.body_force)

    @staticmethod
    def _predict(sim) -> None:
        st = sim.state
        moved = integrate.predict(st.position, st.velocity, sim.acc, sim.fluid_idx, sim.dt)
        # the prediction moved no particle by more than ``moved``: while the displacement
        # measured at the start of the step plus ``moved`` stays within half the skin, the
        # list is still valid and the second displacement scan is skipped (same decision)
        if sim.nl is None or sim.displacement + moved > 0.5 * sim.skin * (1.0 - 1e-9):
            sim.update_neighbors()

    @staticmethod
    def _correct(sim) -> None:
        st = sim.state
        integrate.correct(st.position, st.velocity, sim.grad, sim.fluid_idx, sim.dt, sim.rho)
