"""Self-convergence: observed order, Richardson extrapolation and GCI (mpsframe.study.convergence)."""

import json
import math

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from mpsframe.study.convergence import (curve_convergence, fitted_difference_order, representative_spacing,
                                        self_convergence, three_grid)

ROOT = Path(__file__).resolve().parents[1]


def manufactured(h, f0=2.0, C=0.5, p=1.7):
    return f0 + C * np.asarray(h, float) ** p


@pytest.mark.parametrize("h", [(0.1, 0.05, 0.025), (0.1, 0.07, 0.04), (0.013, 0.05, 0.031)])
@pytest.mark.parametrize("C", [0.5, -3.0])
def test_manufactured_recovers_order_and_limit(h, C):
    g = three_grid(h, manufactured(h, C=C))
    assert g.verdict == "monotonic"
    assert g.order == pytest.approx(1.7, rel=1e-8)
    assert g.extrapolated == pytest.approx(2.0, rel=1e-10)
    hs = sorted(h)
    # exact power law: the fine GCI band is F_s times the true error of the finest result
    assert g.gci_fine_abs == pytest.approx(1.25 * abs(C) * hs[0] ** 1.7, rel=1e-8)
    assert g.gci_medium_abs == pytest.approx(1.25 * abs(C) * hs[1] ** 1.7, rel=1e-8)
    # GCI_medium / (r21^p GCI_fine) = phi_1 / phi_2 for an exact power law (the relative GCIs divide by phi_k)
    assert g.asymptotic_ratio == pytest.approx(g.phi[0] / g.phi[1], rel=1e-8)
    np.testing.assert_allclose(g.distance, C * np.array(hs) ** 1.7, rtol=1e-7)
    assert g.h == tuple(hs)


def test_celik_2008_worked_example():
    """Celik et al. (2008), Table 1, first column: 18000 / 8000 / 4500 cells in 2D,
    phi = 6.063 / 5.972 / 5.863 -> r21 = 1.5, r32 = 1.333, p = 1.53, phi_ext = 6.1685,
    e_a = 1.5 %, e_ext = 1.7 %, GCI_fine = 2.2 % (their rounding)."""
    h = representative_spacing([18000, 8000, 4500], dim=2)
    g = three_grid(h, [6.063, 5.972, 5.863])
    assert g.r21 == pytest.approx(1.5) and g.r32 == pytest.approx(4 / 3)
    assert g.order == pytest.approx(1.53, abs=0.005)
    assert g.extrapolated == pytest.approx(6.1685, abs=0.00005)
    assert g.approx_error == pytest.approx(0.015, abs=0.0005)
    assert g.extrapolated_error == pytest.approx(0.017, abs=0.0005)
    assert g.gci_fine == pytest.approx(0.022, abs=0.0005)


@pytest.mark.parametrize("phi, verdict", [
    ((1.0, 1.1, 0.9), "oscillatory"),            # eps21 = +0.1, eps32 = -0.2
    ((1.0, 1.2, 1.1), "oscillatory_divergent"),  # eps21 = +0.2, eps32 = -0.1
    ((1.0, 1.2, 1.3), "divergent"),              # differences grow with refinement
    ((1.0, 1.1, 1.2), "divergent"),              # constant differences at a constant ratio: p = 0
])
def test_no_order_where_convergence_is_not_monotonic(phi, verdict):
    g = three_grid((0.01, 0.02, 0.04), phi)
    assert g.verdict == verdict
    assert math.isnan(g.order) and math.isnan(g.extrapolated) and math.isnan(g.gci_fine)
    assert np.all(np.isnan(g.distance))
    assert g.note


def test_oscillatory_formal_order_on_request():
    g = three_grid((0.01, 0.02, 0.04), (1.0, 1.1, 0.9), allow_oscillatory=True)
    assert g.verdict == "oscillatory" and "formal" in g.note
    assert g.order == pytest.approx(1.0)   # |eps32 / eps21| = 2 at r = 2
    assert g.extrapolated == pytest.approx(1.0 - 0.1)


def test_converged_and_undefined():
    g = three_grid((1, 2, 4), (3.0, 3.0, 3.0))
    assert g.verdict == "converged" and g.extrapolated == 3.0 and g.gci_fine == 0.0 and math.isnan(g.order)
    assert three_grid((1, 2, 4), (3.0, 3.0, 3.5)).verdict == "undefined"


def test_bad_input():
    with pytest.raises(ValueError, match="3 spacings"):
        three_grid((1, 2), (1, 2))
    with pytest.raises(ValueError, match="different"):
        three_grid((1, 1, 2), (1, 2, 3))


def test_many_resolutions():
    h = np.array([0.08, 0.01, 0.04, 0.02])
    c = self_convergence(h, manufactured(h, p=2.0))
    np.testing.assert_allclose(c.h, [0.01, 0.02, 0.04, 0.08])
    assert len(c.triplets) == 2
    assert all(t.order == pytest.approx(2.0) for t in c.triplets)
    assert c.fitted_order == pytest.approx(2.0)
    np.testing.assert_allclose(c.distance, 0.5 * c.h ** 2, rtol=1e-7)
    assert fitted_difference_order([1, 2], [1, 2]) != fitted_difference_order([1, 2], [1, 2])  # NaN


def test_curve_global_and_pointwise():
    x = np.linspace(0, 3, 301)
    h = np.array([0.01, 0.02, 0.04])
    curves = np.array([np.sin(x) + 40 * hk ** 2 * (1 + x) for hk in h])
    cc = curve_convergence(h, x, curves, window=(0.5, 3.0), points=[1.0, 2.0])
    assert cc.verdict == "monotonic"
    assert cc.order == pytest.approx(2.0)
    inw = (x >= 0.5) & (x <= 3.0)
    np.testing.assert_allclose(cc.extrapolated, np.sin(x), atol=1e-10)
    np.testing.assert_allclose(cc.distance, [np.sqrt(np.mean((40 * hk ** 2 * (1 + x[inw])) ** 2)) for hk in h], rtol=1e-8)
    assert cc.norms[0] == pytest.approx(cc.norms[1] / 4)
    assert [p.order for p in cc.pointwise] == pytest.approx([2.0, 2.0])
    assert cc.pointwise[1].extrapolated == pytest.approx(np.sin(2.0), abs=1e-4)  # linear interpolation of sin
    assert cc.gci_fine_abs == pytest.approx(1.25 * cc.distance[0])


def test_curve_oscillatory_and_divergent():
    x = np.linspace(0, 1, 11)
    h = [0.01, 0.02, 0.04]
    osc = curve_convergence(h, x, [x, x + 0.1, x - 0.1])
    assert osc.verdict == "oscillatory" and math.isnan(osc.order) and np.all(np.isnan(osc.extrapolated))
    div = curve_convergence(h, x, [x, x + 0.2, x + 0.3])
    assert div.verdict == "divergent" and math.isnan(div.order)


# ---------------------------------------------------------------------------
# the study's refinement section
# ---------------------------------------------------------------------------
def _refined_ds():
    import xarray as xr

    h = np.array([0.01, 0.005, 0.0025, 0.01, 0.005, 0.0025])
    solver = np.repeat(["eos", "ppe"], 3)
    # eos converges to 0.08 like h^1, ppe oscillates
    val = np.where(solver == "eos", 0.08 + 2 * h, np.array([0, 0, 0, 0.1, 0.12, 0.11]))
    ds = xr.Dataset({"front_bias": ("case", val, {"metric": "front_error", "units": "1"}),
                     "front_rms": ("case", 0.1 + 3 * h ** 2, {"metric": "front_error", "units": "1"}),
                     "time_to_failure": ("case", np.ones(6), {"metric": "time_to_failure", "units": "s"}),
                     "wall_time_s": ("case", 1e-4 / h ** 2, {"units": "s"}),
                     "status": ("case", np.array(["completed"] * 6, dtype=object))},
                    coords={"scene.spacing": ("case", h), "pressure.solver": ("case", solver)})
    ds.attrs.update(study="synthetic", axes=json.dumps(["pressure.solver", "scene.spacing"]))
    return ds, h


def test_add_convergence_scalars_and_curves(tmp_path):
    import xarray as xr

    from mpsframe.study.refinement import RefinementSpec, add_convergence
    from mpsframe.study.results import write_dataset

    ds, h = _refined_ds()
    spec = RefinementSpec(curves={"front": {"grid": (0.0, 3.0, 0.1), "dam_break_units": True, "window": (0.5, 3.0),
                                            "points": "martin_moyce"}})
    T = np.arange(31) * 0.1
    curves = np.array([T + 5 * hk ** 2 * T for hk in h])
    out = add_convergence(ds, spec, curves={"front": curves})
    eos = np.flatnonzero(out["pressure.solver"].values == "eos")
    ppe = np.flatnonzero(out["pressure.solver"].values == "ppe")
    assert out["front_bias_observed_order"].values[eos] == pytest.approx([1.0] * 3)
    assert out["front_bias_extrapolated"].values[eos] == pytest.approx([0.08] * 3)
    np.testing.assert_allclose(out["front_bias_distance"].values[eos], 2 * h[eos], rtol=1e-8)
    assert set(out["front_bias_convergence"].values[ppe]) == {"oscillatory"}
    assert np.all(np.isnan(out["front_bias_observed_order"].values[ppe]))
    assert out["front_rms_observed_order"].values[eos] == pytest.approx([2.0] * 3)
    assert "time_to_failure_observed_order" not in out  # an outcome, not a discretised quantity
    assert out["front_observed_order"].values == pytest.approx([2.0] * 6)
    np.testing.assert_allclose(out["front_extrapolated"].values[0], T, atol=1e-12)
    assert out["front_point"].size == out["front_reference"].size > 5
    assert out["front_point_order"].values[0][out["front_point"].values > 0.3] == pytest.approx(2.0)
    assert out["front_bias_gci_fine"].attrs["units"] == "1" and out["front_grid"].attrs["units"] == "1"
    write_dataset(out, tmp_path / "r.nc")
    back = xr.load_dataset(tmp_path / "r.nc")
    assert back["front_bias_convergence"].values[0] == "monotonic"
    assert json.loads(back.attrs["refinement"])["curves"]["front"]["points"] == "martin_moyce"


def test_refinement_charts(tmp_path):
    from mpsframe.cli import main
    from mpsframe.study.plots import accuracy_cost, curve_convergence, save
    from mpsframe.study.refinement import RefinementSpec, add_convergence

    ds, h = _refined_ds()
    spec = RefinementSpec(curves={"front": {"grid": (0.0, 3.0, 0.1), "dam_break_units": True, "points": "martin_moyce"}})
    T = np.arange(31) * 0.1
    out = add_convergence(ds, spec, curves={"front": np.array([T + 5 * hk ** 2 for hk in h])})
    paths = save(curve_convergence(out, "front"), tmp_path / "curve")
    assert all(p.stat().st_size > 1000 for p in paths)
    save(accuracy_cost(out, "front_rms"), tmp_path / "acc")
    fig = accuracy_cost(out, "front_rms", distance="front_distance")
    bars = [l for l in fig.axes[0].lines if len(l.get_xdata()) == 2]
    assert len(bars) == 6  # one +- distance bar per case
    save(fig, tmp_path / "acc_d")
    out.to_netcdf(tmp_path / "syn.nc")
    assert main(["study-plot", str(tmp_path / "syn.nc"), "--error", "front_bias", "--out-dir", str(tmp_path / "c")]) == 0
    assert {p.name for p in (tmp_path / "c").glob("*.png")} == {
        "syn_accuracy_cost_front_bias.png", "syn_convergence_front_bias.png", "syn_convergence_front.png"}


def test_refinement_section_is_validated(tmp_path):
    from mpsframe.config import ConfigError
    from mpsframe.study.spec import load_study

    base = {"axes": {"scene.spacing": [0.005715, 0.0028575]}, "results": str(tmp_path / "r.nc")}
    with pytest.raises(ConfigError, match="keep_outputs"):
        load_study(dict(base, keep_outputs=False, refinement={"curves": {"front": {"grid": [0, 3, 0.1]}}}))
    with pytest.raises(ConfigError, match="study.refinement.axes"):
        load_study(dict(base, refinement={"axes": "scene.spacing"}))
    st = load_study(dict(base, refinement={"axis": "scene.spacing"}))
    assert st.spec.refinement.axis == "scene.spacing"


def test_study_with_refinement_end_to_end(tmp_path):
    """A tiny dam-break study at three spacings: the refinement results are in the results file and the charts are made."""
    import yaml

    from mpsframe.cli import main

    a = 0.05715
    study = {"name": "tiny_refine", "base": str(ROOT / "configs" / "dam_break_wc.yaml"),
             "set": {"time.end": 0.03, "output.every": 0.005, "output.variables": ["position", "kind"]},
             "axes": {"scene.spacing": [a / 6, a / 8, a / 10]},
             "metrics": [{"name": "front_error", "t_max": 0.5}],
             "keep_outputs": True,
             "refinement": {"metrics": ["front_bias"],
                            "curves": {"front": {"dam_break_units": True, "grid": [0, 0.5, 0.05], "points": [0.25]}}},
             "plots": {"curve": {"kind": "curve_convergence", "curve": "front"},
                       "bias": {"kind": "convergence", "error": "front_bias", "reference": 0.0}}}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(study))
    assert main(["study", str(path), "--out", str(tmp_path / "s.nc"), "--workers", "1", "-q",
                 "--plot-dir", str(tmp_path / "charts")]) == 0
    ds = xr.load_dataset(tmp_path / "s.nc")
    assert ds["front"].shape == (3, 11) and np.isfinite(ds["front"].values[:, :5]).all()
    assert ds["front_bias_convergence"].values[0] in ("monotonic", "oscillatory", "oscillatory_divergent", "divergent")
    assert ds["front_bias_distance"].attrs["units"] == "1" and ds["front_point"].values.tolist() == [0.25]
    assert {p.name for p in (tmp_path / "charts").glob("*.png")} == {"tiny_refine_curve.png", "tiny_refine_bias.png"}


def test_refinement_curve_reads_a_sensor_series_by_its_own_time(tmp_path):
    """A curve of a sensor's time series: its own time dimension and one point chosen with select."""
    import json

    import xarray as xr

    from mpsframe.study.refinement import CurveSpec, read_curve

    ts = np.linspace(0.0, 1.0, 101)
    p = np.stack([100 * ts, 200 * ts], axis=1)
    ds = xr.Dataset({"wall_pressure": (("wall_pressure_time", "wall_pressure_point"), p, {"units": "Pa"}),
                     "front_position": (("time",), np.array([0.0, 1.0]))},
                    coords={"time": [0.0, 1.0], "wall_pressure_time": ts, "wall_pressure_point": ["1", "3"]})
    ds.attrs["config"] = json.dumps({"scene": {}, "fluid": {"gravity": 9.81}})
    path = tmp_path / "run.nc"
    ds.to_netcdf(path)
    cs = CurveSpec(variable="wall_pressure", select={"wall_pressure_point": "3"}, grid=(0.0, 1.0, 0.25))
    y, units = read_curve(path, cs)
    assert units == "Pa"
    np.testing.assert_allclose(y, [0.0, 50.0, 100.0, 150.0, 200.0])
    with pytest.raises(KeyError, match="select"):
        read_curve(path, CurveSpec(variable="wall_pressure", grid=(0.0, 1.0, 0.25)))
    with pytest.raises(KeyError, match="not dimensions"):
        read_curve(path, CurveSpec(variable="wall_pressure", select={"sensor": "1"}, grid=(0.0, 1.0, 0.25)))


def test_curve_without_points_writes_no_pointwise_variables(tmp_path):
    """A curve with no pointwise results (a sensor series, say) adds no empty variables, and the file writes."""
    import xarray as xr

    from mpsframe.study.refinement import RefinementSpec, add_convergence
    from mpsframe.study.results import write_dataset

    ds, h = _refined_ds()
    spec = RefinementSpec(curves={"force": {"variable": "obstacle_force", "grid": (0.0, 1.0, 0.1)}})
    t = np.arange(11) * 0.1
    out = add_convergence(ds, spec, curves={"force": np.array([t + hk * t for hk in h])})
    assert "force_point_convergence" not in out and "force_point" not in out.coords
    write_dataset(out, tmp_path / "r.nc")
    assert xr.load_dataset(tmp_path / "r.nc")["force_convergence"].values[0] == "monotonic"
