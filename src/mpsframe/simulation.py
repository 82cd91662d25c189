"""The simulation: builds a run from a config, plans its step and advances it.

The step is not written here: every component (the fractional step itself,
the pressure solver, the viscosity model, the gradient form, the boundary
handlers, the stabilisers) declares the stage functions it contributes, and
the scheduler (:mod:`mpsframe.scheduler`) orders them into a plan once at
set-up. ``mpsframe run CONFIG --explain`` prints that plan.
"""

from __future__ import annotations

import copy
import os
import signal
import sys
import time as _time
from dataclasses import dataclass, field

import numpy as np

from mpsframe import integrate
from mpsframe.config import (apply_overrides, config_differences, gradient_choice, load_config, stabiliser_choices,
                             validate_config)
from mpsframe.couplings import Couplings
from mpsframe.errors import ConfigError, NumericalFailure, RestartError
from mpsframe.fractional_step import FractionalStep
from mpsframe.io.netcdf import NetCDFWriter, check_new_output
from mpsframe.io.reader import open_output
from mpsframe.io.restart import file_config, load_restart, open_for_append
from mpsframe.kernels.lattice import lattice_constants
from mpsframe.neighbors import build_neighbor_list
from mpsframe.operators import load_operators
from mpsframe.plugins import get_registry
from mpsframe.progress import Progress
from mpsframe.scenes.layout import morton_order, permute_state
from mpsframe.scheduler import build_plan, explain_plan
from mpsframe.stages import INITIAL_FIELDS
from mpsframe.state import FLUID, STORAGE, WALL
from mpsframe.timestep import LIMITS, advance_output_time, first_output_time

__all__ = ["Simulation", "RunResult", "NumericalFailure", "run_config", "advance_output_time", "LIMITS"]


@dataclass
class RunResult:
    """What a run returns.

    Attributes
    ----------
    status : "completed", "interrupted" or "failed: <reason> at t=<time>"
    steps : steps done (a restart continues the count of the run it continues)
    time : simulated time reached [s]
    wall_time_s, setup_time_s : the whole run and its set-up [s]
    particles : active particles at the end
    path : the output file; None for an in-memory run (``output.path: null``)
    first_step : steps done before this run started (a restart continues the count)
    last_frame_time : simulated time of the last frame written [s]
    stopped_by : what ended the run before ``time.end``: "time.max_steps", or the reason given to
        :meth:`Simulation.request_stop` (e.g. a callback of :func:`mpsframe.run`); else None
    fluid_particles : fluid particles among the active ones at the end (walls and ghost layers are the rest)
    """

    status: str
    steps: int
    time: float
    wall_time_s: float
    setup_time_s: float
    particles: int
    path: str | None
    first_step: int = 0
    last_frame_time: float | None = None
    stopped_by: str | None = None
    _dataset: object = field(default=None, repr=False, compare=False)
    fluid_particles: int | None = None

    def _rate(self, count) -> float:
        run = self.wall_time_s - self.setup_time_s
        return count * max(self.steps - self.first_step - 1, 0) / run if run > 0 else float("nan")

    @property
    def particle_steps_per_s(self) -> float:
        """All active particles (fluid, walls, ghosts) times the steps after the first, per wall second [1/s]."""
        return self._rate(self.particles)

    @property
    def fluid_particle_steps_per_s(self) -> float:
        """Fluid particles times the steps after the first, per wall second [1/s] (NaN if not counted)."""
        return self._rate(self.fluid_particles) if self.fluid_particles is not None else float("nan")

    @property
    def dataset(self):
        """The run's output as an ``xarray.Dataset``: in memory for an in-memory run; for a
        file run opened lazily on first use with :func:`mpsframe.io.reader.open_output`."""
        if self._dataset is None and self.path is not None:
            self._dataset = open_output(self.path)
        return self._dataset


class Simulation:
    """One MPS run.

    Set-up, in order: the kernel and its lattice constants; the pressure solver,
    turbulence model, viscosity model and gradient form; the scene's velocity scale U (the sound
    speed c0 = 10 U unless given); the scene's layout; the boundary handlers, the
    stabilisers and the probes; each component's ``setup``; the step plan.

    The step (``Simulation.step``) runs the plan; ``mpsframe run --explain``
    prints it. The time step is::

        dt = min(C l0/|u|max, C l0/c0 [acoustic solvers], nu_num l0^2/nu_max, dt_max), clipped to the next output time

    Parameters
    ----------
    config : validated SimulationConfig (see :func:`mpsframe.config.load_config`)
    """

    def __init__(self, config):
        t0 = _time.perf_counter()
        self._t0 = t0
        self.config = config
        self.registry = reg = get_registry()
        if config.threads:
            import numba

            numba.set_num_threads(min(config.threads, numba.config.NUMBA_NUM_THREADS))
        self.kernel = reg.get("kernel", config.kernel.name)
        self.ops = load_operators(self.kernel)
        sc = config.scene
        self.dim = sc.dim
        self.l0 = l0 = sc.spacing
        self.re_factor = config.kernel.re
        self.re_lap_factor = config.kernel.re_laplacian
        self.re = config.kernel.re * l0
        self.re_lap = config.kernel.re_laplacian * l0
        self.n0, self.n0_lap, self.lam = lattice_constants(self.kernel, self.dim, l0, config.kernel.re, config.kernel.re_laplacian)
        self.gvec = np.zeros(self.dim)
        self.gvec[-1] = -config.fluid.gravity
        self.rho = config.fluid.density
        self.body_force = np.zeros(self.dim)
        self.period = np.zeros(self.dim)
        self.time = 0.0
        self.steps = 0
        self.dt = 0.0
        self.dt_limit = 0
        self.counters = {"neighbor_builds": 0}
        self.restart_info = None  # set by mpsframe.io.restart.load_restart
        #: why the run should end early (request_stop), checked before each step
        self.stop_reason = None

        self.pressure_solver = reg.get("pressure", config.pressure.solver)(config.pressure, config)
        self.turbulence = reg.get("turbulence", config.turbulence.model)(config.turbulence, config)
        self.viscosity = reg.get("viscosity", config.viscosity.model)(config.viscosity, config)
        gname = gradient_choice(config)
        gcls = reg.get("gradient", gname)
        gfields = config.stabilisation.model_dump(include=set(gcls.Params.model_fields))
        self.gradient = gcls(gcls.Params(**gfields), config)
        scene = reg.get("scene", sc.name)(sc, config)
        try:
            #: U [m s-1]: the scene's velocity scale (its rule: e.g. sqrt(2 g H) for a column of height H)
            self.velocity_scale = float(scene.velocity_scale(self))
            self.sound_speed = self.pressure_solver.sound_speed_for(self.velocity_scale)
            self.pressure_solver.c0 = self.sound_speed
            self.layout = scene.build(self)
        except ValueError as exc:
            msg = str(exc)
            raise ConfigError(msg if msg.startswith("scene.") else f"scene: {msg}") from None
        self.state = st = self.layout.state
        if self.layout.sortable:
            # particles numbered along a Z-order curve: neighbours sit close in memory
            permute_state(st, morton_order(st.position, 2.0 * l0))
        self.couplings = Couplings(st.capacity)

        # boundaries: those the scene needs, configured by config.boundaries
        configured = {name: params for name, params in config.boundaries if params is not None}
        names = list(self.layout.boundaries) + [n for n in configured if n not in self.layout.boundaries]
        self.boundaries = []
        for name in names:
            cls = reg.get("boundary", name)
            self.boundaries.append(cls(configured.get(name) or cls.Params(), config))
        self.stabilisers = []
        stab_labels = []
        for key, name, params in stabiliser_choices(config, reg):
            self.stabilisers.append(reg.get("stabiliser", name)(params, config))
            stab_labels.append(key)
        probe_cfgs = config.probes if config.probes is not None else [
            reg.get("probe", n).Params() for n in self.layout.probes]
        self.probes = []
        for i, pc in enumerate(probe_cfgs):
            pname = pc.name if config.probes is not None else self.layout.probes[i]
            self.probes.append(reg.get("probe", pname)(pc, config))

        self.core = FractionalStep(None, config)
        #: (label, component) of every component of the run, in set-up (and plan) order
        self.scene = scene
        self.components = [("mps step", self.core), (f"scene {scene.name}", scene),
                           (f"pressure {self.pressure_solver.name}", self.pressure_solver),
                           (f"turbulence {self.turbulence.name}", self.turbulence),
                           (f"viscosity {self.viscosity.name}", self.viscosity), (f"gradient {self.gradient.name}", self.gradient)]
        self.components += [(f"boundary {b.name}", b) for b in self.boundaries]
        self.components += [(f"stabiliser {s.name} ({key})", s) for key, s in zip(stab_labels, self.stabilisers)]
        self.components += [(f"probe {p.name}", p) for p in self.probes]
        self.couplings.listen([c for _, c in self.components])

        for _, comp in self.components:
            for arr, (tail, dtype) in comp.state_arrays.items():
                st.add_array(arr, tail, dtype)
        self.skin = 0.3 * l0  # Verlet skin: list radius re_lap + skin, rebuilt after skin/2 of motion
        self.grad = np.zeros((st.capacity, self.dim))
        self.acc = np.zeros((st.capacity, self.dim))
        self.umax = None  # the largest fluid speed, set by compute_dt
        self.nl = None
        self.displacement = 0.0
        for _, comp in self.components[2:]:  # the fractional step needs none; the scene built the layout
            comp.setup(self)
        for b in self.boundaries:
            per = b.period(self)
            if per is not None:
                self.period = np.maximum(self.period, np.asarray(per, float))
        self.refresh_indices()
        self.dt_max = config.time.dt_max or l0 / self.velocity_scale
        if not config.time.dt_max:
            # a component with a time-step bound of its own (ppe: number-density source) lowers the default
            self.dt_max = min([self.dt_max] + [c.default_dt_max(self) for _, c in self.components])
        #: the step plan: the stage functions of every component, in order
        self.plan = build_plan(self.components, self, INITIAL_FIELDS + tuple(st.extra))
        # per-particle output: the config's choice plus the variables a component always writes
        chosen = list(config.output.variables)
        self.particle_outputs = []
        for _, comp in self.components:
            for v in comp.particle_variables:
                if (v.name in chosen or v.always) and v.name not in [o.name for _, o in self.particle_outputs]:
                    self.particle_outputs.append((comp, v))
        order = {n: k for k, n in enumerate(chosen)}
        self.particle_outputs.sort(key=lambda cv: order.get(cv[1].name, len(order)))
        self.output_variables = [v.name for _, v in self.particle_outputs]
        self._check_output_names()
        self.resolved_config = self._resolve()
        # initial number density (for output and frame 0 diagnostics)
        self.build_neighbors()
        self.ops.number_density(st.position, self.nl.start, self.nl.short_end, self.nl.index, self.query_idx, self.re, self.period, st.number_density)

    @classmethod
    def from_restart(cls, config, path, frame=None) -> "Simulation":
        """A Simulation that continues the run saved in ``path``.

        Builds the run from ``config`` as usual, then loads time, step count,
        particle arrays and component restart states from a complete frame of
        the file (see :mod:`mpsframe.io.restart`). ``run()`` then appends to
        ``path`` when the output path is that file, or writes a new file whose
        frame 0 is the restart frame.

        Parameters
        ----------
        config : validated SimulationConfig of the run to continue
        path : its netCDF output file
        frame : int, optional; default the file's last complete frame
        """
        sim = cls(config)
        load_restart(sim, path, frame)
        return sim

    def _check_output_names(self) -> None:
        """Two components that declare the same output variable name are a config error."""
        owner = {}
        for label, comp in self.components:
            names = [v.name for v in comp.step_variables(self)] + [v.name for v in comp.frame_variables(self)]
            names += [v.name for producer, v in self.particle_outputs if producer is comp]
            series = comp.series_variables(self)
            names += list(dict.fromkeys([v.name for v in series] + [v.series for v in series]
                                        + [c for v in series for c in v.coords]))
            for name in names:
                if name in owner and owner[name] != label:
                    raise ConfigError(f"output variable {name!r}: declared by {owner[name]} and by {label}; "
                                      "choose one of them (a netCDF file holds one variable per name)")
                owner[name] = label

    def explain(self) -> str:
        """The step plan: stage, component, what it computes, reads and writes; then the
        scene's report on its layout, when it gives one."""
        text = explain_plan(self.plan)
        return f"{text}\n\n{self.layout.report}" if self.layout.report else text

    # ------------------------------------------------------------------ set-up
    def _resolve(self) -> dict:
        cfg = self.config.model_dump(mode="json")
        if "sound_speed" in cfg["pressure"]:
            cfg["pressure"]["sound_speed"] = self.sound_speed
        cfg["time"]["dt_max"] = self.dt_max
        cfg["output"]["variables"] = list(self.output_variables)
        cfg["derived"] = {
            "n0": self.n0, "n0_laplacian": self.n0_lap, "lambda": self.lam,
            "velocity_scale": self.velocity_scale, "sound_speed": self.sound_speed,
            "particles": int(self.state.capacity), "fluid_particles": int(self.fluid_idx.size),
            "boundaries": [b.name for b in self.boundaries], "probes": [p.name for p in self.probes],
            "gradient": self.gradient.name, "stabilisers": [s.name for s in self.stabilisers],
            "kernel_reference": self.kernel.reference,
        }
        cfg["boundaries"] = {b.name: b.params.model_dump(mode="json") for b in self.boundaries}
        cfg["probes"] = [dict(name=p.name, **p.params.model_dump(mode="json", exclude={"name"})) for p in self.probes]
        return cfg

    def refresh_indices(self) -> None:
        """Recompute the index arrays by kind (after particles were added or removed)."""
        kind = self.state.kind
        self.nl = None  # the particle set changed: the neighbour list must be rebuilt
        self.fluid_idx = np.nonzero(kind == FLUID)[0]
        self.active_idx = np.nonzero(kind != STORAGE)[0]
        self.active_mask = kind != STORAGE
        # particles whose neighbours are needed: fluid and the wall layer, not ghosts
        self.query_mask = (kind == FLUID) | (kind == WALL)
        self.query_idx = np.nonzero(self.query_mask)[0]
        extra = [a for a in self.couplings.density_targets if len(a)]
        self.density_targets = np.unique(np.concatenate([self.fluid_idx] + extra)) if extra else self.fluid_idx
        extra = [a for a in self.couplings.pressure_targets if len(a)]
        self.pressure_targets = np.unique(np.concatenate([self.fluid_idx] + extra)) if extra else self.fluid_idx

    def update_neighbors(self) -> None:
        """Verlet reuse: rebuild the list only when some particle moved more than half
        the skin since the last build (then every pair within re_lap is still listed)."""
        if self.nl is None or self.nl.reference_position.shape != self.state.position.shape:
            self.build_neighbors()
            return
        self.displacement = integrate.max_displacement(self.state.position, self.nl.reference_position, self.query_idx,
                                                       self.period)
        if self.displacement > 0.5 * self.skin:
            self.build_neighbors()

    def invalidate_neighbors(self) -> None:
        """Force a rebuild at the next use (call after adding, removing or teleporting particles)."""
        self.nl = None

    def build_neighbors(self) -> None:
        """Build the neighbour list at the current positions."""
        st = self.state
        lo, hi = self.layout.grid_lo, self.layout.grid_hi
        self.nl = build_neighbor_list(st.position, self.active_mask, max(self.re, self.re_lap) + self.skin, lo, hi, self.period,
                                      self.query_mask, short_radius=self.re + self.skin)
        self.displacement = 0.0  # max displacement since the build, as last measured
        self.counters["neighbor_builds"] += 1

    # ------------------------------------------------------------------ step
    def compute_dt(self) -> float:
        st, cfg = self.state, self.config
        c = cfg.time.courant
        umax = float(integrate.max_speed(st.velocity, self.fluid_idx))
        cands = [c * self.l0 / umax if umax > 0 else np.inf,
                 c * self.l0 / self.sound_speed if self.pressure_solver.acoustic else np.inf]
        numax = self.viscosity.max_kinematic_viscosity(self) if self.viscosity.needs_pass else 0.0
        cands.append(cfg.time.viscous_number * self.l0 ** 2 / numax if numax > 0 else np.inf)
        cands.append(self.dt_max)
        k = int(np.argmin(cands))
        self.umax = umax
        return cands[k], k

    def step(self, dt: float) -> None:
        """Advance by ``dt``: run the step plan once."""
        self.dt = dt
        self.plan.run(self)
        self.time += dt
        self.steps += 1

    def check(self) -> None:
        """Raise :class:`NumericalFailure` on NaN/Inf, a particle through a wall or out
        of the domain, or a number density beyond ``checks.max_compression``."""
        st = self.state
        n_max = (1.0 + self.config.checks.max_compression) * self.n0
        i, code = integrate.find_failure(st.position, st.velocity, st.pressure, st.number_density, self.fluid_idx,
                                         self.layout.fluid_lo, self.layout.fluid_hi, self.period, n_max)
        if code == 0:
            return
        where = ", ".join(f"{v:.4g}" for v in st.position[i])
        if code == 1:
            reason = f"non-finite state at fluid particle {i}"
        elif code == 5:
            reason = (f"number density n/n0 = {st.number_density[i] / self.n0:.3f} at particle {i} (position ({where}) m) "
                      f"exceeds 1 + checks.max_compression = {1 + self.config.checks.max_compression:.3f}")
        else:
            what = "left the domain" if code == 3 else "crossed a wall"
            reason = f"fluid particle {i} {what} (position ({where}) m)"
        raise NumericalFailure(reason, self.time, self.steps)

    # ------------------------------------------------------------------ output
    def frame_written(self) -> None:
        """Tell every component that a frame was written (per-frame statistics restart)."""
        for _, comp in self.components:
            comp.frame_written(self)

    # ------------------------------------------------------------------ run
    def request_stop(self, reason: str) -> None:
        """End the run cleanly before the next step (from a frame observer such as a
        callback of :func:`mpsframe.run`); the output keeps every frame written."""
        self.stop_reason = reason

    def run(self, path=None, progress=None, overwrite=None, exit_on_interrupt: bool = False) -> RunResult:
        """Run to ``time.end``, writing frames every ``output.every`` to ``path``.

        Output times are ``min(every, end)``, then ``+ every`` each, the last one
        ``time.end`` itself: the step that reaches one is shortened to land on it and
        the time is set to it exactly, so the run stops at ``time.end`` and its last
        frame is there. ``time.max_steps`` is the exception: the run stops after that
        many steps, wherever it is, and its last frame is the last output time reached.

        Parameters
        ----------
        path : output file; default ``output.path``; None there too: an in-memory
            run (``RunResult.dataset`` holds the output, no file is written)
        progress : show a progress bar; default ``output.progress``
        overwrite : replace an existing file at ``path``; default ``output.overwrite``.
            A restart appending to its own file needs no permission.
        exit_on_interrupt : for the command line: Ctrl-C during the first step (numba
            compiling, seconds without a check) closes the file as "interrupted" and
            ends the process with status 130 at once. Otherwise the run stops after
            that step: an exception raised inside numba's compiler can leave it broken.

        Returns a RunResult; raises NumericalFailure (after closing the file with
        status "failed: ...") and KeyboardInterrupt is turned into status "interrupted".
        Raises ConfigError before anything runs when ``path`` exists and may not be replaced.
        """
        cfg = self.config
        path = path if path is not None else cfg.output.path
        restart = self.restart_info  # set by Simulation.from_restart
        append_at = restart.append_at(path) if restart is not None and path is not None else None
        if append_at is None:
            check_new_output(path, cfg.output.overwrite if overwrite is None else overwrite)
        writer = NetCDFWriter(path, self, append_at=append_at)
        if append_at is None:  # a restart appending to its file has this frame already
            writer.write_frame(self)
        hook = self.registry.hook
        hook.mpsframe_run_start(simulation=self)
        interrupted = {"flag": False, "compiling": False}

        def on_sigint(signum, frame):
            # the first step compiles the numba loops (seconds, no check in between); the
            # command line ends the process there, with the file closed; later steps finish
            # and the loop stops after them
            if interrupted["compiling"] and exit_on_interrupt:
                wall = _time.perf_counter() - self._t0
                writer.close("interrupted", steps=self.steps, wall_time_s=wall, setup_time_s=wall)
                print(f"\ninterrupted during compilation (first step), 0 steps -> {path}; to continue: "
                      f"mpsframe run --restart {path}", file=sys.stderr, flush=True)
                os._exit(130)
            interrupted["flag"] = True

        old = None
        try:
            old = signal.signal(signal.SIGINT, on_sigint)
        except ValueError:  # not in the main thread
            old = None
        end = cfg.time.end
        every = cfg.output.every
        next_out = first_output_time(every, end) if restart is None else restart.next_output_time(every, end)
        last_frame_time = self.time
        stopped_by = None
        setup_time = None
        if progress is None:
            progress = cfg.output.progress
        bar = Progress(end, self.time) if progress and end > 0 else None
        status = "completed"
        failure = None
        try:
            interrupted["compiling"] = True
            while self.time < end - 1e-12 * max(end, 1.0):
                if interrupted["flag"]:
                    status = "interrupted"
                    break
                if self.stop_reason is not None:  # request_stop: a clean end after the last frame
                    stopped_by = self.stop_reason
                    break
                dt, lim = self.compute_dt()
                remaining = next_out - self.time
                if dt >= remaining - 1e-12:
                    dt, lim = remaining, 4
                self.dt_limit = lim
                self.step(dt)
                interrupted["compiling"] = False
                if self.steps % cfg.checks.check_every == 0:
                    self.check()
                if setup_time is None:
                    setup_time = _time.perf_counter() - self._t0
                if self.time >= next_out - 1e-9 * every:
                    self.time = next_out  # exactly on the output time (the step was shortened to reach it)
                    self.check()
                    writer.write_frame(self)
                    self.frame_written()
                    hook.mpsframe_frame_written(simulation=self, frame=writer.frames - 1)
                    last_frame_time = self.time
                    next_out = advance_output_time(next_out, every, end)
                if bar is not None:
                    bar.update(self.time, self.steps, self.active_idx.size)
                if cfg.time.max_steps and self.steps >= cfg.time.max_steps:
                    if self.time < end - 1e-12 * max(end, 1.0):
                        stopped_by = "time.max_steps"
                    break
        except NumericalFailure as exc:
            failure = exc
            status = f"failed: {exc.reason} at t={exc.time:.6g}"
        except KeyboardInterrupt:
            status = "interrupted"
        finally:
            interrupted["compiling"] = False
            if bar is not None:
                bar.close(self.time)
            if old is not None:
                signal.signal(signal.SIGINT, old)
            wall = _time.perf_counter() - self._t0
            if setup_time is None:
                setup_time = wall
            dataset = writer.close(status, stopped_by, steps=self.steps, wall_time_s=wall, setup_time_s=setup_time)
            hook.mpsframe_run_end(simulation=self, status=status)
        result = RunResult(status, self.steps, self.time, wall, setup_time, int(self.active_idx.size),
                           None if path is None else str(path), restart.steps if restart is not None else 0,
                           last_frame_time, stopped_by, dataset, int(self.fluid_idx.size))
        if failure is not None:
            failure.result = result
            raise failure
        return result


def restart_simulation(restart_path, config_path=None, overrides=(), frame=None, warn: bool = True):
    """Build the :class:`~mpsframe.simulation.Simulation` that continues ``restart_path``.

    Parameters
    ----------
    restart_path : str or Path
        Output file of the run to continue.
    config_path : str or Path, optional
        Config of the continuation; default the resolved config stored in the file.
    overrides : sequence
        ``--set`` overrides (``"key=value"`` strings or ``(key, value)`` pairs),
        applied to either config; ``output.path`` decides between appending (the
        restart file itself) and a new file.
    frame : int, optional
        Frame to continue from; default the last complete one.
    warn : bool
        Report on stderr the config keys that differ from the file's (physics
        changed at the restart).

    Returns
    -------
    (config, Simulation)

    Notes
    -----
    The simulation is built with the file's ``time.end`` and then set to run to
    the new one, so that a scene that sizes its particle system from the end
    time (the storage pool of open boundaries) builds the system the file holds;
    a run extended far beyond its first end may then exhaust its storage pool
    (a diagnostic says so; size it with ``scene.storage_particles``).
    """
    old = file_config(restart_path)
    if config_path is None:
        raw = apply_overrides(copy.deepcopy({k: v for k, v in old.items() if k != "derived"}), overrides)
        cfg = validate_config(raw)
    else:
        cfg = load_config(config_path, overrides)
    # build the particle system of the file: a scene may size it from the end time (an
    # open boundary's storage pool), so build with the file's end, then run to the new one
    old_end = old.get("time", {}).get("end")
    if old_end is not None and old_end != cfg.time.end:
        build = cfg.model_copy(update={"time": cfg.time.model_copy(update={"end": old_end})})
        sim = Simulation.from_restart(build, restart_path, frame)
        sim.config = cfg
        sim.resolved_config["time"]["end"] = cfg.time.end
    else:
        sim = Simulation.from_restart(cfg, restart_path, frame)
    info = sim.restart_info
    append = cfg.output.path is not None and info.append_at(cfg.output.path) is not None
    if append:
        try:
            open_for_append(restart_path)
        except OSError as exc:
            raise RestartError(f"restart file {str(restart_path)!r} cannot be opened for appending "
                               f"(is the run still writing it?): {exc}") from None
    diffs = config_differences(old, sim.resolved_config)
    if diffs and warn:
        print(f"mpsframe: warning: the restart changes {len(diffs)} config key(s) of {restart_path}: "
              + "; ".join(diffs), file=sys.stderr)
    return cfg, sim


def run_config(config, path=None, progress=False, overwrite=None) -> RunResult:
    """Build a Simulation from a validated config and run it (see :meth:`Simulation.run`)."""
    return Simulation(config).run(path=path, progress=progress, overwrite=overwrite)
