"""Monaghan's artificial viscosity in MPS form: an acoustic damping term of the forces stage."""

from __future__ import annotations

from pathlib import Path

from pydantic import Field

from mpsframe.components import Params, Stabiliser
from mpsframe.operators.generate import load_loops
from mpsframe.stages import StageFunction


LOOPS = Path(__file__).with_name("artificial_viscosity_loops.py")


class ArtificialViscosityParams(Params):
    alpha: float = Field(0.1, gt=0, le=1.0, description="alpha of Monaghan's artificial viscosity (acoustic damping)")


class ArtificialViscosity(Stabiliser):
    """Artificial viscosity (Monaghan 1992), in the MPS form of the seed::

        a_i += (d/n0) sum_j alpha c0 l0 (u_ij . r_ij) / (r_ij^2 + eps l0^2) r_ij/r_ij^2 w(r_ij, re)    (approaching pairs only)

    It is a pair term (``pair_term="artificial_viscosity"``): a viscosity model
    whose neighbour loop hosts it (the Newtonian model) evaluates it in the same
    pass; otherwise it runs as a pass of its own (operator ``artificial_viscosity``).
    Config: ``stabilisation.artificial_viscosity: alpha`` (0 = off) or
    ``stabilisers: [{name: artificial_viscosity, alpha: ...}]``.
    """

    name = "artificial_viscosity"
    Params = ArtificialViscosityParams
    example_config = {"stabilisers": [{"name": "artificial_viscosity", "alpha": 0.05}]}

    def setup(self, sim) -> None:
        self.loops = load_loops(LOOPS, sim.kernel)

    def stage_functions(self, sim) -> list:
        return [StageFunction("forces", "artificial viscosity", self.apply, reads=("position", "velocity", "neighbours"),
                              writes=("acceleration",), pair_term="artificial_viscosity")]

    def apply(self, sim) -> None:
        st, nl = sim.state, sim.nl
        self.loops.artificial_viscosity(st.position, st.velocity, st.kind, nl.start, nl.short_end, nl.index, sim.fluid_idx,
                                     self.params.alpha, sim.sound_speed, sim.l0, sim.re, sim.n0, sim.period, sim.acc)
