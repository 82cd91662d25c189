"""The pressure-gradient forms of the gradient stage (one per run, ``stabilisation.gradient``)."""

from __future__ import annotations

from pathlib import Path

from pydantic import Field

from mpsframe.components import GradientForm, Params
from mpsframe.operators.generate import load_loops

LOOPS = Path(__file__).with_name("gradient_loops.py")


class _GradientLoops(GradientForm):
    """A gradient form whose loops are those of :mod:`mpsframe.stabilisation.gradient_loops`."""

    def setup(self, sim) -> None:
        self.loops = load_loops(LOOPS, sim.kernel)


class DifferenceGradient(_GradientLoops):
    """<grad p>_i = (d/n0) sum_j (p_j - p_hat_i) r_ij / r_ij^2 w(r_ij, re), p_hat_i the
    smallest pressure within re (Koshizuka et al. 1998; seed eq. 3.5). The default."""

    name = "difference"
    example_config = {"stabilisation": {"gradient": "difference"}}

    def compute(self, sim) -> None:
        st, nl = sim.state, sim.nl
        self.loops.pressure_gradient_difference(st.position, nl.start, nl.short_end, nl.index, sim.fluid_idx, st.pressure,
                                             sim.re, sim.n0, sim.period, sim.grad)


class CorrectedParams(Params):
    correction_min_det: float = Field(
        0.3, gt=0, lt=1,
        description="corrective matrix used only where det(A_i) > this x (n0/d)^d; the plain d/n0 normalisation elsewhere")


class CorrectedGradient(_GradientLoops):
    """The difference gradient with the corrective matrix of Khayyer & Gotoh (2011)::

        <grad p>_i = (1/n0) [sum_j w r_ij (x) r_ij / r^2 / n0]^-1 sum_j (p_j - p_hat_i) r_ij / r^2 w

    exact for linear pressure fields in truncated (free-surface) neighbourhoods;
    where the matrix is near singular (det < correction_min_det (n0/d)^d) the plain
    d/n0 normalisation is used. Config: ``stabilisation.gradient: corrected``
    (or the older ``stabilisation.gradient_correction: true``).
    """

    name = "corrected"
    Params = CorrectedParams
    example_config = {"stabilisation": {"gradient": "corrected"}}

    def compute(self, sim) -> None:
        st, nl = sim.state, sim.nl
        self.loops.pressure_gradient_corrected(st.position, nl.start, nl.short_end, nl.index, sim.fluid_idx, st.pressure,
                                            sim.re, sim.n0, self.params.correction_min_det, sim.period, sim.grad)


class SymmetricGradient(_GradientLoops):
    """<grad p>_i = (d/n0) sum_j (p_i + p_j) r_ij / r_ij^2 w(r_ij, re): momentum-conserving
    (Oochi et al. 2010). Config: ``stabilisation.gradient: symmetric``."""

    name = "symmetric"
    example_config = {"stabilisation": {"gradient": "symmetric"}}

    def compute(self, sim) -> None:
        st, nl = sim.state, sim.nl
        self.loops.pressure_gradient(st.position, nl.start, nl.short_end, nl.index, sim.fluid_idx, st.pressure, st.pressure, 1,
                                  sim.re, sim.n0, sim.period, sim.grad)
