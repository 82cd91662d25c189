"""All loop modules of the built-in components specialised for one kernel, as one namespace (for operator tests)."""

from types import SimpleNamespace

from mpsframe.boundaries.wall import LOOPS as WALL
from mpsframe.operators import load_operators
from mpsframe.operators.generate import load_loops
from mpsframe.pressure.eos import LOOPS as EOS
from mpsframe.pressure.ppe import LOOPS as PPE
from mpsframe.stabilisation.artificial_viscosity import LOOPS as AV
from mpsframe.stabilisation import collision_loops
from mpsframe.stabilisation.gradient import LOOPS as GRADIENT
from mpsframe.stabilisation.shifting import LOOPS as SHIFTING
from mpsframe.viscosity.common import LOOPS as VISCOSITY

TEMPLATES = (WALL, EOS, PPE, AV, GRADIENT, SHIFTING, VISCOSITY)


def all_loops(kernel) -> SimpleNamespace:
    """The core operators and every built-in component's loops for ``kernel``."""
    ns = SimpleNamespace()
    for module in (load_operators(kernel), collision_loops, *(load_loops(t, kernel) for t in TEMPLATES)):
        for name, value in vars(module).items():
            if not name.startswith("_") and callable(value):
                setattr(ns, name, value)
    return ns
