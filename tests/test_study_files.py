"""The shipped study files and the study-file features they use: ``registered`` axes,
several sweeps in one file, per-sweep metrics, chart selection. Cheap: nothing runs."""

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from mpsframe.config import ConfigError
from mpsframe.study.spec import load_study
from mpsframe.io.reader import load_output

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "configs" / "studies"
A = 0.05715


def _sweep(study, name):
    return [c for c in study.cases if c.sweep == name]


def test_the_shipped_studies_are_there():
    assert sorted(p.name for p in STUDIES.glob("*.yaml")) == ["kernels.yaml", "obstacle_convergence.yaml", "ppe_tolerance.yaml",
                                                              "self_convergence.yaml", "stability.yaml", "tank_convergence.yaml",
                                                              "wc_vs_ppe.yaml"]
    assert not list((ROOT / "configs").glob("study_*.yaml")), "the old study files were replaced by configs/studies/"


def test_wc_vs_ppe_both_solvers_x_3_spacings_x_2_kernels():
    st = load_study(STUDIES / "wc_vs_ppe.yaml")
    assert len(st.cases) == 12 and st.sweep_names == ["eos", "ppe"]
    for solver in ("eos", "ppe"):
        cases = _sweep(st, solver)
        assert len(cases) == 6
        assert {c.raw["pressure"]["solver"] for c in cases} == {solver}
        assert {c.values["kernel.name"] for c in cases} == {"spiky", "rational"}
        assert sorted({c.values["scene.spacing"] for c in cases}) == pytest.approx([A / 20, A / 14, A / 10])
        assert all(c.raw["time"]["end"] == 0.17 for c in cases)
    # each solver keeps its shipped settings
    assert all("gamma" in c.raw["pressure"]["eos"] for c in _sweep(st, "eos"))
    assert all(c.raw["pressure"]["ppe"]["relaxation"] == 0.5 for c in _sweep(st, "ppe"))
    assert {n for n, _ in st.metrics} >= {"front_error", "time_to_failure"}


def test_kernels_runs_every_registered_kernel_on_both_scenes(registry):
    kernels = registry.names("kernel")
    st = load_study(STUDIES / "kernels.yaml")
    assert st.sweep_names == ["dam_break", "tank"]
    assert len(st.cases) == 4 * len(kernels)
    for sweep, scene, metric in (("dam_break", "dam_break", "front_error"), ("tank", "hydrostatic", "bed_pressure")):
        cases = _sweep(st, sweep)
        assert sorted({c.values["kernel.name"] for c in cases}) == kernels
        assert len(cases) == 2 * len(kernels)
        assert {c.raw["scene"]["name"] for c in cases} == {scene}
        assert metric in [n for n, _ in st.case_metrics(cases[0])]
    if "wendland_c2" in kernels:  # the example third-party plugin, when installed
        assert any(c.values["kernel.name"] == "wendland_c2" for c in st.cases)
    outs = {v for m in st.metric_instances() for v in m.outputs}
    assert {"front_rms", "bed_pressure_error", "bed_pressure_noise"} <= outs


def test_stability_wc_courant_x_sound_speed_and_ppe_courant_x_spacing():
    st = load_study(STUDIES / "stability.yaml")
    assert st.sweep_names == ["wc", "ppe", "ppe_uncapped"]
    assert st.sweep_axes() == {"wc": ["time.courant", "pressure.sound_speed_factor"],
                               "ppe": ["time.courant", "scene.spacing"], "ppe_uncapped": ["time.courant", "scene.spacing"]}
    wc, ppe, unc = (_sweep(st, n) for n in st.sweep_names)
    assert len(wc) == 28 and len(ppe) == 15 and len(unc) == 15 and len(st.cases) == 58
    assert {c.raw["pressure"]["solver"] for c in wc} == {"eos"} and {c.raw["scene"]["spacing"] for c in wc} == {0.005715}
    assert {c.raw["pressure"]["solver"] for c in ppe + unc} == {"ppe"}
    # the flat key pressure.gravity_dt of the study sets the base's pressure.ppe.gravity_dt
    assert {c.raw["pressure"]["ppe"]["gravity_dt"] for c in ppe} == {0.03}
    assert {c.raw["pressure"]["ppe"]["gravity_dt"] for c in unc} == {1.0}
    assert min(c.values["pressure.sound_speed_factor"] for c in wc) < 1.0  # down to below the flow speed


def test_self_convergence_studies_refine_by_two():
    st = load_study(STUDIES / "self_convergence.yaml")
    assert st.sweep_names == ["wc", "ppe"] and st.spec.keep_outputs
    for solver, name in (("eos", "wc"), ("ppe", "ppe")):
        cases = _sweep(st, name)
        assert {c.raw["pressure"]["solver"] for c in cases} == {solver}
        assert sorted(c.values["scene.spacing"] for c in cases) == pytest.approx([A / 80, A / 40, A / 20])
    ref = st.spec.refinement
    assert ref.axis == "scene.spacing" and set(ref.curves) == {"front", "front_thick"}
    assert ref.curves["front_thick"].min_thickness == 0.006 and ref.curves["front"].points == "martin_moyce"
    tank = load_study(STUDIES / "tank_convergence.yaml")
    h = sorted(c.values["scene.spacing"] for c in tank.cases)
    assert h == [0.005, 0.01, 0.02] and tank.spec.refinement.metrics[0] == "bed_pressure_ratio"


def test_ppe_tolerance_sweeps_the_tolerance_over_the_dam_break_and_the_tank():
    st = load_study(STUDIES / "ppe_tolerance.yaml")
    assert st.sweep_names == ["dam_break", "tank"] and len(st.cases) == 12
    for sweep in ("dam_break", "tank"):
        cases = _sweep(st, sweep)
        assert sorted(c.values["pressure.tolerance"] for c in cases) == [1e-10, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4]
        assert {c.raw["pressure"]["solver"] for c in cases} == {"ppe"}
        assert all(any(p["name"] == "number_density_error" for p in c.raw["probes"]) for c in cases)


@pytest.mark.parametrize("name", ["wc_vs_ppe", "kernels", "stability", "self_convergence", "tank_convergence",
                                  "ppe_tolerance"])
def test_cli_lists_the_shipped_studies(name, capsys):
    from mpsframe.cli import main

    assert main(["study", str(STUDIES / f"{name}.yaml"), "--list"]) == 0
    assert len(capsys.readouterr().out.strip().splitlines()) == len(load_study(STUDIES / f"{name}.yaml").cases)


# ---------------------------------------------------------------------------
# `registered` axes
# ---------------------------------------------------------------------------
def test_registered_axis_includes_a_kernel_registered_at_run_time(tmp_path):
    from mpsframe import builtin_plugin
    from mpsframe.kernels import Kernel
    from mpsframe.kernels.builtin import spiky
    from mpsframe.plugins import Registry

    reg = Registry()
    reg.register_plugin(builtin_plugin, "mpsframe")
    before = load_study({"axes": {"kernel.name": "registered"}, "results": str(tmp_path / "r.nc")}, registry=reg)
    reg.add("kernel", Kernel("my_test_kernel", spiky))
    after = load_study({"axes": {"kernel.name": "registered"}, "results": str(tmp_path / "r.nc")}, registry=reg)
    names = [c.values["kernel.name"] for c in after.cases]
    assert names == sorted(reg.names("kernel")) and "my_test_kernel" in names
    assert len(after.cases) == len(before.cases) + 1


@pytest.mark.parametrize("axes, match", [
    ({"scene.spacing": "registered"}, r"study\.axes\.scene\.spacing: given \"registered\"; 'registered' is only for a component selector \(scene\.name, kernel\.name"),
    ({"kernel.name": "all"}, r"study\.axes\.kernel\.name: given \"all\"; expected a list of values or 'registered'"),
])
def test_bad_registered_axis_is_one_line(axes, match):
    with pytest.raises(ConfigError, match=match):
        load_study({"axes": axes})


# ---------------------------------------------------------------------------
# sweeps
# ---------------------------------------------------------------------------
def _two_sweeps(tmp_path, **extra):
    spec = {"name": "two", "base": str(ROOT / "configs" / "dam_break_wc.yaml"), "set": {"time.end": 0.01},
            "sweeps": [{"name": "a", "axes": {"kernel.name": ["spiky", "quadratic"]}},
                       {"name": "b", "base": str(ROOT / "configs" / "hydrostatic.yaml"), "set": {"time.end": 0.02},
                        "axes": {"scene.spacing": [0.02]}, "metrics": ["time_to_failure"]}],
            "metrics": ["conservation", "time_to_failure"], "results": str(tmp_path / "two.nc")}
    spec.update(extra)
    return load_study(spec)


def test_sweeps_have_their_own_base_set_axes_and_metrics(tmp_path):
    st = _two_sweeps(tmp_path)
    assert [c.sweep for c in st.cases] == ["a", "a", "b"]
    assert [c.index for c in st.cases] == [0, 1, 2]
    a0, a1, b = st.cases
    assert a0.raw["scene"]["name"] == "dam_break" and a0.raw["time"]["end"] == 0.01
    assert b.raw["scene"]["name"] == "hydrostatic" and b.raw["time"]["end"] == 0.02  # sweep set after study set
    assert st.case_metrics(a0) == [("conservation", {}), ("time_to_failure", {})]
    assert st.case_metrics(b) == [("time_to_failure", {})]
    assert b.label == "b: scene.spacing=0.02" and st.sweep_axes() == {"a": ["kernel.name"], "b": ["scene.spacing"]}
    assert st.sweep_bases["b"].endswith("hydrostatic.yaml")


@pytest.mark.parametrize("extra, match", [
    ({"axes": {"kernel.name": ["spiky"]}}, r"study\.axes: given with sweeps; with `sweeps`, give axes inside each sweep"),
    ({"sweeps": [{"name": "x"}, {"name": "x"}]}, r"study\.sweeps: given the name\(s\) \"x\" more than once"),
    ({"sweeps": [{"axes": {}}]}, r"study\.sweeps\.0\.name"),
    ({"sweeps": [{"name": "x", "axis": {}}]}, r"study\.sweeps\.0\.axis: unknown key"),
    ({"sweeps": [{"name": "x", "metrics": ["nope"]}]}, r"study\.sweeps\.0\.metrics\.0: given \"nope\"; registered metrics"),
    ({"sweeps": [{"name": "x", "axes": {"kernel.name": []}}]}, r"study\.sweeps\.0\.axes\.kernel\.name: given \[\]"),
    ({"plots": {"stability": {"select": "a"}}}, r"study\.plots\.stability\.select: given \"a\"; expected a mapping"),
])
def test_bad_sweeps_are_one_line(extra, match, tmp_path):
    with pytest.raises(ConfigError, match=match):
        _two_sweeps(tmp_path, **extra)


def test_results_of_a_sweep_study_have_a_sweep_coordinate(tmp_path):
    from mpsframe.study.results import build_dataset, gridded, load_records, write_dataset

    st = _two_sweeps(tmp_path)
    nan = float("nan")
    records = {}
    for i, c in enumerate(st.cases):
        res = {"status": "completed", "reason": "", "wall_time_s": 1.0 + i, "end_time": 0.01, "failure_time": nan}
        m = {"time_to_failure": 0.01}
        if c.sweep == "a":
            m.update(mass_drift=0.0, number_density_drift=0.001 * i, number_density_max=1.0)
        records[c.case_id] = {"case_id": c.case_id, "result": res, "metrics": m, "descriptors": {}}
    ds = build_dataset(st, records)
    assert list(ds["sweep"].values) == ["a", "a", "b"] and ds["sweep"].attrs["role"] == "sweep"
    assert json.loads(ds.attrs["sweeps"]) == {
        "a": {"axes": ["kernel.name"], "base": str(ROOT / "configs" / "dam_break_wc.yaml")},
        "b": {"axes": ["scene.spacing"], "base": str(ROOT / "configs" / "hydrostatic.yaml")}}
    assert np.isnan(ds["mass_drift"].values[2])  # not a metric of sweep b
    write_dataset(ds, st.results_path)
    back = load_output(st.results_path)
    g = gridded(back, ["number_density_drift"], sweep="a")
    assert dict(g.sizes) == {"kernel.name": 2}
    assert float(g.number_density_drift.sel({"kernel.name": "quadratic"})) == pytest.approx(0.001)
    with pytest.raises(ValueError, match="sweeps: a, b"):
        gridded(back)
    assert set(load_records(st.results_path)) == {c.case_id for c in st.cases}


def test_select_and_plot_study_per_sweep(tmp_path):
    from mpsframe.study.plots import plot_study, select

    ds = xr.Dataset({"status": ("case", np.array(["completed", "failed", "completed", "completed"], dtype=object)),
                     "end_time": ("case", [0.1, 0.05, 0.1, 0.1]), "failure_time": ("case", [np.nan, 0.05, np.nan, np.nan])},
                    coords={"sweep": ("case", np.array(["wc", "wc", "ppe", "ppe"], dtype=object)),
                            "time.courant": ("case", [0.1, 0.2, 0.1, 0.2]), "scene.spacing": ("case", [0.01, 0.01, 0.01, 0.005])})
    ds.attrs["study"] = "s"
    assert list(select(ds, {"sweep": "ppe"})["scene.spacing"].values) == [0.01, 0.005]
    assert select(ds, {"sweep": "wc", "time.courant": 0.2}).sizes["case"] == 1
    with pytest.raises(ValueError, match="values present: ppe, wc"):
        select(ds, {"sweep": "nope"})
    with pytest.raises(KeyError, match="no variable or coordinate 'nope'"):
        select(ds, {"nope": 1})
    made = plot_study(ds, {"wc": {"kind": "stability", "x": "time.courant", "y": "scene.spacing", "select": {"sweep": "wc"}}},
                      tmp_path, prefix="s")
    assert sorted(p.name for p in made) == ["s_wc.png", "s_wc.svg"]
    assert "sweep=wc" in (tmp_path / "s_wc.svg").read_text()  # the title names the selection


def test_study_plot_select(tmp_path, capsys):
    from mpsframe.cli import main

    ds = xr.Dataset({"status": ("case", np.array(["completed", "failed", "completed"], dtype=object)),
                     "end_time": ("case", [0.1, 0.05, 0.1]), "failure_time": ("case", [np.nan, 0.05, np.nan])},
                    coords={"sweep": ("case", np.array(["wc", "wc", "ppe"], dtype=object)),
                            "time.courant": ("case", [0.1, 0.2, 0.1]), "scene.spacing": ("case", [0.01, 0.01, 0.005])})
    ds.attrs.update(study="s", axes=json.dumps(["time.courant", "scene.spacing"]),
                    sweeps=json.dumps({"wc": {"axes": ["time.courant"]}, "ppe": {"axes": ["scene.spacing"]}}))
    path = tmp_path / "s.nc"
    ds.to_netcdf(path)
    out = tmp_path / "charts"
    assert main(["study-plot", str(path), "--select", "sweep=wc", "--stability", "time.courant", "scene.spacing",
                 "--out-dir", str(out), "--format", "png"]) == 0
    assert (out / "s_stability.png").exists()
    assert main(["study-plot", str(path), "--select", "sweep=nope", "--out-dir", str(out)]) == 2
    assert "no case matches; values present: ppe, wc" in capsys.readouterr().err
    assert main(["study-plot", str(path), "--select", "sweep", "--out-dir", str(out)]) == 2
    assert "expected COORDINATE=VALUE" in capsys.readouterr().err


def test_obstacle_convergence_refines_the_force_and_face_pressure_series():
    st = load_study(STUDIES / "obstacle_convergence.yaml")
    assert sorted(c.values["scene.spacing"] for c in st.cases) == pytest.approx([A / 80, A / 40, A / 20])
    assert {c.raw["scene"]["name"] for c in st.cases} == {"geometry"}
    ref = st.spec.refinement
    assert ref.curves["obstacle_force_x"].variable == "obstacle_force"
    assert ref.curves["obstacle_force_x"].select == {"dim": "x"}
    assert ref.curves["face_pressure_low"].select == {"face_pressure_point": "0.1a"}
    labels = {p["label"] for p in st.cases[0].raw["probes"] if "label" in p}
    assert labels == {"obstacle", "face_pressure"}
