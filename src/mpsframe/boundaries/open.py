"""Open boundaries of a channel: ``inflow`` and ``outflow`` (seed section 3.4.3).

Geometry (2D, x streamwise, y vertical, bed at y = 0; built by an open-channel
scene, see :mod:`mpsframe.scenes.open_channel`)::

        inflow ghosts |          fluid            | outflow ghosts
     x = -(m+1/2) dl  | 0 <= x < L  (rows y_j)    | x = L + (m+1/2) dl,  m = 0 .. layers-1
     ------------------------------ bed (wall layer + ghosts) -------------------

* Inflow (seed 3.4.3.2, Figure 3-5): ``layers`` columns of ghost particles
  upstream of the inlet line x = 0 give the fluid near the inlet a full
  neighbourhood. Particles enter between the first ghost column and the fluid,
  at x = dl/2 (+ the distance travelled since their exact entry time).

  - ``known_velocity``: row j at height y_j receives one particle every
    k_j = dl / (u(y_j) dt) steps (seed eq. 3.21, Shakibaeinia & Jin 2010). k_j is
    rarely an integer, so each row carries the fractional remainder
    a_j <- a_j + u(y_j) dt / dl and emits floor(a_j) particles, a_j <- a_j - floor(a_j);
    the number entered up to time t is then sum_j int_0^t u(y_j) dt'/dl within
    one particle per row, i.e. the mass flux is exact on average. The ghost rows
    move with the remainder, x = x_ghost + a_j dl (a conveyor at u(y_j)), and their
    front column is the entry slot: a particle enters where the front ghost
    stands, at x = dl/2 + (a_j - 1) dl, and the row steps back by one spacing.
    With fixed ghosts the gap between the ghosts and the first fluid column would
    open from dl to 2 dl between entries, the inlet number density would pulse by
    ~20 % and the fluid there would be alternately sucked back and compressed
    (measured: n/n0 > 1.2 within 0.04 s in the laminar channel). Ghosts carry
    u(y_j) and the hydrostatic pressure rho g (H - y) of the inflow depth H.
  - ``known_pressure``: the ghosts carry the hydrostatic pressure of the inflow
    depth; a particle enters row j when the row's first fluid particle is more
    than 1.5 dl downstream of the inlet line (the number-density deficit of an
    empty slot), one spacing behind that particle and with its velocity (zero
    gradient); the ghosts take the row's near-inlet mean velocity.

    The conveyor offset o_j is kept apart from a_j: it advances at u_j but holds
    while its front (the front ghost, or the particle about to enter) would come
    closer than ``min_gap`` spacings to a fluid particle (e.g. a near-bed row
    slowed by the no-slip bed below a uniform inflow, or water thrown back by a
    surge), and runs at 1.5 u_j while it lags behind a_j, never ahead of it. A row
    enters a particle when o_j reaches 1. Entries are thus deferred, never
    dropped: the backlog sum_j (a_j - o_j) is reported (``inflow_backlog``) and
    made up when the slot is free, and entered + sum_j a_j is the exact integral.
  Entering particles take the inflow velocity and the hydrostatic pressure
  rho g (H - y_j); with ``ghost_pressure: measured`` H is replaced, in the ghost
  and entry pressures, by the depth measured at the inlet (the top of the
  connected fluid within ``window`` spacings of the inlet line + dl/2, relaxed
  over ``depth_relax``), which the seed's "hydrostatic pressure from the flow
  depth" (3.5.2) suggests; the ghost rows and entry heights still end at H. A fluid particle pushed back across the inlet line, or (known
  velocity) closer than half a spacing to a conveyor ghost, returns to the
  storage pool (counted as ``inflow_returned``). The ghost columns end at the
  inflow depth: water that rises above it at the inlet (e.g. the surge
  dh = U H / sqrt(g H) of an inflow switched on into water at rest) has no
  upstream support there; start such runs with ``scene.initial_velocity: inflow``.

* Outflow (seed 3.4.3.3): ``layers`` ghost columns downstream of x = L, filled
  up to the outflow depth H_out; a fluid particle reaching the first ghost layer
  (within ``removal_gap`` = 1 spacing of it, x >= L - dl/2, so the moving lattice
  never closes up on the ghosts) returns to the storage pool.

  - ``known_depth``: the ghost column height fixes the outflow depth; the ghost
    pressure is the fluid's, extrapolated with zero gradient from the rows just
    upstream (so the ghosts supply number density but impose no pressure);
  - ``known_pressure``: the hydrostatic pressure rho g (H_out - y) is preset on
    the ghosts and controls the outflow through the pressure gradient;
  - ``known_velocity``: the ghosts carry a prescribed streamwise velocity (the
    inflow discharge over H_out unless ``velocity`` is given), pressure as in
    known_depth.

  Ghost velocities are extrapolated with zero gradient from the fluid (or zero,
  as in seed section 3.5.2) except in known_velocity mode.

* Which side prescribes what (seed 3.4.3.1): with ``mode: auto`` the Froude
  number Fr = q / (H sqrt(g H)) of the inflow discharge q decides: sub-critical
  flow (Fr < 1) gets known velocity at the inflow and known pressure at the
  outflow; super-critical flow the reverse (known pressure at the inflow, known
  velocity at the outflow). :func:`regime_modes` implements it.

All per-step work is vectorised over the few rows and ghosts (no Python call per
particle); the only O(N) work is one mask over the fluid near each boundary.
"""

from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from pydantic import Field, model_validator

from mpsframe.boundaries.storage import get_pool, pool_sample, pool_variables
from mpsframe.components import BoundaryHandler, Params
from mpsframe.errors import ConfigError
from mpsframe.state import FLUID

KARMAN = 0.41


# ----------------------------------------------------------------------------- profiles
def profile_velocity(params, y, depth) -> np.ndarray:
    """Streamwise inflow velocity u(y) [m s-1] at heights ``y`` above the bed [m].

    uniform : u = U
    log_law : u = (u*/kappa) ln(30 y / k_s), rough-wall law of the wall (Nikuradse;
              y0 = k_s/30), with u* = kappa U / (ln(30 H / k_s) - 1) so that the
              depth mean over [0, H] is U; clipped at 0 below y0.
    table   : linear interpolation of the (y, u) pairs, constant beyond them.

    Parameters
    ----------
    params : InflowParams (``profile``, ``velocity`` = U [m s-1], ``roughness`` = k_s [m], ``table``)
    y : heights above the bed [m]
    depth : flow depth H [m]
    """
    y = np.asarray(y, float)
    if params.profile == "uniform":
        return np.full(y.shape, float(params.velocity))
    if params.profile == "log_law":
        ks = params.roughness
        denom = math.log(30.0 * depth / ks) - 1.0
        if denom <= 0:
            raise ConfigError(f"boundaries.inflow.roughness: given {ks}; the log law needs k_s < 30 H / e = {30 * depth / math.e:.4g} m")
        ustar = KARMAN * params.velocity / denom
        return np.maximum(0.0, ustar / KARMAN * np.log(np.maximum(30.0 * y / ks, 1e-300)))
    tab = np.asarray(params.table, float)
    return np.interp(y, tab[:, 0], tab[:, 1])


def regime_modes(froude: float) -> tuple[str, str]:
    """(inflow mode, outflow mode) for a Froude number (seed section 3.4.3.1).

    Sub-critical flow (Fr < 1) is controlled from downstream: known velocity at
    the inflow, known pressure at the outflow. Super-critical flow the reverse.
    """
    return ("known_velocity", "known_pressure") if froude < 1.0 else ("known_pressure", "known_velocity")


def _geometry(sim, who):
    info = sim.layout.info.get("open_channel")
    if info is None:
        raise ConfigError(f"boundaries.{who}: the scene {sim.config.scene.name!r} has no open boundaries; "
                          "use an open-channel scene (scene.name: open_channel or ice_sheet)")
    if sim.dim != 2:
        raise ConfigError(f"boundaries.{who}: open boundaries are implemented in 2D only")
    return info


def _row_of(y, rows, l0):
    """Row index of heights ``y`` among the row centres ``rows`` (-1 outside all bands).

    Row j's band is [midpoint(j-1, j), midpoint(j, j+1)), the first from
    rows[0] - dl/2 and the last up to rows[-1] + dl/2.
    """
    edges = np.empty(rows.size + 1)
    edges[1:-1] = 0.5 * (rows[1:] + rows[:-1])
    edges[0] = rows[0] - 0.5 * l0
    edges[-1] = rows[-1] + 0.5 * l0
    j = np.searchsorted(edges, y, side="right") - 1
    j[(j < 0) | (j >= rows.size)] = -1
    return j


def _row_means(values, rowidx, nrows):
    """Per-row means of ``values`` over entries with rowidx >= 0; NaN for empty rows."""
    ok = rowidx >= 0
    cnt = np.bincount(rowidx[ok], minlength=nrows)
    s = np.bincount(rowidx[ok], weights=values[ok], minlength=nrows)
    out = np.full(nrows, np.nan)
    nz = cnt > 0
    out[nz] = s[nz] / cnt[nz]
    return out


class _OpenBoundary(BoundaryHandler):
    """Shared set-up: geometry from the scene, the storage pool, ghost bookkeeping."""

    side: str = ""

    def _setup_common(self, sim):
        solver = sim.pressure_solver
        if not solver.supports_open_boundaries:
            raise ConfigError(
                f'pressure.solver: given "{solver.name}"; it does not support open boundaries (here {self.name}): '
                "their ghost rows are outside its pressure system, so the outflow's known pressure is not imposed; "
                "use pressure.solver eos")
        self.info = info = _geometry(sim, self.name)
        self.l0 = sim.l0
        self.rho = self.config.fluid.density
        self.g = self.config.fluid.gravity
        self.pool, self.owns_pool = get_pool(sim)
        if self.owns_pool:
            self.pool.sizing_hint = info.get("sizing_hint", "")
        st = sim.state
        self.ghosts = np.asarray(info[f"{self.side}_ghosts"], np.int64)
        self.ghost_row = np.asarray(info[f"{self.side}_ghost_row"], np.int64)
        # a ghost is its own parent, so the wall handler's ghost pass leaves its pressure alone
        st.ghost_parent[self.ghosts] = self.ghosts
        self.above = self.ghost_row >= 0
        self.below = ~self.above
        return info

    def _resolve_mode(self, index):
        mode = self.params.mode
        if mode == "auto":
            mode = regime_modes(self.info["froude"])[index]
            self.params = self.params.model_copy(update={"mode": mode})
        return mode

    def _near(self, sim, x_lo, x_hi, rows):
        """Fluid indices with x_lo <= x < x_hi and their row indices."""
        st = sim.state
        fl = sim.fluid_idx
        x = st.position[fl, 0]
        sel = fl[(x >= x_lo) & (x < x_hi)]
        return sel, _row_of(st.position[sel, 1], rows, self.l0)

    def variables(self, sim) -> dict:
        return pool_variables() if self.owns_pool else {}

    def sample(self, sim) -> dict:
        return pool_sample(self.pool) if self.owns_pool else {}

    # restart: the pool (saved by its owner) and this handler's counters
    def _own_state(self) -> dict:
        return {}

    def _load_own_state(self, values) -> None:
        pass

    def restart_state(self, sim) -> dict:
        out = self.pool.restart_state() if self.owns_pool else {}
        out["entered"] = np.array(self.pool.entered_by.get(self.name, 0))
        out["left"] = np.array(self.pool.left_by.get(self.name, 0))
        out.update(self._own_state())
        return out

    def load_restart_state(self, sim, values) -> None:
        if self.owns_pool:
            self.pool.load_restart_state(values)
        self.pool.entered_by[self.name] = int(values["entered"])
        self.pool.left_by[self.name] = int(values["left"])
        self._load_own_state(values)


# ----------------------------------------------------------------------------- inflow
class InflowParams(Params):
    mode: Literal["auto", "known_velocity", "known_pressure"] = Field(
        "auto", description="known_velocity (seed eq. 3.21), known_pressure (fill the number-density deficit), or auto: by the Froude number of the inflow (sub-critical -> known_velocity; seed 3.4.3.1)")
    profile: Literal["uniform", "log_law", "table"] = Field("uniform", description="inflow velocity profile u(y)")
    velocity: float = Field(0.1, ge=0, description="depth-mean inflow velocity U [m s-1] (uniform and log_law profiles; known_pressure: the initial ghost velocity)")
    roughness: float = Field(0.001, gt=0, description="log_law: equivalent sand roughness k_s [m]")
    table: Optional[list[tuple[float, float]]] = Field(
        None, description="table profile: [[height above bed [m], u [m s-1]], ...], increasing heights, linear interpolation")
    ramp_time: float = Field(0.0, ge=0, description="the inflow velocity rises linearly from 0 to u(y) over this time [s] (0 = at once)")
    window: float = Field(3.0, gt=0, description="known_pressure: zero-gradient velocity from the fluid within this many spacings of the inlet")
    ghost_pressure: Literal["fixed", "measured"] = Field(
        "fixed",
        description="pressure of the inflow ghosts and of entering particles: hydrostatic from the inflow depth H (fixed), or from the depth measured at the inlet (measured: top of the connected fluid within window spacings of the inlet line + dl/2, relaxed over depth_relax; seed 3.5.2 'hydrostatic pressure from the flow depth')")
    depth_relax: float = Field(0.1, gt=0, description="ghost_pressure measured: relaxation time of the measured inlet depth [s]")
    min_gap: float = Field(
        0.85, ge=0, lt=1.5,
        description="known_velocity: a row's conveyor holds (its entries kept as backlog, never dropped) while its front would come closer than this many spacings to a fluid particle")

    @model_validator(mode="after")
    def _table(self):
        if self.profile == "table":
            if not self.table or len(self.table) < 2:
                raise ValueError("table: the table profile needs at least two [height, u] pairs")
            ys = [r[0] for r in self.table]
            if any(b <= a for a, b in zip(ys, ys[1:])):
                raise ValueError("table: heights must increase")
            if any(r[1] < 0 for r in self.table):
                raise ValueError("table: velocities must be >= 0 (flow enters along +x)")
        return self


def inflow_rows_velocity(params, rows, depth) -> np.ndarray:
    """u(y_j) of the inflow rows at full ramp [m s-1]."""
    return profile_velocity(params, rows, depth)


def inflow_rate(params, rows, depth, spacing) -> float:
    """Particles entering per second at full ramp: sum_j u(y_j) / dl [s-1] (seed eq. 3.21)."""
    return float(inflow_rows_velocity(params, rows, depth).sum() / spacing)


class InflowBoundary(_OpenBoundary):
    """Inflow boundary with ghost layers and storage-particle recycling (seed 3.4.3.2).

    Known-velocity mode: particles enter row j at the rate u(y_j)/dl with the
    fractional remainder carried between steps (seed eq. 3.21), so that
    entered(t) = sum_j int_0^t u(y_j, t') dt' / dl exactly up to the remainders
    (< 1 per row). Known-pressure mode: particles enter where the inlet slot of a
    row is empty. See the module docstring for the geometry and the ghosts.
    Reports per frame ``inflow_entered``, ``inflow_returned`` and
    ``inflow_discharge_prescribed`` = dl^(d-1) sum_j u(y_j, t) [m2 s-1 in 2D].
    """

    name = "inflow"
    Params = InflowParams
    #: needs an open-channel scene: a 0.4 m channel, 5 rows deep; 0.1 s at 0.3 m/s enters about one particle per row
    example_config = {"scene": {"name": "open_channel", "spacing": 0.02, "channel_length": 0.4, "water_depth": 0.1,
                                "initial_velocity": "inflow"},
                      "boundaries": {"inflow": {"mode": "known_velocity", "velocity": 0.3}},
                      "time": {"end": 0.1}, "output": {"every": 0.05}}
    side = "inflow"

    def setup(self, sim) -> None:
        info = self._setup_common(sim)
        self.mode = self._resolve_mode(0)
        self.depth = info["depth"]
        self.rows = np.asarray(info["rows"], float)
        self.u_rows = inflow_rows_velocity(self.params, self.rows, self.depth)
        self.remainder = np.zeros(self.rows.size)
        self.offset = np.zeros(self.rows.size)
        self.returned = 0
        st = sim.state
        gy = st.position[self.ghosts, 1]
        self.ghost_y = gy
        #: inlet depth of the ghost pressure: H, or the measured one (ghost_pressure: measured)
        self.inlet_depth = float(self.depth)
        self.ghost_p = self.rho * self.g * np.maximum(self.inlet_depth - gy, 0.0)
        self.ghost_u = np.zeros(self.ghosts.size)
        self.ghost_u[self.above] = self.u_rows[self.ghost_row[self.above]]
        if self.mode == "known_pressure":
            self.row_u = self.u_rows.copy()
        st.pressure[self.ghosts] = self.ghost_p
        # known velocity: the ghost rows are a conveyor moving at u(y_j), offset by the
        # row's remainder a_j (in spacings); their front is the entry slot
        self.conv = self.ghosts[self.above]
        self.conv_row = self.ghost_row[self.above]
        self.conv_x0 = st.position[self.conv, 0].copy()
        self.front = self.conv[self.conv_x0 > -1.5 * self.l0]  # the first two conveyor columns
        self._set_ghost_velocity(sim, self._factor(sim.time))

    # ramp: u(t) = u f(t), f = min(1, t/T); F = int_0^t f
    def _factor(self, t):
        T = self.params.ramp_time
        return 1.0 if T <= 0 else min(1.0, t / T)

    def _ramp_integral(self, t):
        T = self.params.ramp_time
        if T <= 0:
            return t
        return t * t / (2.0 * T) if t < T else t - 0.5 * T

    def _set_ghost_velocity(self, sim, factor):
        v = sim.state.velocity
        v[self.ghosts, 0] = self.ghost_u * factor
        v[self.ghosts, 1:] = 0.0

    def before_step(self, sim) -> None:
        if self.mode == "known_velocity":
            self._set_ghost_velocity(sim, self._factor(sim.time))
        else:
            sel, r = self._near(sim, 0.0, self.params.window * self.l0, self.rows)
            mean = _row_means(sim.state.velocity[sel, 0], r, self.rows.size)
            ok = np.isfinite(mean)
            self.row_u[ok] = mean[ok]
            self.ghost_u[self.above] = self.row_u[self.ghost_row[self.above]]
            self._set_ghost_velocity(sim, 1.0)

    def _measure_depth(self, sim):
        """ghost_pressure measured: relax the inlet depth towards the top of the connected
        fluid within ``window`` spacings of the inlet line (+ dl/2) and update the ghost
        pressure rho g (h - y)."""
        from mpsframe.probes.basic import body_mask

        st = sim.state
        fl = sim.fluid_idx
        near = fl[st.position[fl, 0] < self.params.window * self.l0]
        if near.size < 3:
            return
        pos = st.position[near]
        body = pos[body_mask(pos, self.l0)]
        if not len(body):
            return
        h = float(body[:, 1].max()) + 0.5 * self.l0
        a = min(1.0, sim.dt / self.params.depth_relax)
        self.inlet_depth += a * (h - self.inlet_depth)
        self.ghost_p = self.rho * self.g * np.maximum(self.inlet_depth - self.ghost_y, 0.0)

    def after_pressure(self, sim) -> None:
        if self.params.ghost_pressure == "measured":
            self._measure_depth(sim)
        sim.state.pressure[self.ghosts] = self.ghost_p

    def after_positions(self, sim) -> None:
        st = sim.state
        pool = self.pool
        l0 = self.l0
        # fluid pushed back upstream across the inlet line returns to the pool
        fl = sim.fluid_idx
        back = fl[st.position[fl, 0] < 0.0]
        if self.mode == "known_velocity":
            # and fluid that closes up on a conveyor ghost (within half a spacing), e.g.
            # water thrown back over the ghost columns by a surge at the inlet
            near = fl[(st.position[fl, 0] >= 0.0) & (st.position[fl, 0] < 1.5 * l0)]
            if near.size:
                d = st.position[near][:, None, :] - st.position[self.front][None, :, :]
                hit = (d * d).sum(axis=2).min(axis=1) < (0.5 * l0) ** 2
                back = np.concatenate([back, near[hit]])
        if back.size:
            pool.give(back, "inflow")
            self.returned += int(back.size)
            fl = fl[st.kind[fl] == FLUID]
        if self.mode == "known_velocity":
            t0, t1 = sim.time, sim.time + sim.dt
            # a_j: the exact flux integral minus the entries (seed eq. 3.21)
            self.remainder += self.u_rows * ((self._ramp_integral(t1) - self._ramp_integral(t0)) / l0)
            # o_j: the conveyor, at u_j (1.5 u_j while it lags behind a_j), never ahead of a_j
            step = self.u_rows * self._factor(t1) * sim.dt / l0
            lag = self.remainder - self.offset > 1e-9
            new = np.minimum(self.offset + step * np.where(lag, 1.5, 1.0), self.remainder)
            if self.params.min_gap > 0:
                # hold a row whose front (ghost or entering particle) would close up on fluid
                near = fl[st.position[fl, 0] < 2.5 * l0]
                if near.size:
                    front = np.column_stack([(new - 0.5) * l0, self.rows])
                    d = st.position[near][None, :, :] - front[:, None, :]
                    blocked = (d * d).sum(axis=2).min(axis=1) < (self.params.min_gap * l0) ** 2
                    new[blocked] = self.offset[blocked]
            self.offset = new
            n = np.floor(self.offset).astype(np.int64)
            total = int(n.sum())
            if total:
                rows = np.repeat(np.arange(self.rows.size), n)
                first = np.cumsum(n) - n
                m = np.arange(total) - np.repeat(first, n)
                # the m-th of a row's n entries entered m periods before the last one:
                # it stands (o_j - 1 - m) spacings beyond the slot dl/2
                travel = np.repeat(self.offset, n) - 1.0 - m
                self.offset -= n
                self.remainder -= n
                idx = pool.take(total, "inflow")
                st.position[idx, 0] = 0.5 * l0 + travel * l0
                st.position[idx, 1] = self.rows[rows]
                st.velocity[idx, 0] = self.u_rows[rows] * self._factor(t1)
                st.velocity[idx, 1] = 0.0
                self._init(st, idx, self.rows[rows])
            st.position[self.conv, 0] = self.conv_x0 + self.offset[self.conv_row] * l0
        else:
            near = fl[st.position[fl, 0] < self.params.window * l0]
            r = _row_of(st.position[near, 1], self.rows, l0)
            ok = r >= 0
            near, r = near[ok], r[ok]
            xmin = np.full(self.rows.size, np.inf)
            np.minimum.at(xmin, r, st.position[near, 0])
            emit = np.nonzero(xmin >= 1.5 * l0)[0]
            if emit.size:
                # velocity of each row's first particle (zero gradient), else the ghosts'
                first_u = self.row_u.copy()
                if near.size:
                    order = np.lexsort((st.position[near, 0], r))
                    rs = r[order]
                    head = order[np.r_[True, rs[1:] != rs[:-1]]]
                    first_u[r[head]] = st.velocity[near[head], 0]
                idx = pool.take(int(emit.size), "inflow")
                x = np.where(np.isfinite(xmin[emit]), xmin[emit] - l0, 0.5 * l0)
                st.position[idx, 0] = x
                st.position[idx, 1] = self.rows[emit]
                st.velocity[idx, 0] = first_u[emit]
                st.velocity[idx, 1] = 0.0
                self._init(st, idx, self.rows[emit])
        pool.commit()

    def _init(self, st, idx, y):
        p = self.rho * self.g * np.maximum(self.inlet_depth - y, 0.0)
        st.pressure[idx] = p
        st.number_density[idx] = 0.0
        self.pool.init_entered(idx)

    def _own_state(self) -> dict:
        out = {"remainder": self.remainder.copy(), "offset": self.offset.copy(), "returned": np.array(self.returned),
               "inlet_depth": np.array(self.inlet_depth)}
        if self.mode == "known_pressure":
            out["row_u"] = self.row_u.copy()
        return out

    def _load_own_state(self, values) -> None:
        self.remainder[:] = values["remainder"]
        self.offset[:] = values["offset"]
        self.returned = int(values["returned"])
        if "inlet_depth" in values:
            self.inlet_depth = float(values["inlet_depth"])
            self.ghost_p = self.rho * self.g * np.maximum(self.inlet_depth - self.ghost_y, 0.0)
        if "row_u" in values:
            self.row_u[:] = values["row_u"]
            self.ghost_u[self.above] = self.row_u[self.ghost_row[self.above]]

    def prescribed_discharge(self, t) -> float:
        """q(t) = dl^(d-1) sum_j u(y_j, t): the known-velocity discharge [m2 s-1 in 2D]."""
        return float(self.u_rows.sum() * self._factor(t) * self.l0)

    def variables(self, sim) -> dict:
        out = super().variables(sim)
        out.update({
            "inflow_entered": ((), {}, {"units": "1", "long_name": "particles entered through the inflow, cumulative"}),
            "inflow_returned": ((), {}, {"units": "1", "long_name": "fluid particles pushed back across the inlet line, cumulative"}),
            "inflow_discharge_prescribed": ((), {}, {"units": "m2 s-1", "long_name": "prescribed inflow discharge per unit width, dl sum_j u(y_j)"}),
            "inflow_backlog": ((), {}, {"units": "1", "long_name": "entries due but held back because the conveyor was blocked by fluid, sum_j (a_j - o_j) (known_velocity)"}),
            "inflow_depth": ((), {}, {"units": "m", "long_name": "inlet depth of the ghost pressure (H, or the measured one with ghost_pressure: measured)"}),
        })
        return out

    def sample(self, sim) -> dict:
        out = super().sample(sim)
        out.update({"inflow_entered": self.pool.entered_by.get("inflow", 0), "inflow_returned": self.returned,
                    "inflow_backlog": float((self.remainder - self.offset).sum()), "inflow_depth": self.inlet_depth,
                    "inflow_discharge_prescribed": self.prescribed_discharge(sim.time) if self.mode == "known_velocity" else np.nan})
        return out


# ----------------------------------------------------------------------------- outflow
class OutflowParams(Params):
    mode: Literal["auto", "known_depth", "known_pressure", "known_velocity"] = Field(
        "auto", description="known_depth (ghost column height fixes the depth; ghost pressure extrapolated), known_pressure (hydrostatic pressure of the outflow depth preset on the ghosts), known_velocity, or auto: by the Froude number (sub-critical -> known_pressure; seed 3.4.3.1)")
    scheme: Literal["buffer", "fixed"] = Field(
        "buffer", description="buffer: a fluid particle crossing x = L becomes an outflow ghost, advected out of the ghost layers and then returned to the pool; fixed: fixed ghost columns, fluid returned to the pool within removal_gap of the first (seed 3.4.3.3)")
    ghost_velocity: Literal["extrapolated", "zero"] = Field(
        "extrapolated", description="ghost velocity outside known_velocity mode: zero gradient from the fluid, or zero (fixed scheme only, as in seed section 3.5.2)")
    velocity: Optional[float] = Field(None, ge=0, description="known_velocity: ghost streamwise velocity [m s-1]; default the inflow discharge / outflow depth")
    window: float = Field(3.0, gt=0, description="zero-gradient extrapolation from the fluid within this many spacings upstream of the outlet")
    removal_gap: float = Field(
        1.0, gt=0, le=1.5,
        description="fixed scheme: a fluid particle returns to the pool when it comes this close to the first ghost column [spacings] (1: the moving lattice never closes up on the fixed ghosts)")

    @model_validator(mode="after")
    def _zero(self):
        if self.scheme == "buffer" and self.ghost_velocity == "zero":
            raise ValueError("ghost_velocity: zero needs scheme: fixed (buffer ghosts must move out)")
        return self


class OutflowBoundary(_OpenBoundary):
    """Outflow boundary with ghost layers (seed 3.4.3.3); fluid leaving the channel
    returns to the storage pool.

    ``scheme: buffer`` (default): a fluid particle that crosses the outlet line
    x = L below the outflow depth (plus half a spacing) becomes an outflow ghost
    where it stands; the outflow ghosts move downstream at their row's velocity
    (zero gradient from the fluid just upstream, never negative, or the prescribed one), keep
    their height, carry the mode's pressure, and return to the pool when they have
    crossed the ``layers`` ghost columns (x >= L + layers dl). A particle crossing
    above the outflow depth returns to the pool at once, so the ghost column height
    is the outflow depth. The fluid thus sees its own lattice continue into the
    ghost region: no gap opens or closes at the outlet. (Measured in the laminar
    channel, docs/open_boundaries.md: with fixed ghosts and removal one spacing before
    them, the gap between the last fluid column and the ghosts opens from dl to
    2 dl between removals and the surface was drawn down by 28 % at the outlet;
    ghost rows moving as conveyors at the row velocity, mismatched with the
    disordered fluid, compressed it to n/n0 > 1.2 within 0.3 s.) The scene's
    ghost columns above the bed are the initial outflow ghosts.

    ``scheme: fixed``: the seed's fixed ghost columns up to the outflow depth;
    fluid reaching ``removal_gap`` spacings from the first column returns to the pool.

    Reports ``outflow_left`` (fluid particles that left through the outlet,
    cumulative) and ``outflow_ghosts`` (outflow ghosts above the bed) per frame.
    """

    name = "outflow"
    Params = OutflowParams
    #: needs an open-channel scene (as the inflow's example)
    example_config = {"scene": {"name": "open_channel", "spacing": 0.02, "channel_length": 0.4, "water_depth": 0.1,
                                "initial_velocity": "inflow"},
                      "boundaries": {"inflow": {"velocity": 0.3}, "outflow": {"mode": "known_pressure"}},
                      "time": {"end": 0.1}, "output": {"every": 0.05}}
    side = "outflow"

    def setup(self, sim) -> None:
        info = self._setup_common(sim)
        self.mode = self._resolve_mode(1)
        self.x_out = info["length"]
        self.layers = info["layers"]
        self.x_end = self.x_out + self.layers * self.l0
        self.depth = info["outflow_depth"]
        self.rows = np.asarray(info["outflow_rows"], float)
        self.top = self.rows[-1] + 0.5 * self.l0
        st = sim.state
        # below the bed: fixed ghosts (the bed's continuation); above: the ghost set
        self.bed = self.ghosts[self.below]
        self.bed_y = st.position[self.bed, 1].copy()
        self.buf = self.ghosts[self.above].copy()
        self.row_u = np.zeros(self.rows.size)
        self.row_p = self.rho * self.g * np.maximum(self.depth - self.rows, 0.0)
        if self.mode == "known_velocity":
            u = self.params.velocity
            if u is None:
                u = info["discharge"] / self.depth
            self.row_u[:] = u
        st.pressure[self.ghosts] = self.rho * self.g * np.maximum(self.depth - st.position[self.ghosts, 1], 0.0)
        self.buffer = self.params.scheme == "buffer"
        self.x_remove = self.x_out + (0.5 - self.params.removal_gap) * self.l0
        self.left_count = 0
        self._apply_velocity(sim)

    def _buf_rows(self, st):
        r = _row_of(st.position[self.buf, 1], self.rows, self.l0)
        far = r < 0
        if far.any():
            r[far] = np.where(st.position[self.buf[far], 1] < self.rows[0], 0, self.rows.size - 1)
        return r

    def _apply_velocity(self, sim):
        st = sim.state
        v = st.velocity
        v[self.bed] = 0.0
        v[self.buf] = 0.0
        if self.mode == "known_velocity" or self.params.ghost_velocity == "extrapolated":
            v[self.buf, 0] = self.row_u[self._buf_rows(st)]

    def before_step(self, sim) -> None:
        if self.mode != "known_velocity" and self.params.ghost_velocity == "extrapolated":
            sel, r = self._near(sim, self.x_out - self.params.window * self.l0, self.x_out, self.rows)
            mean = _row_means(sim.state.velocity[sel, 0], r, self.rows.size)
            ok = np.isfinite(mean)
            # an outlet admits no inflow: where the fluid next to it flows back, the ghosts
            # stand still instead of marching upstream into the fluid
            self.row_u[ok] = np.maximum(mean[ok], 0.0)
        self._apply_velocity(sim)

    def after_pressure(self, sim) -> None:
        st = sim.state
        p = st.pressure
        if self.mode == "known_pressure":
            p[self.buf] = self.rho * self.g * np.maximum(self.depth - st.position[self.buf, 1], 0.0)
            p[self.bed] = self.rho * self.g * (self.depth - self.bed_y)
            return
        sel, r = self._near(sim, self.x_out - self.params.window * self.l0, self.x_out, self.rows)
        mean = _row_means(p[sel], r, self.rows.size)
        ok = np.isfinite(mean)
        self.row_p[ok] = mean[ok]
        self.row_p[~ok] = 0.0  # a ghost row above the fluid: free-surface pressure
        p[self.buf] = np.maximum(self.row_p[self._buf_rows(st)], 0.0)
        # below the bed: hydrostatic continuation of the lowest row
        p[self.bed] = np.maximum(self.row_p[0] + self.rho * self.g * (self.rows[0] - self.bed_y), 0.0)

    def after_positions(self, sim) -> None:
        st = sim.state
        pool = self.pool
        fl = sim.fluid_idx
        if not self.buffer:
            out = fl[st.position[fl, 0] >= self.x_remove]
            if out.size:
                pool.give(out, "outflow")
                self.left_count += int(out.size)
            pool.commit()
            return
        # advect the outflow ghosts (the simulation moves only fluid), release those past the end
        if self.buf.size:
            st.position[self.buf, 0] += sim.dt * st.velocity[self.buf, 0]
            done = st.position[self.buf, 0] >= self.x_end
            if done.any():
                pool.release(self.buf[done])
                self.buf = self.buf[~done]
        x = st.position[fl, 0]
        cross = fl[x >= self.x_out]
        if cross.size:
            high = st.position[cross, 1] > self.top
            if high.any():
                pool.give(cross[high], "outflow")
            keep = cross[~high]
            if keep.size:
                pool.retire(keep, "outflow")
                st.position[keep, 0] = np.minimum(st.position[keep, 0], self.x_end - 1e-9 * self.l0)
                st.velocity[keep, 1:] = 0.0
                self.buf = np.concatenate([self.buf, keep])
            self.left_count += int(cross.size)
        pool.commit()

    def _own_state(self) -> dict:
        # the ghost set has a varying size: store it as a mask over the particles
        mask = np.zeros(self.pool.capacity, np.int8)
        mask[self.buf] = 1
        return {"row_u": self.row_u.copy(), "row_p": self.row_p.copy(), "buffer_mask": mask,
                "left_count": np.array(self.left_count)}

    def _load_own_state(self, values) -> None:
        self.row_u[:] = values["row_u"]
        self.row_p[:] = values["row_p"]
        self.buf = np.nonzero(np.asarray(values["buffer_mask"]) > 0)[0]
        self.left_count = int(values["left_count"])

    def variables(self, sim) -> dict:
        out = super().variables(sim)
        out["outflow_left"] = ((), {}, {"units": "1", "long_name": "fluid particles that left through the outlet, cumulative"})
        out["outflow_ghosts"] = ((), {}, {"units": "1", "long_name": "outflow ghosts above the bed"})
        return out

    def sample(self, sim) -> dict:
        out = super().sample(sim)
        out["outflow_left"] = self.left_count
        out["outflow_ghosts"] = int(self.buf.size)
        return out
