"""The pairwise collision model of Koshizuka et al. (1998): a stabiliser of the stabilise stage."""

from __future__ import annotations

from pydantic import Field

from mpsframe.components import Params, Stabiliser
from mpsframe.stabilisation import collision_loops
from mpsframe.stages import StageFunction


class CollisionParams(Params):
    distance: float = Field(0.5, gt=0, le=1.0, description="collision distance [multiples of spacing]")
    restitution: float = Field(0.2, ge=0, le=1.0, description="coefficient of restitution e")


class Collision(Stabiliser):
    """Pairs of particles closer than ``distance`` l0 that approach each other
    exchange momentum inelastically (restitution e) and are moved apart by the
    velocity change times dt (Koshizuka et al. 1998; Lee et al. 2011).
    Config: ``stabilisation.collision.enabled: true`` or ``stabilisers: [{name: collision}]``.
    """

    name = "collision"
    Params = CollisionParams
    example_config = {"stabilisers": [{"name": "collision"}]}

    def stage_functions(self, sim) -> list:
        return [StageFunction("stabilise", "particle collision", self.apply, reads=("position", "velocity", "neighbours"),
                              writes=("position", "velocity"))]

    def apply(self, sim) -> None:
        st, nl, pr = sim.state, sim.nl, self.params
        collision_loops.collision(st.position, st.velocity, st.kind, nl.start, nl.index, sim.fluid_idx, pr.distance * sim.l0,
                          pr.restitution, sim.dt, sim.period)
