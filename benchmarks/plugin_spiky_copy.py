"""A third-party-style kernel plugin for ``bench_plugin_kernel.py``: the built-in
``spiky`` kernel, w = (1 - r/re)**3, written again outside the package and registered
through the same ``mpsframe_register`` hook an entry-point plugin uses."""

from numba import njit

from mpsframe.hookspecs import hookimpl
from mpsframe.kernels import Kernel


@njit(cache=True, inline="always")
def spiky_copy(r, re):
    """(1 - r/re)**3 for r < re (Shakibaeinia & Jin 2010), as ``mpsframe.kernels.builtin.spiky``."""
    if r >= re:
        return 0.0
    q = 1.0 - r / re
    return q * q * q


@hookimpl
def mpsframe_register(registry):
    registry.add("kernel", Kernel("spiky_copy", spiky_copy, {2: 1.0 / 7.0, 3: 3.0 / 14.0}, "copy of spiky, as a plugin"))
