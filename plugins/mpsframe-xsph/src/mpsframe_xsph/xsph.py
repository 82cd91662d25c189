"""XSPH (Monaghan 1989) in MPS form: the fluid moves with a smoothed velocity; a stabiliser of the stabilise stage."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydantic import Field

from mpsframe import variables as var
from mpsframe.components import Params, Stabiliser
from mpsframe.operators.generate import load_loops
from mpsframe.stages import StageFunction


class XSPHParams(Params):
    epsilon: float = Field(0.3, gt=0, le=1.0,
                           description="epsilon of XSPH, dr_i/dt = u_i + epsilon sum_j (u_j - u_i) w_ij / n0 "
                                       "(Monaghan 1989; dimensionless, 0 < epsilon <= 1)")


class XSPH(Stabiliser):
    """XSPH (Monaghan 1989) in MPS form: the fluid moves with a smoothed velocity.

    After the velocities and positions of the step are corrected, every fluid
    particle moves on by dt times the difference between the weighted mean velocity
    of its fluid neighbours and its own::

        du_i = (epsilon / n0) sum_j (u_j - u_i) w(r_ij, re)      over fluid j with r_ij < re
        r_i <- r_i + dt du_i                                    (all du_i first: Jacobi)

    with w the run's kernel, re = ``kernel.re`` l0 and n0 the lattice number
    density. This is XSPH, dr_i/dt = u_i + epsilon sum_j (m_j / rho_ij) (u_j - u_i) W_ij
    (Monaghan 1989, J. Comput. Phys. 82, 1-15, "On the problem of penetration in
    particle methods"), with the SPH quadrature (m_j / rho_ij) W_ij replaced by the
    MPS one w_ij / n0 (equal particle volumes l0^d; sum_j w_ij / n0 = 1 in a full
    neighbourhood). As in Monaghan's method the particles are advected with the
    smoothed velocity while the momentum equation keeps the unsmoothed one: the
    velocities are not changed, so the correction adds no dissipation; it keeps
    neighbours from interpenetrating (a diffusion of the particle paths, not of
    momentum). Walls and ghosts are not neighbours: the smoothing is within the fluid.

    Units: u and du in m s-1, the displacement dt du in m; epsilon, w and n0 dimensionless.

    Properties: du is antisymmetric over pairs (w_ij = w_ji), so the sum over the
    fluid of du_i is zero: the centre of mass of the fluid does not move by the
    correction, and the velocities (hence the momentum) are untouched; a uniform
    velocity field gives du = 0. Monaghan uses epsilon = 0.5; the default here is 0.3.

    Output: ``xsph_correction``, |du_i| of the last step [m s-1] (0 outside the
    fluid and before the first step), written when ``output.variables`` lists it.
    Config: ``stabilisers: [{name: xsph, epsilon: 0.3}]``.

    Parameters
    ----------
    params : XSPHParams
        ``epsilon`` (0 < epsilon <= 1, default 0.3).
    config : SimulationConfig
        The whole run config.
    """

    name = "xsph"
    Params = XSPHParams
    #: the loop template of :meth:`apply` (specialised per kernel by ``load_loops``)
    loops_template = Path(__file__).with_name("xsph_loops.py")
    state_arrays = {"xsph_correction": ((), np.float64)}
    particle_variables = (var.particle("xsph_correction", "m s-1", "magnitude of the XSPH velocity difference of the last step",
                                       state_array=True),)
    example_config = {"stabilisers": [{"name": "xsph", "epsilon": 0.3}],
                      "output": {"variables": ["position", "velocity", "pressure", "kind", "xsph_correction"]}}

    def setup(self, sim) -> None:
        #: the loop template specialised for the run's kernel (inlined, cached on disk)
        self.loops = load_loops(self.loops_template, sim.kernel)
        self.du = np.zeros((sim.state.capacity, sim.dim))

    def stage_functions(self, sim) -> list:
        return [StageFunction("stabilise", "XSPH smoothed-velocity displacement", self.apply,
                              reads=("position", "velocity", "neighbours"), writes=("position",))]

    def particles_activated(self, sim, idx) -> None:
        sim.state.extra["xsph_correction"][idx] = 0.0

    def apply(self, sim) -> None:
        """Move the fluid of ``sim`` once by dt du, with the neighbour list of this step."""
        st, nl = sim.state, sim.nl
        magnitude = st.extra["xsph_correction"]
        self.loops.xsph_correction(st.position, st.velocity, st.kind, nl.start, nl.short_end, nl.index, sim.fluid_idx,
                                   self.params.epsilon, sim.re, sim.n0, sim.period, self.du)
        magnitude[:] = 0.0  # particles that left the fluid keep no stale value
        self.loops.apply_correction(st.position, self.du, sim.fluid_idx, sim.dt, magnitude)
