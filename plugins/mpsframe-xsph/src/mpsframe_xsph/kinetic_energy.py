"""The kinetic energy of the fluid: a probe sampled at every output frame."""

from __future__ import annotations

import numpy as np

from mpsframe.components import Probe


class KineticEnergyProbe(Probe):
    """Kinetic energy of the fluid at each output frame::

        E_k = sum_i 0.5 rho V_i |u_i|^2      over fluid particles, V_i = l0^d

    with rho = ``fluid.density`` [kg m-3] and l0 = ``scene.spacing`` [m] (every
    particle carries the volume of its lattice cell). In 2D this is the energy per
    unit depth, in J m-1; in 3D it is in J. Config: ``probes: [{name: kinetic_energy}]``
    (a ``probes`` list replaces the scene's default probes: list ``front`` too to keep it).
    Not together with the ``tank`` probe, whose ``kinetic_energy`` is the mean specific
    kinetic energy [m2 s-2]: two variables of one name cannot be written to one file.
    """

    name = "kinetic_energy"
    example_config = {"probes": [{"name": "front"}, {"name": "kinetic_energy"}]}

    def variables(self, sim):
        units, what = ("J m-1", "per unit depth") if sim.dim == 2 else ("J", "")
        return {"kinetic_energy": ((), {}, {"units": units,
                                            "long_name": " ".join(f"kinetic energy of the fluid {what}".split())})}

    def sample(self, sim):
        v = sim.state.velocity[sim.fluid_idx]
        volume = sim.l0 ** sim.dim
        return {"kinetic_energy": float(0.5 * self.config.fluid.density * volume * np.einsum("ij,ij->", v, v))}
