"""The stages of one MPS step and the declaration of what a component does in one.

A component contributes :class:`StageFunction` objects from its
``stage_functions(sim)`` method; the scheduler (:mod:`mpsframe.scheduler`)
orders them by :data:`STAGES`, then by the order of the components, and the step
runs exactly that list. A stage that no component contributes to is not run.

The stages, in step order (the fractional step of Koshizuka & Oka 1996; seed
eqs. 3.7-3.10)::

    before_step      boundary particles' velocities, inflow ramps
    neighbours       the neighbour list (Verlet reuse)
    forces           a = g + f_body + viscous and other explicit accelerations
    predict          u* = u^n + dt a, r* = r^n + dt u*
    number_density   n* at r* (and the surface asymmetry when someone reads it)
    pressure         p from n* (equation of state or Poisson equation)
    after_pressure   wall-layer and ghost pressures
    gradient         <grad p>
    correct          u^{n+1} = u* - (dt/rho) <grad p>, r^{n+1} = r* + dt (u^{n+1} - u*)
    stabilise        collision, shifting and other corrections of the new state
    after_positions  wrap, add and remove particles (periodic and open boundaries)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

STAGES = ("before_step", "neighbours", "forces", "predict", "number_density", "pressure", "after_pressure",
          "gradient", "correct", "stabilise", "after_positions")

#: quantities every run starts with (the scene's initial state), readable without a writer
INITIAL_FIELDS = ("position", "velocity", "pressure", "number_density", "kind", "ghost_parent", "dt", "time")


@dataclass
class StageFunction:
    """One thing a component does in one stage of the step.

    Attributes
    ----------
    stage : str
        One of :data:`STAGES`.
    name : str
        What it computes, as ``--explain`` prints it (e.g. ``"viscous acceleration"``).
    call : callable
        ``call(sim)``, run once per step.
    reads, writes : tuple of str
        The quantities it reads and writes (e.g. ``"velocity"``, ``"acceleration"``,
        ``"neighbours"``). A read that no stage function writes and that is not part
        of the initial state (:data:`INITIAL_FIELDS`, the components' state arrays)
        is a config error at set-up.
    pair_term : str, optional
        The name of a pair term (a sum over neighbours j of a function of the pair
        ij) that another function of the same stage may evaluate inside its own
        neighbour loop. When one does (see ``hosts``), the scheduler drops this
        function and tells the host to add the term (one neighbour pass instead of two).
    hosts : dict
        ``{pair_term: adopt}``: pair terms this function can evaluate in its own
        neighbour loop; ``adopt(component)`` is called at set-up with the
        component that declared the term, and from then on the host adds it.
    owner : str
        ``"kind name"`` of the component; filled in by the scheduler.
    """

    stage: str
    name: str
    call: Callable
    reads: tuple = ()
    writes: tuple = ()
    pair_term: str | None = None
    hosts: dict = field(default_factory=dict)
    owner: str = ""
    component: object = None
