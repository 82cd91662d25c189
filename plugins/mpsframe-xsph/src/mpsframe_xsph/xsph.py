"""The XSPH velocity correction (Monaghan 1989) in MPS form: a stabiliser of the stabilise stage."""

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
                           description="epsilon of the XSPH correction u_i += epsilon sum_j (u_j - u_i) w_ij / n0 "
                                       "(Monaghan 1989; dimensionless, 0 < epsilon <= 1)")


class XSPH(Stabiliser):
    """XSPH velocity correction of the fluid (Monaghan 1989), in MPS form.

    After the velocities and positions of the step are corrected, every fluid
    particle's velocity is moved towards the weighted mean of its fluid
    neighbours'::

        du_i = (epsilon / n0) sum_j (u_j - u_i) w(r_ij, re)      over fluid j with r_ij < re
        u_i <- u_i + du_i                                       (all du_i first: Jacobi)

    with w the run's kernel, re = ``kernel.re`` l0 and n0 the lattice number
    density. This is XSPH, u_i + epsilon sum_j (m_j / rho_ij) (u_j - u_i) W_ij
    (Monaghan 1989, J. Comput. Phys. 82, 1-15, "On the problem of penetration in
    particle methods"), with the SPH quadrature (m_j / rho_ij) W_ij replaced by the
    MPS one w_ij / n0 (equal particle volumes l0^d; sum_j w_ij / n0 = 1 in a full
    neighbourhood). Monaghan moves the particles with the smoothed velocity and
    keeps the unsmoothed one in the momentum equation; here the smoothed velocity
    replaces the particle velocity (a velocity filter of the new state; the
    positions of the step are not moved again). Walls and ghosts are not
    neighbours: the correction is a smoothing within the fluid only.

    Units: u and du in m s-1; epsilon, w and n0 dimensionless.

    Properties: du is antisymmetric over pairs (w_ij = w_ji), so the sum over the
    fluid of du_i is zero: the correction conserves the momentum of the fluid
    (equal masses rho l0^d) to round-off. It damps the velocity differences of
    neighbours: the kinetic energy of the fluid does not grow when epsilon n_i <= n0
    for every fluid particle (a sufficient condition; n_i its number density).

    Strength: sum_j (u_j - u_i) w_ij / n0 is (lambda / 2d) <lap u>_i, the MPS
    Laplacian with lambda at radius re, so one application is an explicit diffusion
    step of effective kinematic viscosity nu_eff = epsilon lambda / (2 d dt) [m2 s-1]:
    applied once per step, it grows as dt shrinks. At WC-MPS time steps it is
    strong: in the dam break of ``configs/dam_break_wc.yaml`` (a/20, dt about
    3.8e-5 s, lambda = 1.2 l0^2) epsilon = 0.3 gives nu_eff about 2e-2 m2 s-1 and
    the surge front at t = 0.2 s reaches 0.137 m instead of 0.251 m without the
    correction; epsilon = 0.01 gives 0.239 m, epsilon = 0.001 0.250 m.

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
    particle_variables = (var.particle("xsph_correction", "m s-1", "magnitude of the XSPH velocity correction of the last step",
                                       state_array=True),)
    example_config = {"stabilisers": [{"name": "xsph", "epsilon": 0.3}],
                      "output": {"variables": ["position", "velocity", "pressure", "kind", "xsph_correction"]}}

    def setup(self, sim) -> None:
        #: the loop template specialised for the run's kernel (inlined, cached on disk)
        self.loops = load_loops(self.loops_template, sim.kernel)
        self.du = np.zeros((sim.state.capacity, sim.dim))

    def stage_functions(self, sim) -> list:
        return [StageFunction("stabilise", "XSPH velocity correction", self.apply,
                              reads=("position", "velocity", "neighbours"), writes=("velocity",))]

    def particles_activated(self, sim, idx) -> None:
        sim.state.extra["xsph_correction"][idx] = 0.0

    def apply(self, sim) -> None:
        """Correct the fluid velocities of ``sim`` once, with the neighbour list of this step."""
        st, nl = sim.state, sim.nl
        magnitude = st.extra["xsph_correction"]
        self.loops.xsph_correction(st.position, st.velocity, st.kind, nl.start, nl.short_end, nl.index, sim.fluid_idx,
                                   self.params.epsilon, sim.re, sim.n0, sim.period, self.du)
        magnitude[:] = 0.0  # particles that left the fluid keep no stale value
        self.loops.apply_correction(st.velocity, self.du, sim.fluid_idx, magnitude)
