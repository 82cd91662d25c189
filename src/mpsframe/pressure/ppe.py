"""Projection MPS: pressure from a Poisson equation, solved with conjugate gradient.

The step of :class:`mpsframe.simulation.Simulation` predicts u*, r* and n*; this
solver turns n* (and u*) into the pressure of the fluid and the wall layer; the
Simulation then applies the pressure gradient (``stabilisation.gradient``; the
projection method of Koshizuka et al. 1998 uses the difference form
p_j - p_hat_i, chosen in configs/dam_break_ppe.yaml) and moves the particles.

Equation (Koshizuka & Oka 1996; Koshizuka et al. 1998; seed eqs. 3.11-3.15;
shared/reference/mps-formulas.md section 4), for every unknown particle i::

    -(1/rho) <lap p>_i + (alpha/dt**2) p_i = b_i                        [s-2]
    <lap p>_i = (2d/(lambda n0_lap)) sum_j (p_j - p_i) w(r_ij, re_lap)

with the source term b_i either

* ``number_density`` (Koshizuka & Oka 1996, default):
  b_i = gamma (n*_i - n0)/(n0 dt**2), gamma = ``relaxation``;
* ``tanaka_masunaga`` (Tanaka & Masunaga 2010, mixed source):
  b_i = -<div u*>_i/dt + gamma_m (n^k_i - n0)/(n0 dt**2), gamma_m =
  ``mixed_relaxation``, n^k the number density at the start of the step
  (positions r^n = r* - dt u*).

Unknowns are the fluid and wall-layer particles with n*_i >= beta n0 (and, with
``surface_asymmetry``, not both n*_i < n0 and an asymmetric neighbourhood); the
others (free surface) have the Dirichlet condition p = p_s, with p_s = rho |g|
``surface_depth`` l0 (0 by default; the same surface pressure as the eos solver's),
and p_s is the floor of the clipped pressures. The system is solved for p - p_s
(the MPS Laplacian of a constant is zero, so only the compressibility term moves
to the right-hand side). Ghost particles are not
in the system (they take their parent's pressure in WallBoundary.after_pressure).
A cluster of unknowns that touches no Dirichlet particle gets its diagonal doubled.

Time step: no acoustic limit; the default ``time.dt_max`` becomes
min(l0/U, gravity_dt sqrt(l0/g)) (see :meth:`PPESolver.default_dt_max`), and a step
that the output time shortened reuses the previous pressure (``clipped_step``).
Measurements and the choices behind the defaults: docs/ppe.md.
"""

from __future__ import annotations

import time as _time
from pathlib import Path
from typing import ClassVar, Literal, Optional

import numpy as np
from numba import njit
from pydantic import Field

from mpsframe import variables as var
from mpsframe.components import Params, PressureSolver
from mpsframe.errors import ConfigError, NumericalFailure
from mpsframe.operators.generate import load_loops
from mpsframe.pressure.cg import import_pyamg
from mpsframe.pressure.solvers import make_solver
from mpsframe.state import WALL
from mpsframe.timestep import LIMITS

LOOPS = Path(__file__).with_name("ppe_loops.py")


class PPEParams(Params):
    beta: float = Field(0.97, gt=0, lt=1, description="free-surface threshold: n* < beta n0 gives the Dirichlet condition p = p_s (0 by default, see surface_depth; Koshizuka & Oka 1996: 0.97)")
    source: Literal["number_density", "tanaka_masunaga"] = Field(
        "number_density",
        description="PPE source: number_density gamma (n* - n0)/(n0 dt^2) (Koshizuka & Oka 1996), or tanaka_masunaga -div u*/dt + gamma_m (n^k - n0)/(n0 dt^2) (Tanaka & Masunaga 2010)")
    surface_asymmetry: Optional[float] = Field(
        0.2, gt=0,
        description="second free-surface criterion (fluid and wall layer): a particle with n* < n0 and neighbourhood asymmetry |sum r_ij w|/(n0 l0) above this gets the Dirichlet condition (Khayyer, Gotoh & Shao 2009's auxiliary criterion; the same as the eos solver's); null = off")
    surface_depth: float = Field(
        0.0, ge=0, le=1,
        description="free-surface (Dirichlet) particles take p = rho |g| surface_depth l0 instead of 0 (and it is the floor of clipped and dry-wall pressures): their depth below the free surface in spacings, as for the eos solver (0 = the MPS convention)")
    relaxation: float = Field(0.5, gt=0, le=1.0, description="gamma of the number_density source (1 in Koshizuka & Oka 1996, which blows up in the dam-break collapse here; 0.2 in the Koshizuka-lab sample code, which lets the surge compress past checks.max_compression at the far-wall impact; docs/ppe.md)")
    mixed_relaxation: float = Field(0.01, ge=0, le=1.0, description="gamma_m of the number-density term of the tanaka_masunaga source")
    compressibility: float = Field(0.45e-9, ge=0, description="alpha [Pa-1]: alpha/dt^2 is added to the diagonal (Koshizuka-lab sample: 0.45e-9, water); 0 = incompressible")
    gravity_dt: float = Field(
        0.03, gt=0,
        description="default time.dt_max = min(l0/U, gravity_dt sqrt(l0/g)): the number-density source leaves a residual compression ~ g dt^2/(gamma l0) near walls, which destabilises the rest state above about 0.05 (Koshizuka-lab sample: 0.02); an explicit time.dt_max overrides it")
    clip_negative: bool = Field(True, description="set negative solved pressures to 0 (Koshizuka et al. 1998); with surface_depth > 0, pressures below the surface pressure to it")
    preconditioner: Literal["jacobi", "none", "ic", "ic_reuse", "amg", "amg_reuse"] = Field(
        "jacobi", description="CG preconditioner: jacobi (inverse diagonal), none, ic (incomplete Cholesky with the matrix's sparsity, relaxed by ic_omega, built every step in numba: ICCG), ic_reuse (the same factor kept across steps, rebuilt as amg_reuse is, by ic_rebuild_ratio), amg (pyamg smoothed aggregation, V-cycle, built every step; needs the optional pyamg), or amg_reuse (the same hierarchy kept across steps, rebuilt when the iterations rise past amg_rebuild_ratio times those after the last build or the pressure targets change; the system keeps one row per target, free-surface rows as identity rows)")
    ic_omega: float = Field(
        0.97, ge=0.0, le=1.0,
        description="ic, ic_reuse: share of the dropped fill added to the pivots (0: IC(0), Meijerink & van der Vorst 1977; 1: modified IC, Gustafsson 1978)")
    ic_rebuild_ratio: float = Field(
        1.5, gt=1.0,
        description="ic_reuse: refactor when a solve takes more than this times the iterations of the first solve after the last factorisation")
    amg_rebuild_ratio: float = Field(
        1.5, gt=1.0,
        description="amg_reuse: rebuild the hierarchy when a solve takes more than this times the iterations of the first solve after the last build")
    cg_backend: Literal["scipy", "numba"] = Field(
        "scipy",
        description="CG implementation: scipy.sparse.linalg.cg, or the same preconditioned CG compiled with numba (no Python call per iteration; jacobi or none only); ic always runs its own numba CG")
    tolerance: float = Field(1e-8, gt=0, lt=1, description="CG stops when ||b - A p|| <= tolerance ||b||")
    maxiter: int = Field(5000, ge=1, description="CG iteration cap; reaching it is a numerical failure (exit 3)")
    initial_guess: Literal["previous", "zero"] = Field("previous", description="CG initial guess: the previous step's pressure, or zero")
    clipped_step: Literal["reuse", "unclipped", "step"] = Field(
        "reuse",
        description="a step that the output time shortened: reuse the previous step's pressure (no solve), solve with the last unclipped dt in the number-density terms, or solve with its own dt (pressure ~ 1/dt^2: spikes at the frames)")


@njit(cache=True)
def floating_rows(indptr, indices, touches):
    """Rows of the PPE graph not connected to any Dirichlet particle.

    Breadth-first search from the rows that have a Dirichlet neighbour
    (``touches``) over the off-diagonal pattern of the CSR matrix. A cluster of
    unknowns with no Dirichlet particle would make the Laplacian singular; its
    diagonal is doubled (Koshizuka-lab sample code, mps-formulas.md section 4).
    """
    m = touches.shape[0]
    reached = touches.copy()
    queue = np.empty(m, np.int64)
    tail = 0
    for r in range(m):
        if reached[r]:
            queue[tail] = r
            tail += 1
    head = 0
    while head < tail:
        r = queue[head]
        head += 1
        for p in range(indptr[r], indptr[r + 1]):
            c = indices[p]
            if not reached[c]:
                reached[c] = True
                queue[tail] = c
                tail += 1
    return ~reached


def assemble(sim, loops, rows, row_of, compressibility=0.0, dt=None, unknown=None):
    """Assemble the PPE matrix for ``rows`` as a scipy CSR matrix.

    A = -(1/rho) <lap> + (alpha/dt**2) I restricted to the unknowns, with the
    diagonal of every floating cluster (no Dirichlet neighbour anywhere in the
    cluster) doubled. Returns (A, diag, n_floating).

    ``unknown`` (bool per row, default all): the rows that are unknowns; the others
    (free-surface targets of the fixed-size system of :mod:`mpsframe.pressure.amg_reuse`)
    become identity rows d e_t, d the mean diagonal of the unknowns, with empty
    columns (``row_of`` is -1 for them), so that the unknown block is the matrix of
    the unknowns alone.
    """
    import scipy.sparse as sp

    st = sim.state
    m = rows.shape[0]
    all_unknown = unknown is None
    if all_unknown:
        unknown = np.ones(m, np.bool_)
    coef = 2.0 * sim.dim / (sim.lam * sim.n0_lap * sim.rho)
    indptr, indices, data, diag, touches = loops.ppe_matrix(
        st.position, st.kind, sim.nl.start, sim.nl.index, rows, row_of, unknown, sim.re_lap, coef, sim.period)
    if compressibility > 0.0:
        diag[unknown] += compressibility / (dt if dt is not None else sim.dt) ** 2
    floating = floating_rows(indptr, indices, touches)
    nfloat = int(np.count_nonzero(floating))
    if nfloat:
        diag[floating] *= 2.0
    if not all_unknown:
        diag[~unknown] = float(diag[unknown].mean()) if unknown.any() else 1.0
    data[indptr[:-1]] = diag
    return sp.csr_matrix((data, indices, indptr), shape=(m, m)), diag, nfloat


class PPESolver(PressureSolver):
    """Projection-MPS pressure: Poisson equation with the MPS Laplacian, solved by CG.

    -(1/rho) <lap p>_i + (alpha/dt^2) p_i = b_i on fluid and wall-layer particles
    with n*_i >= beta n0, p = p_surface (0 by default, ``surface_depth``) on the
    others (Koshizuka & Oka 1996; Koshizuka et
    al. 1998; seed eqs. 3.11-3.15). The matrix is assembled in numba straight into
    CSR arrays from the step's neighbour list (radius re_laplacian, constants
    n0_laplacian, lambda) and solved with ``scipy.sparse.linalg.cg``, Jacobi
    preconditioned by default. A solve that does not reach the tolerance raises
    :class:`~mpsframe.simulation.NumericalFailure`. No acoustic time-step limit.

    The wall layer's pressure is an unknown of the system: this solver puts the
    wall particles among the number-density and pressure targets and switches a
    ``wall`` boundary left at its default ``pressure: extrapolated`` to
    ``pressure: solver`` (so that it keeps the solved value and only fills the
    ghosts); an explicit ``boundaries.wall.pressure: extrapolated`` is a config
    error.

    Open boundaries (``inflow``, ``outflow``) are a config error: their ghost rows
    are outside the system, so the outflow's known pressure would not be imposed
    (see :meth:`_refuse_open_boundaries`).

    Per output frame (mean and max over the steps since the previous frame):
    ``cg_iterations_*``, ``cg_residual_*`` (final ||b - A p||/||b||), and
    ``ppe_unknowns``, ``ppe_floating`` (rows of the last solve; rows whose diagonal
    was doubled), ``ppe_time_s`` (assembly + solve wall time since the frame before)
    and ``ppe_solve_s`` (the CG part of it).
    """

    name = "ppe"
    Params = PPEParams
    computes = "pressure Poisson equation (CG)"
    acoustic: ClassVar[bool] = False
    #: open boundaries' ghost rows are outside the Poisson system (ppe_matrix takes fluid and
    #: wall-layer neighbours only), so the outflow's known pressure would not be imposed.
    #: Measured with --set pressure.solver=ppe: the bed pressure at the outlet of
    #: configs/laminar_channel.yaml drifts from 0.9 to 0.12 rho g H in 3 steps, and
    #: configs/ice_sheet_short.yaml stops within 3 steps on compression at the outlet.
    supports_open_boundaries: ClassVar[bool] = False
    example_config = {"pressure": {"solver": "ppe"}, "scene": {"name": "hydrostatic", "spacing": 0.02, "tank_length": 0.2,
                                                               "water_depth": 0.1, "tank_height": 0.2}}

    STEP_VARIABLES = {
        "cg_iterations_mean": ((), "f8", {"units": "1", "long_name": "mean CG iterations per pressure solve since the previous frame"}),
        "cg_iterations_max": ((), "i4", {"units": "1", "long_name": "max CG iterations per pressure solve since the previous frame"}),
        "cg_residual_mean": ((), "f8", {"units": "1", "long_name": "mean final relative residual ||b - A p||/||b|| since the previous frame"}),
        "cg_residual_max": ((), "f8", {"units": "1", "long_name": "max final relative residual ||b - A p||/||b|| since the previous frame"}),
        "ppe_unknowns": ((), "i4", {"units": "1", "long_name": "unknowns of the last pressure solve"}),
        "ppe_floating": ((), "i4", {"units": "1", "long_name": "rows of the last solve in clusters with no Dirichlet particle (diagonal doubled)"}),
        "ppe_time_s": ((), "f8", {"units": "s", "long_name": "wall time of PPE assembly and solve since the previous frame"}),
        "ppe_solve_s": ((), "f8", {"units": "s", "long_name": "wall time of the CG solves since the previous frame (part of ppe_time_s)"}),
        "ppe_setup_s": ((), "f8", {"units": "s", "long_name": "wall time of preconditioner set-up (AMG hierarchy builds, incomplete-Cholesky factorisations) since the previous frame (part of ppe_solve_s)"}),
        "ppe_preconditioner_builds": ((), "i4", {"units": "1", "long_name": "preconditioner builds (AMG hierarchies, incomplete-Cholesky factors) since the previous frame"}),
    }

    def __init__(self, params, config):
        super().__init__(params, config)
        pc = params.preconditioner
        if pc in ("amg", "amg_reuse") and params.cg_backend == "numba":
            raise ConfigError(f'pressure.preconditioner: given "{pc}"; pressure.cg_backend "numba" takes jacobi or none (use cg_backend "scipy" for {pc})')
        if pc in ("amg", "amg_reuse") and import_pyamg() is None:
            raise ConfigError(f'pressure.preconditioner: given "{pc}"; it needs the optional package pyamg, which is not installed (pip install pyamg)')
        #: the CG solver (mpsframe.pressure.cg), kept for the run: it may keep a preconditioner across steps
        self.linear_solver = make_solver(pc, params.cg_backend, params.tolerance, params.maxiter, params.amg_rebuild_ratio,
                                         params.ic_omega, params.ic_rebuild_ratio)

    # ------------------------------------------------------------------ set-up
    def default_dt_max(self, sim) -> float:
        """Upper bound on dt [s] that this solver asks for: gravity_dt sqrt(l0/g).

        Used by the Simulation as the default ``time.dt_max`` (with l0/U); the
        resolved config records the value used.
        """
        g = self.config.fluid.gravity
        return self.params.gravity_dt * float(np.sqrt(sim.l0 / g)) if g > 0 else np.inf

    def step_variables(self, sim) -> list:
        return [var.step(name, attrs.get("units"), attrs.get("long_name", ""), dtype)
                for name, (_, dtype, attrs) in self.STEP_VARIABLES.items()]

    def step_values(self, sim) -> dict:
        return dict(self.stats)

    def setup(self, sim) -> None:
        self.loops = load_loops(LOOPS, sim.kernel)
        st = sim.state
        # the wall layer's pressure is an unknown of the Poisson equation
        sim.couplings.claim_wall_pressure(f"pressure solver {self.name!r}")
        #: pressure of the Dirichlet (free-surface) particles [Pa]: rho |g| surface_depth l0, as the eos solver's
        self.p_surface = float(self.config.fluid.density * np.linalg.norm(sim.gvec) * self.params.surface_depth * sim.l0)
        sim.couplings.surface_pressure = self.p_surface
        walls = np.nonzero(st.kind == WALL)[0]
        if len(walls):
            sim.couplings.add_number_density_targets(walls)
            sim.couplings.add_pressure_targets(walls)
        self.row_of = np.full(st.capacity, -1, np.int64)
        self.reads_surface_asymmetry = self.params.surface_asymmetry is not None
        #: the neighbourhood asymmetry, filled by the number-density pass
        self.asymmetry = sim.couplings.surface_asymmetry() if self.reads_surface_asymmetry else None
        self._reset()
        self._dt_unclipped = None
        self._reused_time = np.nan  # time stepped on a reused pressure since the last solve (nan: no solve yet)
        self.stats = dict(cg_iterations_mean=np.nan, cg_iterations_max=0, cg_residual_mean=np.nan,
                          cg_residual_max=np.nan, ppe_unknowns=0, ppe_floating=0, ppe_time_s=0.0, ppe_solve_s=0.0,
                          ppe_setup_s=0.0, ppe_preconditioner_builds=0)

    def _reset(self):
        self._n = 0
        self._it_sum = 0
        self._it_max = 0
        self._res_sum = 0.0
        self._res_max = 0.0
        self._time = 0.0
        self._solve_time = 0.0
        ls = getattr(self, "linear_solver", None)
        self._setup0 = ls.setup_s if ls is not None else 0.0
        self._builds0 = ls.builds if ls is not None else 0

    def restart_state(self, sim) -> dict:
        """The clipped-step bookkeeping: the last unclipped dt and the time stepped on a reused pressure."""
        dt = np.nan if self._dt_unclipped is None else self._dt_unclipped
        return {"dt_unclipped": np.float64(dt), "reused_time": np.float64(self._reused_time)}

    def load_restart_state(self, sim, values) -> None:
        dt = float(values["dt_unclipped"])
        self._dt_unclipped = None if not np.isfinite(dt) else dt
        self._reused_time = float(values["reused_time"])

    def frame_written(self, sim) -> None:
        """Start a new statistics window."""
        self._reset()

    # ------------------------------------------------------------------ step
    def source_time_step(self, sim):
        """(dt_s, reuse): the dt [s] of the number-density terms, and whether this
        step keeps the previous pressure instead of solving.

        The number-density source asks the step to remove a fraction gamma of the
        density error, gamma (n* - n0)/(n0 dt^2). At rest its pressure is right only
        in the steady state of a constant dt: near a wall the fluid keeps a residual
        compression of order g dt^2/(gamma l0) that the source turns back into the
        hydrostatic pressure. A step that the output time shortened to dt' < dt
        breaks that balance exactly at the frames: solved with its own dt
        (``clipped_step: step``) the pressure spikes by up to (dt/dt')^2 and kicks the
        particles (the resting tank blows up); solved with the last unclipped dt
        (``unclipped``) it misses the part carried by the residual compression (the
        tank's bed reads 0.22 rho g H at the frames, docs/ppe.md); ``reuse``
        (default) applies the previous step's pressure over dt' (the free-surface
        particles of this step set to the surface pressure), as long as the time
        stepped on a reused pressure since the last solve stays below one unclipped dt.
        """
        dt = sim.dt
        mode = self.params.clipped_step
        clipped = (sim.dt_limit == LIMITS.index("output_time") and self._dt_unclipped is not None
                   and dt < self._dt_unclipped)
        if not clipped or mode == "step":
            if sim.dt_limit != LIMITS.index("output_time"):
                self._dt_unclipped = dt
            return dt, False
        if mode == "reuse" and self._reused_time + dt < self._dt_unclipped:  # nan (no solve yet) compares False
            return dt, True
        return self._dt_unclipped, False

    def source(self, sim, rows, dt_s=None) -> np.ndarray:
        """Right-hand side b [s-2] for the unknown particles ``rows``.

        ``dt_s``: time step of the number-density terms (default sim.dt); the
        divergence term of tanaka_masunaga uses the step's dt.
        """
        pr = self.params
        st = sim.state
        dt = sim.dt
        dt_s = dt if dt_s is None else dt_s
        n0 = sim.n0
        if pr.source == "number_density":
            return pr.relaxation * (st.number_density[rows] - n0) / (n0 * dt_s * dt_s)
        # Tanaka & Masunaga (2010): div u* at r*, number density n^k at r^n = r* - dt u*
        nl = sim.nl
        div = self._work("div", st.capacity)
        sim.ops.divergence(st.position, nl.start, nl.index, rows, st.velocity, sim.re, n0, sim.period, div)
        b = -div[rows] / dt
        if pr.mixed_relaxation > 0.0:
            fl = sim.fluid_idx
            prev = self._work("pos_prev", st.position.shape)
            prev[:] = st.position
            prev[fl] -= dt * st.velocity[fl]
            nk = self._work("nk", st.capacity)
            sim.ops.number_density(prev, nl.start, nl.start[1:], nl.index, rows, sim.re, sim.period, nk)
            b += pr.mixed_relaxation * (nk[rows] - n0) / (n0 * dt_s * dt_s)
        return b

    def _work(self, name, shape):
        arr = getattr(self, "_w_" + name, None)
        shape = shape if isinstance(shape, tuple) else (shape,)
        if arr is None or arr.shape != shape:
            arr = np.zeros(shape)
            setattr(self, "_w_" + name, arr)
        return arr

    def solve(self, A, b, diag, x0, key=None):
        """CG solve of A x = b with the configured solver; returns (x, iterations, relative residual, info)."""
        return self.linear_solver.solve(A, b, diag, x0, key)

    def compute(self, sim) -> None:
        t0 = _time.perf_counter()
        pr = self.params
        st = sim.state
        p = st.pressure
        targets = sim.pressure_targets
        interior = st.number_density[targets] >= pr.beta * sim.n0
        if self.asymmetry is not None:
            # filled by the Simulation's number-density pass (fluid and wall layer);
            # a compressed particle (n* >= n0) is never free surface: it needs its pressure
            interior &= (self.asymmetry[targets] <= pr.surface_asymmetry) | (st.number_density[targets] >= sim.n0)
        rows = targets[interior]
        p_s = self.p_surface
        p[targets[~interior]] = p_s
        m = rows.shape[0]
        its, res, nfloat = 0, 0.0, 0
        dt_s, reuse = self.source_time_step(sim)
        self._reused_time = self._reused_time + sim.dt if reuse else 0.0
        if reuse:
            self._time += _time.perf_counter() - t0
            self.stats["ppe_time_s"] = self._time
            return
        if m:
            row_of = self.row_of
            row_of.fill(-1)
            fixed = self.linear_solver.fixed_size
            if fixed:  # one row per target, the free-surface ones as identity rows
                row_of[rows] = np.nonzero(interior)[0]
                A, diag, nfloat = assemble(sim, self.loops, targets, row_of, pr.compressibility, dt_s, interior)
            else:
                row_of[rows] = np.arange(m)
                A, diag, nfloat = assemble(sim, self.loops, rows, row_of, pr.compressibility, dt_s)
            b = self.source(sim, rows, dt_s)
            x0 = p[rows].copy() if pr.initial_guess == "previous" else None
            if p_s != 0.0:
                # solve for p - p_s (zero on the Dirichlet particles): the Laplacian is unchanged,
                # the compressibility term alpha p_s / dt^2 moves to the right-hand side
                if pr.compressibility > 0.0:
                    b = b - (pr.compressibility / (dt_s * dt_s)) * p_s
                if x0 is not None:
                    x0 -= p_s
            t1 = _time.perf_counter()
            if fixed:
                bf = np.zeros(targets.shape[0])
                bf[interior] = b
                x0f = None
                if x0 is not None:
                    x0f = np.zeros(targets.shape[0])
                    x0f[interior] = x0
                x, its, res, info = self.solve(A, bf, diag, x0f, targets)
                x = x[interior]
            else:
                x, its, res, info = self.solve(A, b, diag, x0, rows)
            self._solve_time += _time.perf_counter() - t1
            if info != 0 or not np.isfinite(res):
                raise NumericalFailure(
                    f"pressure Poisson equation: CG did not converge (info {info}): relative residual {res:.3g} "
                    f"> pressure.tolerance {pr.tolerance:g} after {its} iterations (pressure.maxiter {pr.maxiter}, "
                    f"{m} unknowns, preconditioner {pr.preconditioner})", sim.time, sim.steps)
            if p_s != 0.0:
                x += p_s
            if pr.clip_negative:
                np.maximum(x, p_s, out=x)
            p[rows] = x
        self._n += 1
        self._it_sum += its
        self._it_max = max(self._it_max, its)
        self._res_sum += res
        self._res_max = max(self._res_max, res)
        self._time += _time.perf_counter() - t0
        self.stats.update(cg_iterations_mean=self._it_sum / self._n, cg_iterations_max=self._it_max,
                         cg_residual_mean=self._res_sum / self._n, cg_residual_max=self._res_max,
                         ppe_unknowns=m, ppe_floating=nfloat, ppe_time_s=self._time, ppe_solve_s=self._solve_time,
                         ppe_setup_s=self.linear_solver.setup_s - self._setup0,
                         ppe_preconditioner_builds=self.linear_solver.builds - self._builds0)
