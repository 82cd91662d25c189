"""An mpsframe plugin: XSPH (the fluid moves with a smoothed velocity) and the fluid's kinetic energy.

Install with ``pip install plugins/mpsframe-xsph``; then ``stabilisers: [{name: xsph}]``
selects the stabiliser (and ``output.variables: [..., xsph_correction]`` writes its
per-particle correction), ``probes: [{name: kinetic_energy}]`` the probe. Each
component is one file; this module registers them, one line each.
"""

from mpsframe.hookspecs import hookimpl

from mpsframe_xsph.kinetic_energy import KineticEnergyProbe
from mpsframe_xsph.xsph import XSPH

__version__ = "0.1.0"


@hookimpl
def mpsframe_register(registry):
    registry.add("stabiliser", XSPH)
    registry.add("probe", KineticEnergyProbe)
