"""PPE linear solvers: every preconditioner against Jacobi CG on a dam break, the reused AMG
hierarchy's rebuild rule, the fixed-size system, and the solvers' config errors."""

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from mpsframe.pressure.amg_reuse import AMGReuseCG
from tests._fixed_size import fixed_size_system
from mpsframe.pressure.cg import ScipyCG
from tests.conftest import run

ROOT = Path(__file__).resolve().parents[1]
PPE_CFG = ROOT / "configs" / "dam_break_ppe.yaml"


def laplacian(n, shift=0.0):
    """SPD 2-D 5-point Laplacian on an n x n grid with Dirichlet edges (+ shift on the diagonal)."""
    one = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
    A = (sp.kron(sp.identity(n), one) + sp.kron(one, sp.identity(n)) + shift * sp.identity(n * n)).tocsr()
    return A


def test_fixed_size_system_keeps_the_solution_and_symmetry():
    A = laplacian(6)
    m = A.shape[0]
    pos = np.sort(np.random.default_rng(1).choice(m + 10, m, replace=False))
    b = np.random.default_rng(2).standard_normal(m)
    Af, df, bf, x0f = fixed_size_system(A, A.diagonal(), b, None, pos, m + 10)
    assert Af.shape == (m + 10, m + 10) and x0f is None
    assert abs(Af - Af.T).max() == 0.0
    np.testing.assert_array_equal(Af[pos][:, pos].toarray(), A.toarray())
    np.testing.assert_array_equal(df, Af.diagonal())
    x = sp.linalg.spsolve(Af.tocsc(), bf)
    np.testing.assert_allclose(x[pos], sp.linalg.spsolve(A.tocsc(), b), rtol=1e-12)
    other = np.setdiff1d(np.arange(m + 10), pos)
    assert np.all(x[other] == 0.0)


def test_reuse_rebuilds_on_new_rows_and_on_rising_count():
    pytest.importorskip("pyamg")
    n = 20
    A = laplacian(n, 1e-3)
    b = np.ones(n * n)
    key = np.arange(n * n)
    s = AMGReuseCG(1e-8, 500, rebuild_ratio=1.5)
    _, its0, res, info = s.solve(A, b, A.diagonal(), None, key)
    assert info == 0 and res <= 1e-8 and s.builds == 1
    # a slightly changed matrix, same rows: the hierarchy is kept, same tolerance reached
    A2 = laplacian(n, 2e-3)
    _, its1, res, info = s.solve(A2, b, A2.diagonal(), None, key)
    assert info == 0 and res <= 1e-8 and s.builds == 1 and its1 <= 1.5 * its0
    # other rows (same size): rebuilt
    _, _, res, info = s.solve(A2, b, A2.diagonal(), None, key[::-1].copy())
    assert info == 0 and s.builds == 2
    # a matrix the old hierarchy fits badly (a strong anisotropic term): the count rises past
    # 1.5x that after the build, so the next solve rebuilds
    one_d = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
    Bad = (A2 + 200.0 * sp.kron(sp.identity(n), one_d)).tocsr()
    _, its_bad, _, info = s.solve(Bad, b, Bad.diagonal(), None, key[::-1].copy())
    assert info == 0 and s.builds == 2 and its_bad > 1.5 * s._base
    _, its_new, _, info = s.solve(Bad, b, Bad.diagonal(), None, key[::-1].copy())
    assert info == 0 and s.builds == 3 and its_new < its_bad
    assert s.setup_s > 0.0


def test_reuse_same_answer_as_jacobi_on_a_matrix_it_was_not_built_for():
    pytest.importorskip("pyamg")
    n = 16
    A, A2 = laplacian(n, 1e-2), laplacian(n, 5e-2)
    b = np.linspace(0.0, 1.0, n * n)
    key = np.arange(n * n)
    s = AMGReuseCG(1e-10, 1000)
    s.solve(A, b, A.diagonal(), None, key)
    x, _, res, _ = s.solve(A2, b, A2.diagonal(), None, key)
    xj, _, resj, _ = ScipyCG(1e-10, 2000).solve(A2, b, A2.diagonal(), None, key)
    assert s.builds == 1 and res <= 1e-10 and resj <= 1e-10
    np.testing.assert_allclose(x, xj, rtol=1e-7, atol=1e-9 * np.abs(xj).max())


def test_threaded_pcg_same_as_serial():
    """pcg_threaded is pcg's source with every row loop a prange: same iterations, same x
    to round-off (the dot products' sums are split between threads)."""
    import numba

    from mpsframe.pressure.cg import pcg, pcg_threaded

    A = laplacian(40, 1e-3)
    b = np.random.default_rng(3).standard_normal(A.shape[0])
    x1, x2 = np.zeros_like(b), np.zeros_like(b)
    its1, ok1 = pcg(A.indptr, A.indices, A.data, 1.0 / A.diagonal(), b, x1, 1e-10, 2000)
    threads = numba.get_num_threads()
    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
    try:
        its2, ok2 = pcg_threaded(A.indptr, A.indices, A.data, 1.0 / A.diagonal(), b, x2, 1e-10, 2000)
    finally:
        numba.set_num_threads(threads)
    assert ok1 and ok2 and abs(its1 - its2) <= 1
    assert np.linalg.norm(b - A @ x2) <= 1e-10 * np.linalg.norm(b)
    np.testing.assert_allclose(x2, x1, rtol=1e-8, atol=1e-12 * np.abs(x1).max())


@pytest.fixture(scope="module")
def jacobi_dam_break(tmp_path_factory):
    res, ds = run({"time.end": 0.02, "output.every": 0.01, "pressure.preconditioner": "jacobi",
                   "pressure.tolerance": 1e-10}, tmp_path_factory.mktemp("jacobi"), name="jacobi.nc", config=PPE_CFG)
    assert res.status == "completed"
    return ds


@pytest.mark.parametrize("pc, reused", [("ic", False), ("ic_reuse", True), ("amg_reuse", True)])
def test_preconditioned_pressure_equals_jacobi_dam_break(tmp_path, jacobi_dam_break, pc, reused):
    """The same pressure as Jacobi CG to the tolerance, in a third of its iterations or fewer;
    a reusing preconditioner is built at least once and fewer times than there are solves."""
    if pc.startswith("amg"):
        pytest.importorskip("pyamg")
    res, r = run({"time.end": 0.02, "output.every": 0.01, "pressure.preconditioner": pc,
                  "pressure.tolerance": 1e-10}, tmp_path, name=f"{pc}.nc", config=PPE_CFG)
    assert res.status == "completed" and r.attrs.get("status") == "completed"
    pj, pp = jacobi_dam_break.pressure.values[-1], r.pressure.values[-1]
    np.testing.assert_allclose(pp, pj, rtol=1e-6, atol=1e-6 * pj.max())
    assert np.nanmax(r.cg_residual_max.values) <= 1e-10
    assert r.cg_iterations_mean.values[-1] < jacobi_dam_break.cg_iterations_mean.values[-1] / 3
    builds = int(r.ppe_preconditioner_builds.values[1:].sum())
    assert builds >= 1 and float(np.nansum(r.ppe_setup_s.values)) > 0.0
    solves = int(r.step.values[-1]) - int(r.step.values[0])
    # ic factors at every solve (a step whose right-hand side is zero has none); a reuse, a few times
    assert builds <= solves / 4 if reused else builds >= 0.9 * solves
    assert int(jacobi_dam_break.ppe_preconditioner_builds.values.sum()) == 0


@pytest.mark.parametrize("over, word", [
    (["pressure.preconditioner=amg_reuse", "pressure.cg_backend=numba"], "cg_backend"),
    (["pressure.amg_rebuild_ratio=0.9"], "amg_rebuild_ratio"),
    (["pressure.preconditioner=ilu"], "preconditioner"),
    (["pressure.preconditioner=ic", "pressure.ic_omega=1.5"], "ic_omega"),
])
def test_solver_config_errors_exit_2_one_line(tmp_path, capsys, over, word):
    from mpsframe.cli import main

    args = ["run", str(PPE_CFG), "-q", "--set", "time.end=0", "--out", str(tmp_path / "x.nc")]
    for o in over:
        args += ["--set", o]
    rc = main(args)
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and word in err[0]
