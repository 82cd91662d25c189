"""Weakly-compressible MPS: pressure from the Tait equation of state on n/n0."""

from __future__ import annotations

from pathlib import Path
from typing import Literal, Optional

import numpy as np
from numba import njit
from pydantic import Field

from mpsframe.components import Params, PressureSolver
from mpsframe.operators.generate import load_loops

LOOPS = Path(__file__).with_name("eos_loops.py")


class EOSParams(Params):
    sound_speed: Optional[float] = Field(None, gt=0, description="artificial sound speed c0 [m s-1]; default sound_speed_factor x the scene's velocity scale")
    sound_speed_factor: float = Field(10.0, gt=0, description="c0 = factor x velocity scale when sound_speed is not given (Mach <= 0.1)")
    gamma: float = Field(7.0, gt=0, description="Tait exponent")
    beta: float = Field(0.96, gt=0, lt=1, description="free-surface threshold: n* < beta n0 gives p = 0 (seed eq. 3.20)")
    surface_asymmetry: Optional[float] = Field(
        0.2, gt=0,
        description="second free-surface criterion: neighbourhood asymmetry |sum r_ij w|/(n0 l0) above this gives p = 0 (catches surface particles beside dry walls); null = off")
    surface_depth: float = Field(
        0.0, ge=0, le=1,
        description="free-surface particles take p = rho |g| surface_depth l0 instead of 0 (and it is the floor of clipped and dry-wall pressures): their depth below the free surface in spacings (0 = the MPS convention; 0.5 puts the surface half a spacing above their centres, removing the O(l0/2H) hydrostatic bias)")
    clip_negative: bool = Field(True, description="set negative pressures to 0")
    number_density: Literal["summation", "continuity"] = Field(
        "summation",
        description="n in the EOS: the kernel sum at r* (seed, Shakibaeinia & Jin 2010), or advanced by the continuity equation with a diffusive term (surface detection still uses the kernel sum)",
    )
    diffusion: float = Field(0.1, ge=0, description="continuity mode: diffusion coefficient delta, kappa = delta l0 c0 [m2 s-1]")


@njit(cache=True, inline="always")
def _power(x, gamma, igamma):
    """x**gamma; for an integral exponent 1 <= igamma <= 16 (igamma > 0) by repeated
    squaring, a few multiplications instead of a pow call (agrees to a few ulp)."""
    if igamma <= 0:
        return x ** gamma
    r = 1.0
    b = x
    n = igamma
    while n > 0:
        if n & 1:
            r *= b
        n >>= 1
        if n > 0:
            b *= b
    return r


def integral_exponent(gamma: float) -> int:
    """gamma as an int when it is integral and in 1..16 (the fast path of ``_power``), else 0."""
    return int(gamma) if float(gamma).is_integer() and 1 <= gamma <= 16 else 0


@njit(cache=True)
def tait_pressure(n, asym, asym_max, targets, n0, rho, c0, gamma, beta, clip, p_surface, out, igamma=0):
    """p_i = (rho c0**2 / gamma) [(n_i/n0)**gamma - 1]; p = ``p_surface`` on the free
    surface, where n_i < beta n0, or n_i < n0 and the neighbourhood asymmetry exceeds
    ``asym_max``.

    Shakibaeinia & Jin (2010); seed eq. 3.16; Monaghan (1994).
    """
    b = rho * c0 * c0 / gamma
    for t in range(targets.shape[0]):
        i = targets[t]
        ratio = n[i] / n0
        if ratio < beta or (ratio < 1.0 and asym[i] > asym_max):
            out[i] = p_surface
            continue
        p = b * (_power(ratio, gamma, igamma) - 1.0)
        if clip and p < p_surface:
            p = p_surface
        out[i] = p


@njit(cache=True)
def tait_continuity(n_ev, n_sum, asym, asym_max, targets, n0, rho, c0, gamma, beta, clip, p_surface, out):
    """Tait pressure on the continuity number density; free surface from the kernel sum."""
    b = rho * c0 * c0 / gamma
    for t in range(targets.shape[0]):
        i = targets[t]
        if n_sum[i] < beta * n0 or (n_sum[i] < n0 and asym[i] > asym_max):
            out[i] = p_surface
            continue
        p = b * ((n_ev[i] / n0) ** gamma - 1.0)
        if clip and p < p_surface:
            p = p_surface
        out[i] = p


class EOSSolver(PressureSolver):
    """WC-MPS pressure: Tait equation of state on the particle number density.

    p = (rho c0^2/gamma) [(n*/n0)^gamma - 1] (seed eq. 3.16, Shakibaeinia & Jin 2010),
    free-surface particles (n* < beta n0) at p = 0, negative pressures clipped.
    The acoustic limit dt <= C l0 / c0 applies.
    """

    name = "eos"
    Params = EOSParams
    computes = "Tait equation of state"
    acoustic = True

    example_config = {"pressure": {"solver": "eos", "number_density": "continuity"}}

    def density_ratio(self, p):
        pr = self.params
        return (1.0 + pr.gamma * np.asarray(p) / (self.config.fluid.density * self.c0**2)) ** (1.0 / pr.gamma)

    def sound_speed_for(self, velocity_scale: float) -> float:
        """c0 = ``sound_speed`` when given, else ``sound_speed_factor`` x U."""
        pr = self.params
        return float(pr.sound_speed) if pr.sound_speed else pr.sound_speed_factor * velocity_scale

    def setup(self, sim) -> None:
        self.loops = load_loops(LOOPS, sim.kernel)
        self.c0 = sim.sound_speed
        #: pressure of free-surface particles [Pa]: rho |g| surface_depth l0
        self.p_surface = float(self.config.fluid.density * np.linalg.norm(sim.gvec) * self.params.surface_depth * sim.l0)
        sim.couplings.surface_pressure = self.p_surface
        self.reads_surface_asymmetry = self.params.surface_asymmetry is not None
        # the neighbourhood asymmetry, filled by the number-density pass when the criterion is on
        self.asym = sim.couplings.surface_asymmetry() if self.reads_surface_asymmetry else np.zeros(sim.state.capacity)
        if self.params.number_density == "continuity":
            st = sim.state
            self.n_ev = st.add_array("number_density_continuity")
            self.n_ev[:] = sim.n0 * self.density_ratio(np.maximum(st.pressure, 0.0))

    def particles_activated(self, sim, idx) -> None:
        """Entering particles take the continuity number density of their pressure."""
        if self.params.number_density == "continuity":
            p = sim.state.pressure[idx]
            self.n_ev[idx] = sim.n0 * np.asarray(self.density_ratio(np.maximum(p, 0.0)), float)

    def compute(self, sim) -> None:
        pr = self.params
        st = sim.state
        # the asymmetry was filled by the number-density pass (``couplings.surface_asymmetry``)
        amax = pr.surface_asymmetry if pr.surface_asymmetry is not None else np.inf
        if pr.number_density == "continuity":
            self.loops.continuity_number_density(
                st.position, st.velocity, st.kind, sim.nl.start, sim.nl.index, sim.fluid_idx, self.n_ev,
                sim.re, sim.re_lap, sim.n0, sim.n0_lap, sim.lam, pr.diffusion * sim.l0 * self.c0, self.c0,
                sim.gvec, sim.dt, sim.period)
            tait_continuity(self.n_ev, st.number_density, self.asym, amax, sim.fluid_idx, sim.n0, self.config.fluid.density,
                            self.c0, pr.gamma, pr.beta, pr.clip_negative, self.p_surface, st.pressure)
            return
        tait_pressure(st.number_density, self.asym, amax, sim.pressure_targets, sim.n0, self.config.fluid.density,
                      self.c0, pr.gamma, pr.beta, pr.clip_negative, self.p_surface, st.pressure,
                      integral_exponent(pr.gamma))
