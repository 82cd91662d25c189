"""The simulation: builds a run from a config and advances it step by step."""

from __future__ import annotations

import math
import signal
import time as _time
from dataclasses import dataclass

import numpy as np

from mpsframe import integrate
from mpsframe.config import ConfigError
from mpsframe.kernels.lattice import lattice_constants
from mpsframe.neighbors import build_neighbor_list
from mpsframe.operators import load_operators
from mpsframe.plugins import get_registry
from mpsframe.shifting import ParticleShifting
from mpsframe.state import FLUID, STORAGE, WALL

GRADIENT_FORMS = {"difference": 0, "symmetric": 1}
LIMITS = ("cfl", "acoustic", "viscous", "dt_max", "output_time")


def advance_output_time(next_out: float, every: float, end: float) -> float:
    """The output time after ``next_out``: ``next_out + every``, the last one ``end`` itself.

    :meth:`Simulation.run` and a restart (:mod:`mpsframe.io.restart`) both step the
    output times with this function, so that a restarted run lands on bit-identical times.
    """
    return min(next_out + every, end) if next_out < end else next_out + every


class NumericalFailure(RuntimeError):
    """The run went unstable; ``reason`` is a one-line diagnostic."""

    def __init__(self, reason: str, time: float, step: int):
        self.reason, self.time, self.step = reason, time, step
        super().__init__(f"{reason} at step {step}, t={time:.6g} s")


@dataclass
class RunResult:
    status: str
    steps: int
    time: float
    wall_time_s: float
    setup_time_s: float
    particles: int
    path: str | None
    #: steps done before this run started (a restart continues the count)
    first_step: int = 0

    @property
    def particle_steps_per_s(self) -> float:
        run = self.wall_time_s - self.setup_time_s
        return self.particles * max(self.steps - self.first_step - 1, 0) / run if run > 0 else float("nan")


class Simulation:
    """One MPS run.

    The step (``Simulation.step``), in order::

        dt = min(C l0/|u|max, C l0/c0 [acoustic solvers], nu_num l0^2/nu_max, dt_max), clipped to the next output time
        boundaries.before_step
        neighbour list: reused while every particle moved < skin/2 since its build (Verlet), else rebuilt
        a = g + f_body [+ viscosity.add_acceleration] [+ artificial viscosity]   (stages skipped when not chosen;
            the newtonian model adds the artificial viscosity inside its own neighbour pass)
        u* = u^n + dt a ;  r* = r^n + dt u*                    (fluid only; seed eq. 3.10)
        n* = number density at r* (fused with the surface asymmetry when the solver asks for it)
        pressure.compute                                       (eos: Tait; ppe: Poisson solve)
        boundaries.after_pressure                              (wall layer, ghosts)
        <grad p> with p_hat_i inside the same pass (difference form) or p_i + p_j (symmetric)
        u^{n+1} = u* - (dt/rho) <grad p>;  r^{n+1} = r* + dt (u^{n+1} - u*)   (seed eqs. 3.7, 3.9)
        collision (optional)
        particle shifting (optional): r^{n+1} += -A l0 |u|max dt <grad C>   (Lind et al. 2012)
        boundaries.after_positions
        t += dt; failure checks every checks.check_every steps; output frame when due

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
        bf = getattr(sc, "body_force", None)
        if bf:
            self.body_force[0] = bf
        self.no_slip = True
        self.number_density_targets_extra = []
        self.pressure_targets_extra = []
        self.period = np.zeros(self.dim)
        self.time = 0.0
        self.steps = 0
        self.dt = 0.0
        self.dt_limit = 0
        self.stats: dict = {}
        self.counters = {"viscosity_passes": 0, "neighbor_builds": 0}

        self.pressure_solver = reg.get("pressure", config.pressure.solver)(config.pressure, config)
        self.viscosity = reg.get("viscosity", config.viscosity.model)(config.viscosity, config)
        scene = reg.get("scene", sc.name)(sc, config)
        # the sound speed is needed for a prepared (compressed) initial layout
        self._preliminary_velocity_scale()
        self.pressure_solver.c0 = self.sound_speed
        try:
            self.layout = scene.build(self)
        except ValueError as exc:
            msg = str(exc)
            raise ConfigError(msg if msg.startswith("scene.") else f"scene: {msg}") from None
        self.state = self.layout.state
        if self.layout.velocity_scale != self._u_scale_guess:
            self._u_scale_guess = self.layout.velocity_scale
            self._set_sound_speed()
            self.pressure_solver.c0 = self.sound_speed
            self.layout = scene.build(self)
            self.state = self.layout.state
        self.velocity_scale = self.layout.velocity_scale
        if getattr(self.layout, "sortable", False):
            # particles numbered along a Z-order curve: neighbours sit close in memory
            from mpsframe.scenes.layout import morton_order, permute_state

            permute_state(self.state, morton_order(self.state.position, 2.0 * l0))

        # boundaries: those the scene needs, configured by config.boundaries
        names = list(self.layout.boundaries)
        for name in type(config.boundaries).model_fields:
            if getattr(config.boundaries, name) is not None and name not in names:
                names.append(name)
        self.boundaries = []
        for name in names:
            cls = reg.get("boundary", name)
            params = getattr(config.boundaries, name, None) or cls.Params()
            self.boundaries.append(cls(params, config))
        probe_cfgs = config.probes if config.probes is not None else [
            reg.get("probe", n).Params() for n in self.layout.probes]
        self.probes = []
        for i, pc in enumerate(probe_cfgs):
            pname = getattr(pc, "name", None) or self.layout.probes[i]
            self.probes.append(reg.get("probe", pname)(pc, config))

        st = self.state
        for comp in [self.pressure_solver, self.viscosity, *self.boundaries, *self.probes]:
            for arr, (tail, dtype) in getattr(comp, "state_arrays", {}).items():
                st.add_array(arr, tail, dtype)
        self.pressure_solver.setup(self)
        self.viscosity.setup(self)
        for b in self.boundaries:
            b.setup(self)
            per = b.period(self)
            if per is not None:
                self.period = np.maximum(self.period, np.asarray(per, float))
        self.refresh_indices()
        for p in self.probes:
            p.setup(self)
        self.gradient_form = GRADIENT_FORMS[config.stabilisation.gradient]
        self.skin = 0.3 * l0  # Verlet skin: list radius re_lap + skin, rebuilt after skin/2 of motion
        self.dt_max = config.time.dt_max or l0 / self.velocity_scale
        if not config.time.dt_max and hasattr(self.pressure_solver, "default_dt_max"):
            # a solver with a time-step bound of its own (ppe: number-density source) lowers the default
            self.dt_max = min(self.dt_max, self.pressure_solver.default_dt_max(self))
        self.grad = np.zeros((st.capacity, self.dim))
        self.acc = np.zeros((st.capacity, self.dim))
        self.umax = None  # the largest fluid speed, set by compute_dt
        #: stabilisers applied after the position correction (each may keep per-frame statistics)
        self.stabilisers = []
        if config.stabilisation.shifting.enabled:
            self.stabilisers.append(ParticleShifting(config.stabilisation.shifting, self))
        # per-particle output variables: the config's plus those components add
        # (``output_variables``, e.g. the effective viscosity of a non-Newtonian model)
        self.output_variables = list(config.output.variables)
        for comp in [self.pressure_solver, self.viscosity, *self.boundaries, *self.probes]:
            self.output_variables += [v for v in getattr(comp, "output_variables", ()) if v not in self.output_variables]
        self.resolved_config = self._resolve()
        self.nl = None
        self._displacement = 0.0
        # initial number density (for output and frame 0 diagnostics)
        self._build_neighbors()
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
        from mpsframe.io.restart import load_restart

        sim = cls(config)
        load_restart(sim, path, frame)
        return sim

    # ------------------------------------------------------------------ set-up
    def _preliminary_velocity_scale(self):
        sc = self.config.scene
        g = self.config.fluid.gravity
        h = getattr(sc, "column_height", None) or getattr(sc, "water_depth", None) or getattr(sc, "velocity_scale_height", None)
        self._u_scale_guess = math.sqrt(2 * g * h) if (h and g > 0) else 1.0
        self._set_sound_speed()

    def _set_sound_speed(self):
        pc = self.config.pressure
        c0 = getattr(pc, "sound_speed", None)
        factor = getattr(pc, "sound_speed_factor", 10.0)
        self.sound_speed = float(c0) if c0 else factor * self._u_scale_guess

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
        extra = [a for a in self.number_density_targets_extra if len(a)]
        self.density_targets = np.unique(np.concatenate([self.fluid_idx] + extra)) if extra else self.fluid_idx
        extra = [a for a in self.pressure_targets_extra if len(a)]
        self.pressure_targets = np.unique(np.concatenate([self.fluid_idx] + extra)) if extra else self.fluid_idx

    def _update_neighbors(self):
        """Verlet reuse: rebuild the list only when some particle moved more than half
        the skin since the last build (then every pair within re_lap is still listed)."""
        if self.nl is None or self.nl.reference_position.shape != self.state.position.shape:
            self._build_neighbors()
            return
        self._displacement = integrate.max_displacement(self.state.position, self.nl.reference_position, self.query_idx,
                                                        self.period)
        if self._displacement > 0.5 * self.skin:
            self._build_neighbors()

    def invalidate_neighbors(self) -> None:
        """Force a rebuild at the next use (call after adding, removing or teleporting particles)."""
        self.nl = None

    def _build_neighbors(self):
        st = self.state
        lo, hi = self.layout.grid_lo, self.layout.grid_hi
        self.nl = build_neighbor_list(st.position, self.active_mask, max(self.re, self.re_lap) + self.skin, lo, hi, self.period,
                                      self.query_mask, short_radius=self.re + self.skin)
        self._displacement = 0.0  # max displacement since the build, as last measured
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
        st = self.state
        pos, vel = st.position, st.velocity
        fl = self.fluid_idx
        self.dt = dt
        for b in self.boundaries:
            b.before_step(self)
        self._update_neighbors()
        acc = self.acc
        integrate.set_body_force(acc, fl, self.gvec + self.body_force)
        alpha = self.config.stabilisation.artificial_viscosity
        # a viscosity model that can add the artificial viscosity in its own neighbour pass does
        fuse = alpha > 0.0 and self.viscosity.needs_pass and self.viscosity.fuses_artificial_viscosity
        if self.viscosity.needs_pass:
            if fuse:
                self.viscosity.add_acceleration(self, acc, artificial_viscosity=alpha)
            else:
                self.viscosity.add_acceleration(self, acc)
            self.counters["viscosity_passes"] += 1
        if alpha > 0.0 and not fuse:
            self.ops.artificial_viscosity(pos, vel, st.kind, self.nl.start, self.nl.short_end, self.nl.index, fl, alpha, self.sound_speed,
                                          self.l0, self.re, self.n0, self.period, acc)
        moved = integrate.predict(pos, vel, acc, fl, dt)
        # the prediction moved no particle by more than ``moved``: while the displacement
        # measured at the start of the step plus ``moved`` stays within half the skin, the
        # list is still valid and the second displacement scan is skipped (same decision)
        if self.nl is None or self._displacement + moved > 0.5 * self.skin * (1.0 - 1e-9):
            self._update_neighbors()
        nl = self.nl
        asym = getattr(self.pressure_solver, "asymmetry", None)  # solvers that also want the surface asymmetry
        if asym is not None:
            self.ops.number_density_asymmetry(pos, nl.start, nl.short_end, nl.index, self.density_targets, self.re, self.n0, self.l0,
                                              self.period, st.number_density, asym)
        else:
            self.ops.number_density(pos, nl.start, nl.short_end, nl.index, self.density_targets, self.re, self.period, st.number_density)
        self.pressure_solver.compute(self)
        for b in self.boundaries:
            b.after_pressure(self)
        stab = self.config.stabilisation
        if self.gradient_form == 0 and stab.gradient_correction:
            self.ops.pressure_gradient_corrected(pos, nl.start, nl.short_end, nl.index, fl, st.pressure, self.re, self.n0,
                                                 stab.correction_min_det, self.period, self.grad)
        elif self.gradient_form == 0:
            self.ops.pressure_gradient_difference(pos, nl.start, nl.short_end, nl.index, fl, st.pressure, self.re, self.n0, self.period, self.grad)
        else:
            self.ops.pressure_gradient(pos, nl.start, nl.short_end, nl.index, fl, st.pressure, st.pressure, self.gradient_form, self.re,
                                       self.n0, self.period, self.grad)
        integrate.correct(pos, vel, self.grad, fl, dt, self.rho)
        col = self.config.stabilisation.collision
        if col.enabled:
            self.ops.collision(pos, vel, st.kind, nl.start, nl.index, fl, col.distance * self.l0, col.restitution, dt, self.period)
        for stabiliser in self.stabilisers:
            stabiliser.apply(self, dt)
        for b in self.boundaries:
            b.after_positions(self)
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
    def probe_values(self) -> dict:
        vals = {}
        for b in self.boundaries:  # a boundary handler may report per-frame values (e.g. mass accounting)
            vals.update(getattr(b, "sample", lambda sim: {})(self))
        for p in self.probes:
            vals.update(p.sample(self))
        return vals

    def probe_variables(self) -> dict:
        out = {}
        for b in self.boundaries:
            out.update(getattr(b, "variables", lambda sim: {})(self))
        for p in self.probes:
            out.update(p.variables(self))
        return out

    def step_variables(self) -> dict:
        """Per-frame scalars beyond dt, dt_limit and step: those of the pressure solver and the stabilisers."""
        out = {}
        for comp in (self.pressure_solver, *self.stabilisers):
            out.update(getattr(comp, "step_variables", lambda: {})())
        return out

    def step_values(self) -> dict:
        vals = {"dt": self.dt, "dt_limit": self.dt_limit, "step": self.steps}
        vals.update(self.stats)
        return vals

    # ------------------------------------------------------------------ run
    def run(self, path=None, progress=None) -> RunResult:
        """Run to ``time.end``, writing frames every ``output.every`` to ``path``.

        Returns a RunResult; raises NumericalFailure (after closing the file with
        status "failed: ...") and KeyboardInterrupt is turned into status "interrupted".
        """
        from mpsframe.io.netcdf import NetCDFWriter

        cfg = self.config
        path = path or cfg.output.path
        restart = getattr(self, "restart_info", None)  # set by Simulation.from_restart
        append_at = restart.append_at(path) if restart is not None else None
        writer = NetCDFWriter(path, self, self.output_variables, self.probe_variables(), self.step_variables(),
                              append_at=append_at)
        if append_at is None:  # a restart appending to its file has this frame already
            writer.write_frame(self, self.probe_values(), self.step_values())
        hook = self.registry.hook
        hook.mpsframe_run_start(simulation=self)
        interrupted = {"flag": False}

        def on_sigint(signum, frame):
            interrupted["flag"] = True

        old = None
        try:
            old = signal.signal(signal.SIGINT, on_sigint)
        except ValueError:  # not in the main thread
            old = None
        end = cfg.time.end
        every = cfg.output.every
        next_out = every if restart is None else restart.next_output_time(every, end)
        setup_time = None
        bar = None
        if progress is None:
            progress = cfg.output.progress
        if progress and end > 0:
            from tqdm import tqdm

            bar = tqdm(total=end, unit="s", unit_scale=False, desc="mpsframe", leave=True, mininterval=0.5,
                       bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s [{elapsed}<{remaining}{postfix}]")
        status = "completed"
        failure = None
        last_bar = _time.perf_counter()
        steps_at_bar = 0
        try:
            while self.time < end - 1e-12 * max(end, 1.0):
                if interrupted["flag"]:
                    status = "interrupted"
                    break
                dt, lim = self.compute_dt()
                remaining = next_out - self.time
                if dt >= remaining - 1e-12:
                    dt, lim = remaining, 4
                self.dt_limit = lim
                self.step(dt)
                if self.steps % cfg.checks.check_every == 0:
                    self.check()
                if setup_time is None:
                    setup_time = _time.perf_counter() - self._t0
                if self.time >= next_out - 1e-9 * every:
                    self.check()
                    writer.write_frame(self, self.probe_values(), self.step_values())
                    hook.mpsframe_frame_written(simulation=self, frame=writer.frames - 1)
                    next_out = advance_output_time(next_out, every, end)
                if bar is not None:
                    now = _time.perf_counter()
                    if now - last_bar > 0.5:
                        rate = (self.steps - steps_at_bar) / (now - last_bar)
                        bar.n = min(self.time, end)
                        bar.set_postfix_str(f"{rate:.0f} steps/s, {self.active_idx.size} particles", refresh=False)
                        bar.refresh()
                        last_bar, steps_at_bar = now, self.steps
                if cfg.time.max_steps and self.steps >= cfg.time.max_steps:
                    break
        except NumericalFailure as exc:
            failure = exc
            status = f"failed: {exc.reason} at t={exc.time:.6g}"
        except KeyboardInterrupt:
            status = "interrupted"
        finally:
            if bar is not None:
                bar.n = min(self.time, end)
                bar.close()
            if old is not None:
                signal.signal(signal.SIGINT, old)
            wall = _time.perf_counter() - self._t0
            if setup_time is None:
                setup_time = wall
            writer.close(status, steps=self.steps, wall_time_s=wall, setup_time_s=setup_time)
            hook.mpsframe_run_end(simulation=self, status=status)
        result = RunResult(status, self.steps, self.time, wall, setup_time, int(self.active_idx.size), str(path),
                           restart.steps if restart is not None else 0)
        if failure is not None:
            failure.result = result
            raise failure
        return result


def run_config(config, path=None, progress=False) -> RunResult:
    """Build a Simulation from a validated config and run it."""
    return Simulation(config).run(path=path, progress=progress)
