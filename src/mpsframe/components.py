"""Base classes of the component kinds other than kernels: the declared interface.

A component is a class with a registered ``name`` and a pydantic ``Params``
model (its config section's keys, ``extra="forbid"``). The simulation creates one
instance per run with the validated params, calls ``setup`` once, and then asks
each component for the :class:`~mpsframe.stages.StageFunction` objects it
contributes to the step (``stage_functions``). Every member that the core calls
lives here with a default, so a component overrides only what it does; the core
never probes a component for an attribute.

What one component needs from another (pressure targets, who owns the wall
pressure, the surface pressure, the surface asymmetry, a shared storage pool) is
requested through ``sim.couplings`` (:class:`mpsframe.couplings.Couplings`) in
``setup``, never by reaching into the other component.

What a component writes it declares (:mod:`mpsframe.variables`): per-particle
variables, per-step statistics and per-frame samples, written at every output
frame, and time series that it samples on its own clock (every step, or every
given seconds) and hands to the writer at every frame (``series_variables``,
``drain_series``).
"""

from __future__ import annotations

import math
from typing import ClassVar

from pydantic import BaseModel, ConfigDict

from mpsframe.stages import StageFunction
from mpsframe.variables import Variable


class Params(BaseModel):
    """Base of every component's parameter model: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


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
    particle_variables : tuple of Variable
        Per-particle output variables this component can produce (class level, so
        that ``output.variables`` is validated before a run is built). Values come
        from :meth:`particle_values`.
    example_config : dict
        A small config (nested dict, merged over the default dam break) that selects
        this component; the contract tests build, run and restart it.
    params : BaseModel
        The validated parameters of this run (instance attribute).
    config : SimulationConfig
        The whole validated config (instance attribute).
    """

    name: ClassVar[str]
    Params: ClassVar[type[BaseModel]] = Params
    #: per-particle arrays this component needs: {name: (shape_tail, dtype)}
    state_arrays: ClassVar[dict] = {}
    #: per-particle output variables this component can write
    particle_variables: ClassVar[tuple] = ()
    #: a small config that selects this component (for the contract tests and docs)
    example_config: ClassVar[dict] = {}

    def __init__(self, params: BaseModel, config):
        self.params = params
        self.config = config

    # ---------------------------------------------------------------- set-up
    def setup(self, sim) -> None:
        """Called once after the scene is built and the state allocated."""

    def stage_functions(self, sim) -> list[StageFunction]:
        """What this component does in the step (called once, after every ``setup``)."""
        return []

    def default_dt_max(self, sim) -> float:
        """An upper bound on dt [s] this component asks for when ``time.dt_max`` is unset (inf: none)."""
        return math.inf

    # ---------------------------------------------------------------- particles
    def particles_activated(self, sim, idx) -> None:
        """Particles ``idx`` just became fluid (left storage, with position, velocity and
        pressure set): fill this component's per-particle state for them."""

    # ---------------------------------------------------------------- output
    def particle_values(self, sim, name: str):
        """The values of per-particle output variable ``name`` (default: ``state.extra[name]``)."""
        return sim.state.extra[name]

    def step_variables(self, sim) -> list[Variable]:
        """Per-step statistics this component reports at every frame."""
        return []

    def step_values(self, sim) -> dict:
        """``{name: value}`` of the statistics of :meth:`step_variables` since the last frame."""
        return {}

    def frame_written(self, sim) -> None:
        """A frame was written: start a new statistics window."""

    def variables(self, sim) -> dict:
        """Per-frame variables, ``{var: (dims_tail, dim_sizes, attrs)}``; a size may be
        ``(coordinate values, attrs)`` to write a coordinate variable (see :meth:`frame_variables`)."""
        return {}

    def frame_variables(self, sim) -> list[Variable]:
        """Per-frame variables this component samples (default: from :meth:`variables`)."""
        out = []
        for name, (tail, dim_sizes, attrs) in (self.variables(sim) or {}).items():
            attrs = dict(attrs)
            sizes, coords = {}, {}
            for dim, size in dim_sizes.items():
                if isinstance(size, tuple):  # (coordinate values, attrs)
                    coords[dim] = size
                    size = len(size[0])
                sizes[dim] = size
            out.append(Variable(name, attrs.pop("units", None), attrs.pop("long_name", ""), tuple(tail), "f8",
                                "frame", sizes=sizes, attrs=attrs, coords=coords))
        return out

    def sample(self, sim) -> dict:
        """``{var: value}`` of the per-frame variables for the current frame."""
        return {}

    def series_variables(self, sim) -> list[Variable]:
        """Time series this component samples on its own clock (``scope="series"``,
        :func:`mpsframe.variables.series`).

        Each variable names its series' time dimension (``Variable.series``); the
        writer creates it unlimited, with a coordinate variable of the same name
        holding the sample times [s], and writes the static coordinates of the
        declaration (``Variable.coords``) once. The variables of one series share
        its time dimension. Default: none.
        """
        return []

    def drain_series(self, sim) -> dict:
        """The samples taken since the last call, ``{series: (times, {var: values})}``.

        Called by the writer at every frame (before the restart states are saved)
        and when the output is closed; ``times`` is (n,) [s] and each ``values``
        (n, *dims) for the n samples of that series since the last call (n may be
        0). The writer appends them to the file, so a component samples in a stage
        function (stage ``after_positions``, where it sees the final state of the
        step) and buffers the samples until then; a
        :class:`mpsframe.series.SeriesRecorder` keeps the clock and the buffer and
        saves the clock for restarts. Default: nothing.
        """
        return {}

    # ---------------------------------------------------------------- restart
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

    Attributes
    ----------
    acoustic : bool
        Whether the acoustic time-step limit dt <= C l0 / c0 applies.
    p_surface : float
        Pressure of free-surface particles [Pa] (0: the MPS convention); the solver
        publishes it to ``sim.couplings.surface_pressure`` in ``setup``.
    """

    acoustic: ClassVar[bool] = True
    #: what ``compute`` does, as ``--explain`` prints it
    computes: ClassVar[str] = "pressure"
    p_surface: float = 0.0
    #: the sound speed c0 [m s-1], set by the Simulation before the scene is built
    c0: float = 0.0
    #: whether the solver reads the neighbourhood asymmetry of the number-density pass
    reads_surface_asymmetry: bool = False
    #: whether inflow and outflow boundaries can run with this solver (they check it in their setup)
    supports_open_boundaries: ClassVar[bool] = True

    def density_ratio(self, p):
        """n/n0 that this solver associates with pressure p (for prepared initial states)."""
        return 1.0 + 0.0 * p

    def sound_speed_for(self, velocity_scale: float) -> float:
        """c0 [m s-1] for a flow of velocity scale U: 10 U (Mach 0.1) unless the solver has its own setting."""
        return 10.0 * velocity_scale

    def compute(self, sim) -> None:
        raise NotImplementedError

    def stage_functions(self, sim) -> list[StageFunction]:
        reads = ("number_density", "velocity", "neighbours") + (("surface_asymmetry",) if self.reads_surface_asymmetry else ())
        return [StageFunction("pressure", self.computes, self.compute, reads=reads, writes=("pressure",))]


class ViscosityModel(Component):
    """Adds the viscous acceleration to the prediction step.

    Attributes
    ----------
    needs_pass : bool
        False for an inviscid model: no stage function, no viscous time-step limit.
    """

    needs_pass: ClassVar[bool] = True

    def add_acceleration(self, sim, acc) -> None:
        raise NotImplementedError

    def max_kinematic_viscosity(self, sim) -> float:
        """The largest kinematic viscosity of the fluid now [m2 s-1] (the explicit viscous dt limit)."""
        return 0.0

    def reference_viscosity(self) -> float:
        """The dynamic viscosity [Pa s] of the fluid at high shear (Newtonian mu, plastic mu_B): velocity scales."""
        return 0.0

    def yield_stress(self) -> float:
        """The yield stress [Pa] (0 for a fluid without one)."""
        return 0.0

    def eddy_viscosity(self, sim):
        """The (N,) eddy viscosity nu_t [m2 s-1] of the run's turbulence model, or None.

        A model adds rho nu_t to its molecular (or rheological) dynamic viscosity in
        its viscous term and :meth:`max_kinematic_viscosity` (see
        :class:`TurbulenceModel`)."""
        return sim.couplings.eddy_viscosity

    def max_eddy_viscosity(self, sim) -> float:
        """max_i nu_t,i over the fluid [m2 s-1] (0 without a turbulence model)."""
        nut = sim.couplings.eddy_viscosity
        fl = sim.fluid_idx
        return float(nut[fl].max()) if nut is not None and len(fl) else 0.0

    def stage_functions(self, sim) -> list[StageFunction]:
        if not self.needs_pass:
            return []
        reads = ("position", "velocity", "neighbours")
        if sim.couplings.eddy_viscosity is not None:
            reads += ("eddy_viscosity",)
        if sim.couplings.viscous_wall_velocity is not None:
            reads += ("viscous_wall_velocity",)
        return [StageFunction("forces", "viscous acceleration", lambda s: self.add_acceleration(s, s.acc),
                              reads=reads, writes=("acceleration",))]


class TurbulenceModel(Component):
    """A turbulence closure of eddy-viscosity type (``turbulence.model``).

    In ``setup`` it publishes its per-particle eddy viscosity nu_t [m2 s-1]
    through ``sim.couplings.provide_eddy_viscosity``; its stage function
    (:meth:`compute`, stage ``forces``, before the viscosity model's) fills nu_t
    for the fluid from the current state, and the viscosity model (any of them)
    adds rho nu_t to its own viscosity in the viscous term and in its explicit
    time-step limit. ``needs_pass = False`` (the ``none`` model): no stage
    function, no array.
    """

    needs_pass: ClassVar[bool] = True
    #: what ``compute`` does, as ``--explain`` prints it
    computes: ClassVar[str] = "eddy viscosity"

    def compute(self, sim) -> None:
        raise NotImplementedError

    def stage_functions(self, sim) -> list[StageFunction]:
        if not self.needs_pass:
            return []
        return [StageFunction("forces", self.computes, self.compute, reads=("position", "velocity", "neighbours"),
                              writes=("eddy_viscosity",))]


class BoundaryHandler(Component):
    """Acts on the state at fixed points of the step: ``before_step``,
    ``after_pressure`` and ``after_positions`` (each contributes a stage function
    only when the handler overrides it)."""

    def period(self, sim):
        """(d,) period lengths this handler imposes (0 = none)."""
        return None

    def before_step(self, sim) -> None:
        """Before neighbour search: set boundary particle velocities etc."""

    def after_pressure(self, sim) -> None:
        """After fluid pressure is known: wall-layer and ghost pressures."""

    def after_positions(self, sim) -> None:
        """After positions were updated: wrap, add or remove particles."""

    #: what each hook reads and writes, for the step plan
    hook_access: ClassVar[dict] = {
        "before_step": (("time",), ("velocity",)),
        "after_pressure": (("pressure", "neighbours"), ("pressure",)),
        "after_positions": (("position",), ("position", "kind")),
    }

    #: what each hook does, as ``--explain`` prints it
    hook_names: ClassVar[dict] = {"before_step": "boundary velocities", "after_pressure": "boundary pressures",
                                  "after_positions": "wrap, add and remove particles"}

    def stage_functions(self, sim) -> list[StageFunction]:
        out = []
        for hook, (reads, writes) in self.hook_access.items():
            if getattr(type(self), hook) is not getattr(BoundaryHandler, hook):  # overridden: the handler acts there
                out.append(StageFunction(hook, self.hook_names[hook], getattr(self, hook), reads=reads, writes=writes))
        return out


class Scene(Component):
    """Builds the initial particle layout. ``build`` returns a SceneLayout.

    The velocity scale U of the flow (:meth:`velocity_scale`) is known before the
    layout is built: the default sound speed c0 = 10 U, which a prepared
    (hydrostatically compressed) layout needs, and the default dt_max = l0/U come from it.
    """

    def velocity_scale(self, sim) -> float:
        """U [m s-1]: sqrt(2 g H) for a column or tank of fluid height H (the scene's
        own rule, stated in its docstring). Default 1 m/s."""
        return 1.0

    def build(self, ctx):
        raise NotImplementedError


class Probe(Component):
    """A derived quantity of the flow: sampled at every output frame (``variables``/``sample``),
    or on its own clock as a time series (``series_variables``/``drain_series``: the sensors)."""


class Stabiliser(Component):
    """A numerical correction chosen in the config (artificial viscosity, collision,
    particle shifting, a plugin's diffusion term): it contributes stage functions
    like any component, usually in the ``forces`` or ``stabilise`` stage."""


class GradientForm(Component):
    """The discrete pressure gradient <grad p>_i of the ``gradient`` stage.

    Subclasses implement :meth:`compute` (fill ``sim.grad`` for the fluid).
    """

    def compute(self, sim) -> None:
        raise NotImplementedError

    def stage_functions(self, sim) -> list[StageFunction]:
        return [StageFunction("gradient", "pressure gradient", self.compute,
                              reads=("position", "pressure", "neighbours"), writes=("pressure_gradient",))]
