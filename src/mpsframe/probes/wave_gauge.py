"""The ``wave_gauge`` probe: the free-surface height a capacitance wave probe reads, as a time series."""

from __future__ import annotations

import math
from typing import Optional

import numpy as np
from pydantic import Field

from mpsframe.errors import ConfigError
from mpsframe.operators.generate import load_loops
from mpsframe.probes.sensors import LOOPS, PointSensor, PointSensorParams


class WaveGaugeParams(PointSensorParams):
    points: list[list[float]] = Field(..., min_length=1, description="horizontal positions of the gauges [m]: [x] in 2D, "
                                                                     "[x, y] in 3D")
    bottom: Optional[float] = Field(None, description="lower end of the gauge [m]; default the bed of the scene: half a "
                                                      "spacing above the lower edge of its fluid box (layout.fluid_lo)")
    top: Optional[float] = Field(None, description="upper end of the gauge [m]; default the top of the scene's "
                                                   "neighbour-search grid (layout.grid_hi)")
    wet_fraction: float = Field(0.5, gt=0, le=1, description="a point of the gauge is wet where the fluid number density "
                                                             "is at least this fraction of n0")
    spray_fraction: float = Field(0.5, ge=0, le=1, description="fluid particles whose own number density n_j is below "
                                                               "this fraction of n0 (isolated particles, spray) are "
                                                               "left out of the sum; 0 counts every particle")


class WaveGauge(PointSensor):
    """Free-surface height at fixed horizontal positions [m], as a capacitance wave probe reads it.

    A capacitance (or resistance) probe is a vertical wire whose signal is
    proportional to its wetted length. The gauge samples its vertical line from
    ``bottom`` to ``top`` at points z_k = bottom + (k + 1/2) dz, dz = l0/4. A
    point x is wet when the fluid number density there reaches a fraction of
    the reference number density n0 of the run::

        n(x) = sum_j w(|x - x_j|, re) >= wet_fraction n0

    (the run's kernel w and gradient radius re; j over the fluid particles),
    and the height is the wetted length above the bottom::

        eta = bottom + (number of wet points) dz

    In the bulk n(x) = n0; at a flat free surface it falls through n0/2 about
    half a spacing above the top row of particles, where the surface of the
    continuum lies (measured at rest: the depth to within l0/2). Droplets and a
    splash above the surface add their wetted length, as they would on a real
    wire. An isolated particle is not water that a wire would see: with the
    spiky kernel its own peak density w(0) is 1.40 n0 (re = 2.1 l0), which
    would wet 1.2 l0 of the line, so particles whose own number density n_j
    (``number_density`` of the step) is below ``spray_fraction`` n0 are left out
    of the sum (``spray_fraction: 0`` counts them). A dry gauge reads ``bottom``.

    Variable: ``{label}`` [m] over (``{label}_time``, ``{label}_point``);
    ``{label}_position`` (point, dim) is the foot of each gauge (its horizontal
    position and ``bottom``).

    It is the MPS counterpart of the free-surface gauges of SPH post-processing
    tools, which search a vertical line for where a kernel-interpolated mass
    falls below a fraction of its bulk value (e.g. the DualSPHysics MeasureTool:
    Crespo et al. 2015, Comput. Phys. Commun. 187:204-216); the number density
    is that mass divided by the particle mass.
    """

    name = "wave_gauge"
    Params = WaveGaugeParams
    reads = ("position", "number_density")
    point_coordinates = "horizontal"
    #: a gauge in the column of the default dam break and one ahead of it
    example_config = {"scene": {"name": "dam_break", "spacing": 0.05715 / 10},
                      "probes": [{"name": "wave_gauge", "label": "gauge", "every": 0.001, "points": [[0.03], [0.2]]}]}

    def setup(self, sim) -> None:
        super().setup(sim)
        pr, l0 = self.params, sim.l0
        self.bottom = pr.bottom if pr.bottom is not None else float(sim.layout.fluid_lo[-1]) + 0.5 * l0
        self.top = pr.top if pr.top is not None else float(sim.layout.grid_hi[-1])
        if not self.top > self.bottom:
            raise ConfigError(f"{self.key}.top: given {self.top:g} m with bottom {self.bottom:g} m; "
                              "the top of the gauge must lie above its bottom")
        self.dz = 0.25 * l0
        nz = max(1, math.ceil((self.top - self.bottom) / self.dz - 1e-9))
        self.z = self.bottom + (np.arange(nz) + 0.5) * self.dz
        self.foot = np.column_stack([self.points, np.full(len(self.points), self.bottom)])
        self.rmin = 1e-6 * l0 if sim.kernel.singular else 0.0
        self.loops = load_loops(LOOPS, sim.kernel)
        self.threshold = pr.wet_fraction * sim.n0

    def series_variables(self, sim):
        return self.point_series("m", "free-surface height (wetted length of the gauge above its bottom)", self.foot)

    def measure(self, sim) -> dict:
        st = sim.state
        fl = sim.fluid_idx
        if self.params.spray_fraction > 0:
            fl = fl[st.number_density[fl] >= self.params.spray_fraction * sim.n0]
        n = np.zeros(len(self.z))
        out = np.empty(len(self.points))
        for k, foot in enumerate(self.points):
            self.loops.line_density(foot, self.bottom, self.dz, st.position, fl, sim.re, self.rmin, sim.period, n)
            out[k] = self.bottom + np.count_nonzero(n >= self.threshold) * self.dz
        return {self.label: out}
