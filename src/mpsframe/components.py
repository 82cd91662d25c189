"""Base classes of the component kinds other than kernels.

A component is a class with a registered ``name`` and a pydantic ``Params``
model (its config section's keys, ``extra="forbid"``). The simulation creates
one instance per run with the validated params. Components declare what they
need (``needs_*`` flags, ``state_arrays``) so that a scene pays only for what it
uses: a stage no component asks for is not run and its arrays not allocated.
"""

from __future__ import annotations

from typing import ClassVar

from pydantic import BaseModel, ConfigDict


class Params(BaseModel):
    """Base of every component's parameter model: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid")


class Component:
    """Base of every component kind except kernels.

    Attributes
    ----------
    name : str
        The registered name (chosen in the config, e.g. ``pressure.solver: eos``).
    Params : type
        Pydantic model of the component's config keys (``extra="forbid"``).
    state_arrays : dict
        Per-particle arrays the component needs, ``{name: (shape_tail, dtype)}``;
        allocated in ``sim.state.extra`` before ``setup`` and only when the
        component is chosen, and saved for restarts.
    params : BaseModel
        The validated parameters of this run (instance attribute).
    config : SimulationConfig
        The whole validated config (instance attribute).
    """

    name: ClassVar[str]
    Params: ClassVar[type[BaseModel]] = Params
    #: per-particle arrays this component needs: {name: (shape_tail, dtype)}
    state_arrays: ClassVar[dict] = {}

    def __init__(self, params: BaseModel, config):
        self.params = params
        self.config = config

    def setup(self, sim) -> None:
        """Called once after the scene is built and the state allocated."""

    def restart_state(self, sim) -> dict:
        """Internal state that evolves during a run and is not in ``sim.state``.

        Returns ``{key: array}`` (numbers or numpy arrays, each with a shape fixed
        for the whole run, e.g. an inflow's particle counter or a storage pool's
        order); the writer saves it at every output frame, so that
        ``mpsframe run --restart`` can continue the run exactly. Per-particle
        arrays belong in ``state_arrays`` instead: they are saved without this.
        Default: nothing to save.
        """
        return {}

    def load_restart_state(self, sim, values: dict) -> None:
        """Restore what :meth:`restart_state` returned, at a restart.

        Called after ``setup`` and after the particle arrays, time and step
        count were loaded from the file; ``values`` has the same keys as
        :meth:`restart_state`, as numpy arrays (0-d for numbers).
        """


class PressureSolver(Component):
    """Computes fluid and wall-layer pressure from the predicted state (n*, u*).

    ``acoustic``: whether the acoustic time-step limit applies.
    """

    acoustic: ClassVar[bool] = True
    #: pressure of free-surface particles [Pa] (0: the MPS convention); the wall handler
    #: also uses it as the floor of dry wall-layer pressures. Set by a solver's ``setup``.
    p_surface: float = 0.0

    def density_ratio(self, p):
        """n/n0 that this solver associates with pressure p (for prepared initial states)."""
        return 1.0 + 0.0 * p

    def compute(self, sim) -> None:
        raise NotImplementedError


class ViscosityModel(Component):
    """Adds the viscous acceleration to the prediction step."""

    needs_pass: ClassVar[bool] = True
    #: True when ``add_acceleration(sim, acc, artificial_viscosity=alpha)`` also adds the
    #: artificial viscosity (in the same neighbour pass); otherwise the Simulation runs it separately
    fuses_artificial_viscosity: ClassVar[bool] = False

    def add_acceleration(self, sim, acc) -> None:
        raise NotImplementedError

    def max_kinematic_viscosity(self, sim) -> float:
        return 0.0


class BoundaryHandler(Component):
    """Acts on the state at fixed points of the step (see Simulation.step)."""

    def period(self, sim):
        """(d,) period lengths this handler imposes (0 = none)."""
        return None

    def before_step(self, sim) -> None:
        """Before neighbour search: set boundary particle velocities etc."""

    def after_pressure(self, sim) -> None:
        """After fluid pressure is known: wall-layer and ghost pressures."""

    def after_positions(self, sim) -> None:
        """After positions were updated: wrap, add or remove particles."""


class Scene(Component):
    """Builds the initial particle layout. ``build`` returns a SceneLayout."""

    def build(self, ctx):
        raise NotImplementedError


class Probe(Component):
    """A derived time series sampled at every output frame."""

    def variables(self, sim) -> dict:
        """{var: (dims_tail, dim_sizes, attrs)} to declare in the output file."""
        return {}

    def sample(self, sim) -> dict:
        """{var: value} for the current frame."""
        return {}
