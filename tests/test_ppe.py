"""Projection-MPS pressure solver ``ppe`` (mpsframe/pressure/ppe.py).

Unit tests of the assembled pressure Poisson matrix (symmetric positive definite,
floating clusters) and of the solve on a manufactured Poisson problem (second-order
convergence on a particle lattice); the output contract (CG statistics per frame,
exit 3 on a solve that does not converge, the wall-layer pressure mode); coarse
validation runs (dam-break front against Martin & Moyce 1952, resting tank against
rho g H and against WC-MPS); and what the collision model changes. Finer runs are
marked ``slow`` (``pytest --runslow``). Measured numbers: docs/ppe.md.
"""

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from mpsframe.analysis.metrics import martin_moyce_rms
from mpsframe.kernels.lattice import lattice_constants
from mpsframe.neighbors import build_neighbor_list
from mpsframe.operators import load_operators
from tests._loops import all_loops
from mpsframe.plugins import get_registry
from mpsframe.pressure.ppe import PPEParams, PPESolver, assemble
from tests.conftest import run
from mpsframe.io.reader import open_output

ROOT = Path(__file__).resolve().parents[1]
PPE_CFG = ROOT / "configs" / "dam_break_ppe.yaml"
HYDRO_CFG = ROOT / "configs" / "hydrostatic_ppe.yaml"
HYDRO_WC_CFG = ROOT / "configs" / "hydrostatic.yaml"
A = 0.05715  # Martin & Moyce column width [m]
KERNELS = get_registry().names("kernel")


# ---------------------------------------------------------------------------
# the assembled matrix
# ---------------------------------------------------------------------------
def lattice_sim(pos, kernel="spiky", rho=1.0, l0=0.1, re=2.1, re_lap=3.1):
    """A minimal stand-in for a Simulation on the particles ``pos`` (all fluid)."""
    k = get_registry().get("kernel", kernel)
    dim = pos.shape[1]
    n0, n0_lap, lam = lattice_constants(k, dim, l0, re, re_lap)
    nl = build_neighbor_list(pos, np.ones(len(pos), bool), re_lap * l0, pos.min(0) - l0, pos.max(0) + l0,
                             short_radius=re * l0)
    st = SimpleNamespace(position=pos, kind=np.zeros(len(pos), np.int8))
    sim = SimpleNamespace(state=st, dim=dim, l0=l0, re=re * l0, re_lap=re_lap * l0, n0=n0, n0_lap=n0_lap,
                          lam=lam, rho=rho, ops=load_operators(k), kernel=k, nl=nl, period=np.zeros(dim), dt=1e-3)
    n = np.zeros(len(pos))
    sim.ops.number_density(pos, nl.start, nl.short_end, nl.index, np.arange(len(pos)), sim.re, sim.period, n)
    return sim, n


def block(dim, m, l0=0.1):
    g = np.meshgrid(*[np.arange(m) * l0] * dim, indexing="ij")
    return np.stack([a.ravel() for a in g], axis=1)


def system(sim, rows, compressibility=0.0):
    row_of = np.full(sim.state.position.shape[0], -1, np.int64)
    row_of[rows] = np.arange(len(rows))
    return assemble(sim, all_loops(sim.kernel), rows, row_of, compressibility, sim.dt)


@pytest.mark.parametrize("dim,m", [(2, 14), (3, 7)])
def test_fixed_size_assembly_is_the_embedded_matrix_of_the_unknowns(dim, m):
    """The fixed-size system assembled in one pass (one row per target, free-surface rows as
    identity rows) is bit for bit the reduced matrix embedded by fixed_size_system."""
    from tests._fixed_size import fixed_size_system

    sim, n = lattice_sim(block(dim, m))
    targets = np.arange(len(n))
    interior = n >= 0.97 * sim.n0
    rows = targets[interior]
    A, diag, nfloat = system(sim, rows, compressibility=0.45e-9)
    Af, df, _, _ = fixed_size_system(A, diag, np.zeros(len(rows)), None, np.nonzero(interior)[0], len(targets))
    row_of = np.full(len(n), -1, np.int64)
    row_of[rows] = np.nonzero(interior)[0]
    B, dB, nfB = assemble(sim, all_loops(sim.kernel), targets, row_of, 0.45e-9, sim.dt, interior)
    assert nfB == nfloat
    np.testing.assert_array_equal(B.indptr, Af.indptr)
    np.testing.assert_array_equal(B.indices, Af.indices)
    np.testing.assert_array_equal(B.data, Af.data)
    np.testing.assert_array_equal(dB, df)


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("dim,m", [(2, 14), (3, 7)])
def test_matrix_symmetric_positive_definite_interior_problem(kernel, dim, m):
    """A fluid block: particles with n < 0.97 n0 (the outer layer) are Dirichlet, the
    interior are unknowns. The matrix is exactly symmetric and positive definite."""
    sim, n = lattice_sim(block(dim, m), kernel)
    rows = np.nonzero(n >= 0.97 * sim.n0)[0]
    assert 0 < len(rows) < len(n)
    A, diag, nfloat = system(sim, rows)
    assert nfloat == 0
    M = A.toarray()
    assert np.array_equal(M, M.T)
    np.testing.assert_array_equal(np.diag(M), diag)
    assert np.linalg.eigvalsh(M).min() > 1e-8 * diag.max()
    # weakly diagonally dominant rows, strictly where a Dirichlet neighbour is
    assert (M.sum(axis=1) >= -1e-12 * diag.max()).all()


def test_floating_cluster_gets_a_doubled_diagonal():
    """No Dirichlet particle at all: the bare MPS Laplacian is singular (constant null
    vector); the doubled diagonal (Koshizuka-lab sample) makes it definite."""
    sim, n = lattice_sim(block(2, 8))
    rows = np.arange(len(n))
    A, diag, nfloat = system(sim, rows)
    assert nfloat == len(rows)
    M = A.toarray()
    assert np.linalg.eigvalsh(M).min() > 0.1 * diag.min() / 2
    bare = M - np.diag(diag) + np.diag(diag / 2)  # undo the doubling
    np.testing.assert_allclose(bare @ np.ones(len(rows)), 0.0, atol=1e-9 * diag.max())
    # compressibility alone also regularises it, by alpha/dt^2 on the diagonal
    A2, diag2, _ = system(sim, rows, compressibility=1e-6)
    np.testing.assert_allclose(diag2, 2 * (diag / 2 + 1e-6 / sim.dt ** 2))


def manufactured_error(h, kernel="spiky"):
    """Solve lap p = f on [0, 1]^2, p = sin(pi x) sin(pi y) (f = -2 pi^2 p), unknowns
    on the lattice inside, the exact p on 4 layers of Dirichlet particles outside;
    return the max error of the CG solution on the unknowns."""
    n = int(round(1.0 / h))
    ax = (np.arange(-4, n + 4) + 0.5) * h
    g = np.meshgrid(ax, ax, indexing="ij")
    pos = np.stack([a.ravel() for a in g], axis=1)
    sim, _ = lattice_sim(pos, kernel, l0=h)
    inside = np.all((pos > 0) & (pos < 1), axis=1)
    rows = np.nonzero(inside)[0]
    exact = np.sin(np.pi * pos[:, 0]) * np.sin(np.pi * pos[:, 1])
    A, diag, nfloat = system(sim, rows)
    assert nfloat == 0
    # A p_u = (1/rho) (lap q - f) with q = exact on Dirichlet particles, 0 on unknowns
    q = np.where(inside, 0.0, exact)
    lap_q = np.zeros(len(pos))
    sim.ops.laplacian(pos, sim.nl.start, sim.nl.index, rows, q, sim.re_lap, sim.n0_lap, sim.lam, sim.period, lap_q)
    b = lap_q[rows] + 2 * np.pi ** 2 * exact[rows]
    solver = PPESolver(PPEParams(tolerance=1e-12, maxiter=20000), None)
    x, its, res, info = solver.solve(A, b, diag, None)
    assert info == 0 and res <= 1e-11
    return np.abs(x - exact[rows]).max()


@pytest.mark.parametrize("kernel", ["spiky", "rational", "wendland_c2"])
def test_manufactured_poisson_converges_at_second_order(kernel):
    """On a regular lattice the MPS Laplacian with lattice n0 and lambda is exact for
    quadratics and symmetric, so its error is O(l0^2): the solution error falls
    about 4x per halving of the spacing."""
    errs = [manufactured_error(h, kernel) for h in (1 / 8, 1 / 16, 1 / 32)]
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert errs[-1] < 0.02, errs
    assert np.all(rates > 1.7) and np.all(rates < 2.5), (errs, rates)


def test_numba_cg_matches_scipy():
    sim, n = lattice_sim(block(2, 20))
    rows = np.nonzero(n >= 0.97 * sim.n0)[0]
    A, diag, _ = system(sim, rows)
    b = np.random.default_rng(1).normal(size=len(rows))
    out = {}
    for backend in ("scipy", "numba"):
        solver = PPESolver(PPEParams(cg_backend=backend, tolerance=1e-10), None)
        out[backend] = solver.solve(A, b, diag, None)
    xs, its_s, res_s, info_s = out["scipy"]
    xn, its_n, res_n, info_n = out["numba"]
    assert info_s == info_n == 0 and res_s <= 1e-10 and res_n <= 1e-10
    assert abs(its_s - its_n) <= 1
    np.testing.assert_allclose(xn, xs, rtol=1e-8, atol=1e-8 * np.abs(xs).max())


# ---------------------------------------------------------------------------
# the solver in a run: contract
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def dam_break(tmp_path_factory):
    """The PPE dam break at 20 particles across to T = 3.1 (t = 0.17 s)."""
    return run({"time.end": 0.17, "output.every": 0.005}, tmp_path_factory.mktemp("ppe"), config=PPE_CFG)


def test_registered_and_not_acoustic(registry):
    assert "ppe" in registry.names("pressure")
    assert registry.get("pressure", "ppe").acoustic is False


def test_dam_break_output_contract(dam_break):
    res, ds = dam_break
    assert res.status == "completed"
    cfg = json.loads(ds.attrs["config"])
    assert cfg["pressure"]["solver"] == "ppe"
    assert cfg["boundaries"]["wall"]["pressure"] == "solver"  # the wall layer is a PPE unknown
    # no acoustic limit: dt from the CFL limit, dt_max (gravity_dt sqrt(l0/g)) or the frame time
    limits = set(ds.dt_limit.values[1:].tolist())
    assert 1 not in limits and limits <= {0, 3, 4}
    assert cfg["time"]["dt_max"] == pytest.approx(0.03 * np.sqrt(A / 20 / 9.81))
    # CG statistics per frame (steps since the previous frame); none at frame 0
    it_mean, it_max = ds.cg_iterations_mean.values, ds.cg_iterations_max.values
    assert np.isnan(it_mean[0]) and np.isnan(ds.cg_residual_max.values[0])
    assert np.all(it_mean[1:] > 5) and np.all(it_max[1:] >= it_mean[1:])
    assert np.all(ds.cg_residual_max.values[1:] <= 1e-7)
    assert not np.all(np.diff(it_max[1:]) >= 0)  # a per-frame maximum, not a running one
    assert np.all(ds.ppe_unknowns.values[1:] > 700) and np.all(ds.ppe_time_s.values[1:] > 0)
    # the CG part of the PPE time (the rest is assembly and the source term)
    assert np.all(ds.ppe_solve_s.values[1:] > 0) and np.all(ds.ppe_solve_s.values[1:] < ds.ppe_time_s.values[1:])
    # the pressure is clipped at zero and vanishes on the free surface
    p = ds.pressure.values[-1][ds.kind.values[-1] == 0]
    assert p.min() == 0.0 and p.max() > 500.0


@pytest.mark.validation
def test_dam_break_front_20_across(dam_break):
    """Front of the connected body against Martin & Moyce over T <= 3 at 20 particles
    across: measured 0.104 at the shipped courant 0.1, where the front is converged in dt
    (0.107 +- 0.003 over courant 0.098-0.102; WC-MPS 0.108 +- 0.005 over 0.196-0.204, 0.113
    at 0.2). At courant 0.2 (dt mostly dt_max) it read 0.124, above this bound."""
    res, ds = dam_break
    assert martin_moyce_rms(ds) <= 0.12


@pytest.mark.validation
def test_dam_break_tanaka_masunaga_source(tmp_path):
    res, ds = run({"time.end": 0.17, "pressure.source": "tanaka_masunaga"}, tmp_path, config=PPE_CFG)
    assert res.status == "completed"
    assert martin_moyce_rms(ds) <= 0.18


@pytest.mark.validation
@pytest.mark.slow
def test_dam_break_40_across_to_T10(tmp_path):
    """40 particles across, past the impact on the far wall (T = 10)."""
    res, ds = run({"scene.spacing": A / 40, "time.end": 0.54, "output.every": 0.01}, tmp_path, config=PPE_CFG)
    assert res.status == "completed"
    assert martin_moyce_rms(ds) <= 0.15


def test_solve_that_does_not_converge_is_a_failure(tmp_path):
    from mpsframe.cli import main
    from mpsframe.simulation import NumericalFailure

    with pytest.raises(NumericalFailure, match="did not converge"):
        run({"time.end": 0.01, "pressure.maxiter": 3}, tmp_path, config=PPE_CFG)
    out = tmp_path / "cli.nc"
    rc = main(["run", str(PPE_CFG), "-q", "--set", "pressure.maxiter=3", "--set", "time.end=0.01", "--out", str(out)])
    assert rc == 3

    with open_output(out) as ds:
        assert ds.attrs["status"].startswith("failed: pressure Poisson equation: CG did not converge")


def test_explicit_extrapolated_wall_pressure_is_a_config_error(tmp_path):
    from mpsframe.cli import main

    rc = main(["run", str(PPE_CFG), "-q", "--set", "boundaries.wall.pressure=extrapolated", "--set", "time.end=0",
               "--out", str(tmp_path / "x.nc")])
    assert rc == 2


def test_amg_preconditioner_same_pressure(tmp_path):
    pytest.importorskip("pyamg")
    runs = {}
    for pc in ("jacobi", "amg"):
        res, ds = run({"time.end": 0.01, "output.every": 0.01, "pressure.preconditioner": pc,
                       "pressure.tolerance": 1e-10}, tmp_path, name=f"{pc}.nc", config=PPE_CFG)
        runs[pc] = ds
    pj, pa = runs["jacobi"].pressure.values[-1], runs["amg"].pressure.values[-1]
    np.testing.assert_allclose(pa, pj, rtol=1e-6, atol=1e-6 * pj.max())
    assert runs["amg"].cg_iterations_mean.values[-1] < runs["jacobi"].cg_iterations_mean.values[-1] / 3


# ---------------------------------------------------------------------------
# resting tank
# ---------------------------------------------------------------------------
HYDRO = {"time.end": 1.0, "output.every": 0.02, "scene.spacing": 0.01}


@pytest.mark.validation
def test_hydrostatic_bed_pressure_and_noise_vs_wc(tmp_path):
    """After 1 s at l0 = 0.01 m: the PPE bed pressure is within 3 % of rho g H and its
    spread along the bed (bed_pressure_std) is below WC-MPS's on the same tank.
    Measured: PPE 1.013 rho g H, std 9 Pa; WC-MPS (configs/hydrostatic.yaml) 0.993 rho g H, std 16 Pa."""
    rgh = 1000 * 9.81 * 0.3
    res, ppe = run(HYDRO, tmp_path, name="ppe.nc", config=HYDRO_CFG)
    assert res.status == "completed"
    assert abs(float(ppe.bed_pressure[-1]) / rgh - 1) <= 0.03
    res, wc = run(HYDRO, tmp_path, name="wc.nc", config=HYDRO_WC_CFG)
    std_ppe, std_wc = float(ppe.bed_pressure_std[-1]), float(wc.bed_pressure_std[-1])
    assert std_ppe < std_wc, (std_ppe, std_wc)
    late = ppe.time.values >= 0.5
    assert np.all(np.abs(ppe.bed_pressure.values[late] / rgh - 1) <= 0.03)


@pytest.mark.validation
def test_hydrostatic_3d_coarse(tmp_path):
    """The same solver in 3D (10 x 10 x 10 fluid particles, 0.3 s): bed within 3 %."""
    res, ds = run({"pressure.solver": "ppe", "scene.dim": 3, "scene.tank_width": 0.1, "scene.tank_length": 0.1,
                   "scene.tank_height": 0.15, "scene.water_depth": 0.1, "scene.spacing": 0.01, "time.end": 0.3,
                   "output.every": 0.05}, tmp_path, config=HYDRO_CFG)
    assert res.status == "completed"
    assert abs(float(ds.bed_pressure[-1]) / (1000 * 9.81 * 0.1) - 1) <= 0.03


@pytest.mark.parametrize("mode", ["reuse", "unclipped", "step"])
def test_frame_step_does_not_spike_the_pressure(tmp_path, mode):
    """Frames every 0.0095 s shorten one step in about every seven. The number-density
    source's pressure depends on dt: solved with the shortened dt (``clipped_step:
    step``) it spikes at every frame and the tank blows up; solved with the last
    unclipped dt it reads about 80 % low at the frames (the residual-compression part of
    the pressure is missing); the default reuses the previous step's pressure and reads
    within about 1 %."""
    from mpsframe.simulation import NumericalFailure

    over = {"time.end": 0.2, "output.every": 0.0095, "scene.spacing": 0.02, "pressure.solver": "ppe",
            "pressure.clipped_step": mode}
    if mode == "step":
        with pytest.raises(NumericalFailure):
            run(over, tmp_path, config=HYDRO_CFG)
        return
    res, ds = run(over, tmp_path, config=HYDRO_CFG)
    t = ds.time.values
    err = np.abs(ds.bed_pressure.values[t > 0.03] / (1000 * 9.81 * 0.3) - 1).max()
    if mode == "reuse":
        assert err < 0.015, err
    else:
        assert err > 0.2, err


# ---------------------------------------------------------------------------
# collision
# ---------------------------------------------------------------------------
def _min_pair_distance(ds):
    from scipy.spatial import cKDTree

    fl = ds.kind.values[0] == 0
    out = []
    for f in range(len(ds.time)):
        p = ds.position.values[f][fl]
        d, _ = cKDTree(p).query(p, k=2)
        out.append(d[:, 1].min())
    return np.array(out)


@pytest.mark.parametrize("collision", [False, True])
def test_collision_keeps_pairs_apart_without_damping(tmp_path, collision):
    """Without any damping (artificial_viscosity 0) the projection lets particle pairs
    close up to about 0.4 l0 during the collapse; Koshizuka's collision keeps them at
    its distance (0.5 l0). With the default artificial viscosity (0.1) no pair comes
    closer than 0.6 l0 and the collision changes nothing (docs/ppe.md)."""
    l0 = A / 20
    res, ds = run({"time.end": 0.2, "output.every": 0.01, "stabilisation.artificial_viscosity": 0.0,
                   "stabilisation.collision.enabled": collision}, tmp_path, config=PPE_CFG)
    dmin = _min_pair_distance(ds).min() / l0
    if collision:
        assert dmin >= 0.47, dmin
    else:
        assert dmin < 0.45, dmin
