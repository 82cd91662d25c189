"""Impact-pressure analysis (mpsframe.analysis.impact): series functions on synthetic series whose
answers are known by hand, the experiments' own figures, the tables and the report command."""

import json
import math

import numpy as np
import pytest

from mpsframe.analysis import impact
from mpsframe.analysis.reference import (LOBOVSKY_H300, SPHERIC_TEST2, lobovsky_pressure,
                                         spheric_test2_experiment)


# ---------------------------------------------------------------------------
# Synthetic series
# ---------------------------------------------------------------------------
def test_impact_time_of_a_ramp_interpolates():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    p = np.array([0.0, 0.0, 4.0, 8.0])
    assert impact.impact_time(t, p, 1.0) == pytest.approx(1.25)
    assert impact.impact_time(t, p, 0.0) == pytest.approx(1.0)  # strictly above
    assert math.isnan(impact.impact_time(t, p, 8.0))
    assert impact.impact_time(t, p, -1.0) == 0.0  # starts above


def test_impact_time_orders_unsorted_and_skips_nan():
    t = np.array([3.0, 0.0, 2.0, 1.0, 1.5])
    p = np.array([8.0, 0.0, 4.0, 0.0, np.nan])
    assert impact.impact_time(t, p, 2.0) == pytest.approx(1.5)


def test_duplicate_times_keep_their_order():
    # a digitised vertical rise at t = 1: 0.2 then 0.9 then 0.5, as drawn
    t = np.array([0.0, 1.0, 1.0, 1.0, 2.0])
    p = np.array([0.0, 0.2, 0.9, 0.5, 0.5])
    assert impact.impact_time(t, p, 0.1) == pytest.approx(0.5)
    assert impact.impact_time(t, p, 0.6) == 1.0  # within the vertical stroke
    assert impact.first_peak(t, p, 0.0, 1.5) == (0.9, 1.0)
    # the stroke encloses no area: (0 + 0.2)/2 over [0, 1], then 0.5 over [1, 2]
    assert impact.time_mean(t, p, 0.0, 2.0) == pytest.approx((0.1 + 0.5) / 2)
    assert impact.value_at(*impact.ordered(t, p), np.array([1.0]))[0] == 0.5  # the last point at t = 1


def test_first_peak_of_a_triangle():
    t = np.linspace(0.0, 4.0, 401)
    p = np.maximum(0.0, 1.0 - np.abs(t - 2.0))  # peak 1 at t = 2
    p[t > 3.5] = 5.0  # outside the window
    assert impact.first_peak(t, p, 1.0, 2.0) == pytest.approx((1.0, 2.0))
    assert impact.first_peak(t, p, 1.0, 3.0)[0] == 5.0
    assert all(math.isnan(x) for x in impact.first_peak(t, p, math.nan, 1.0))
    assert all(math.isnan(x) for x in impact.first_peak(t, p, 10.0, 1.0))


def test_time_mean_is_time_weighted_with_interpolated_ends():
    rng = np.random.default_rng(1)
    t = np.sort(np.concatenate([[0.0, 10.0], rng.uniform(0, 10, 40), rng.uniform(0, 1, 200)]))  # crowded near 0
    p = 3.0 + 2.0 * t  # linear: the trapezoid rule is exact
    assert impact.time_mean(t, p, 0.0, 10.0) == pytest.approx(13.0)
    assert impact.time_mean(t, p, 2.5, 7.5) == pytest.approx(13.0)  # cut between samples
    assert np.mean(p) < 6.0  # a sample mean would weigh the crowded start
    assert impact.time_mean(t, p, 8.0, 12.0) == pytest.approx(3.0 + 2.0 * 9.0)  # mean over the covered 8-10
    assert math.isnan(impact.time_mean(t, p, 11.0, 12.0))


def test_pressure_noise_of_a_sine_is_its_residual_from_the_moving_mean():
    # moving mean of A sin(w t) over a centred window W: A sin(w t) sinc, sinc = sin(w W/2) / (w W/2)
    A, f, W = 1.0, 1.0, 0.2
    w = 2 * math.pi * f
    t = np.linspace(0.0, 6.0, 60001)
    s = math.sin(w * W / 2) / (w * W / 2)
    expected = A * (1 - s) / math.sqrt(2)  # RMS over whole periods
    assert impact.pressure_noise(t, A * np.sin(w * t), W, 1.0, 5.0) == pytest.approx(expected, rel=1e-3)


def test_pressure_noise_of_a_sine_plus_white_noise():
    rng = np.random.default_rng(7)
    A, f, W, sigma = 1.0, 0.5, 0.2, 0.05
    w = 2 * math.pi * f
    t = np.linspace(0.0, 10.0, 20001)  # 400 samples in the window
    p = A * np.sin(w * t) + sigma * rng.standard_normal(t.size)
    s = math.sin(w * W / 2) / (w * W / 2)
    expected = math.sqrt((A * (1 - s)) ** 2 / 2 + sigma ** 2)
    assert impact.pressure_noise(t, p, W, 1.0, 9.0) == pytest.approx(expected, rel=0.03)
    assert impact.pressure_noise(t, p, W, 1.0, 9.0) > 3 * impact.pressure_noise(t, A * np.sin(w * t), W, 1.0, 9.0)


def test_moving_mean_is_time_based_under_uneven_sampling():
    rng = np.random.default_rng(3)
    t = np.sort(np.concatenate([rng.uniform(0, 4, 300), rng.uniform(1.9, 2.1, 3000)]))  # a crowd at t = 2
    p = 1.0 + 0.5 * t  # a line is its own centred moving mean
    assert impact.pressure_noise(t, p, 0.4, 0.5, 3.5) == pytest.approx(0.0, abs=1e-9)
    # a count-based mean over the same samples would be pulled toward the crowd
    near = np.abs(t - 1.85) <= 0.2
    assert abs(p[near].mean() - (1.0 + 0.5 * 1.85)) > 0.02


def test_series_rms_error_on_the_experiments_times():
    t_sim = np.linspace(0.0, 2.0, 201)
    y_sim = 2.0 * t_sim
    t_exp = np.array([0.25, 0.5, 1.0, 1.5, 3.0])
    y_exp = 2.0 * t_exp + np.array([0.1, -0.1, 0.3, 0.0, 9.0])  # the last beyond the run
    assert impact.series_rms_error(t_sim, y_sim, t_exp, y_exp, 0.0, 2.0) == pytest.approx(
        math.sqrt((0.01 + 0.01 + 0.09 + 0.0) / 4))
    assert impact.series_rms_error(t_sim, y_sim, t_exp, y_exp, 0.9, 1.1) == pytest.approx(0.3)
    assert math.isnan(impact.series_rms_error(t_sim, y_sim, t_exp, y_exp, 2.5, 4.0))


def test_offset_is_the_mean_before_the_arrival():
    t = np.linspace(0.0, 1.0, 1001)
    p = np.where(t < 0.5, -50.0, 1000.0) + 10.0 * np.sin(2 * math.pi * 10 * t)
    assert impact.sensor_offset(t, p, 0.0, 0.3) == pytest.approx(-50.0, abs=1e-6)
    q = impact.remove_offset(t, p, 0.0, 0.3)
    assert q.shape == p.shape and q[-1] == pytest.approx(p[-1] + 50.0)


def test_lobovsky_scales():
    H, g = 0.3, 9.81
    assert impact.t_star(1.0, H) == pytest.approx(math.sqrt(g / H))
    assert impact.p_star(1000 * g * H, H) == pytest.approx(1.0)
    assert impact.p_star(2943.0, H, rho=1000.0, g=9.81) == pytest.approx(1.0)


# ---------------------------------------------------------------------------
# The experiments' own figures
# ---------------------------------------------------------------------------
def test_lobovsky_reference_data():
    ref = lobovsky_pressure()
    assert set(ref) == {"1", "3", "4"}
    assert ref["1"].attrs["z"] == 0.003 and "Lobovsky" in ref["1"].attrs["source"]
    t, p = ref["1"]["t_star"].values, ref["1"].values
    # the digitised rise: 0.364 at t* = 2.427, then 1.612 first of the points at 2.435
    assert impact.impact_time(t, p, 0.5) == pytest.approx(2.427 + 0.008 * (0.5 - 0.364) / (1.612 - 0.364))
    assert impact.first_peak(t, p, impact.impact_time(t, p, 0.5), 0.5) == (2.843, 2.45)
    mean_1 = impact.time_mean(t, p, 2.4, 7.0)
    assert 0.7 < mean_1 < 0.85  # the quasi-hydrostatic level after the impact


def test_spheric_reference_data_reproduces_the_documented_figures():
    ds = spheric_test2_experiment()
    assert "Kleefsman" in ds.attrs["source"] and ds["P1"].attrs["units"] == "Pa" and ds["H4"].attrs["units"] == "m"
    assert ds["P1"].attrs["position"] == (0.8245, 0.471, 0.021) and ds["H4"].attrs["position"] == (2.638, 0.5)
    t = ds["t"].values
    raw = ds["P1"].values
    ti_raw = impact.impact_time(t, raw, 1000.0)
    assert t[np.argmax(raw > 1000.0)] == pytest.approx(0.394, abs=5e-4)  # the first sample above 1 kPa
    assert 0.393 < ti_raw <= 0.3941
    assert impact.first_peak(t, raw, ti_raw, 0.1) == pytest.approx((11240, 0.415), abs=1.0)
    off = impact.sensor_offset(t, raw)
    assert -60 < off < -20  # "about -50 Pa"
    exp = impact.spheric_experiment_series()
    assert impact.impact_time(*exp["P1"], 1000.0) == pytest.approx(0.394, abs=1e-3)
    assert impact.first_peak(*exp["P1"], 0.39, 0.1) == pytest.approx((11240 - off, 0.415), abs=1.0)
    assert impact.impact_time(*exp["P3"], 1000.0) == pytest.approx(0.424, abs=1e-3)
    assert impact.first_peak(*exp["P3"], 0.42, 0.1)[1] == pytest.approx(0.459, abs=5e-4)
    # H4 (the reservoir) falls below 0.50 m at 0.246 s
    assert impact.impact_time(t, -ds["H4"].values, -0.5) == pytest.approx(0.246, abs=1e-3)


def test_geometry_facts():
    g = SPHERIC_TEST2
    assert g["pressure_sensors"]["P1"][1] == pytest.approx(g["box"]["lo"][1] + 0.176)
    assert all(p[0] == g["box"]["hi"][0] for k, p in g["pressure_sensors"].items() if k in ("P1", "P2", "P3", "P4"))
    assert all(p[2] == g["box"]["hi"][2] for k, p in g["pressure_sensors"].items() if k in ("P5", "P6", "P7", "P8"))
    assert LOBOVSKY_H300["column_length"] == 2 * LOBOVSKY_H300["H"]


# ---------------------------------------------------------------------------
# Tables from output datasets
# ---------------------------------------------------------------------------
def _dataset(series, H=0.3, g=9.81, rho=1000.0, wall=12.0, t_end=1.2242, steps=5000, label="wall_pressure"):
    """A dataset with the sensor contract: series = {name: (t [s], p)} on one time axis."""
    import xarray as xr

    names = list(series)
    t = series[names[0]][0]
    data = np.stack([series[n][1] for n in names], axis=1)
    return xr.Dataset(
        {label: ((f"{label}_time", f"{label}_point"), data, {"units": "Pa"}), "frame_complete": ("time", np.ones(3, np.int8))},
        coords={f"{label}_time": (f"{label}_time", t, {"units": "s"}), f"{label}_point": (f"{label}_point", names),
                "time": ("time", [0.0, t_end / 2, t_end])},
        attrs={"config": json.dumps({"fluid": {"density": rho, "gravity": g}}), "wall_time_s": wall, "steps": steps,
               "status": "completed"})


def _lobovsky_like(shift=0.0, scale=1.0, noise=0.0, seed=0):
    """The experiment's curves resampled in seconds and Pa (optionally shifted in t*, scaled, noisy)."""
    H, g = 0.3, 9.81
    k = math.sqrt(g / H)
    t = np.linspace(0.0, 1.2242, 3001)
    rng = np.random.default_rng(seed)
    out = {}
    for name, da in lobovsky_pressure().items():
        ts, ps = impact.ordered(da["t_star"].values, da.values)
        ps_on = impact.value_at(ts, ps, np.clip(t * k - shift, ts[0], ts[-1]))
        out[name] = (t, scale * ps_on * 1000 * g * H + noise * rng.standard_normal(t.size) * 1000 * g * H)
    return out


def test_lobovsky_table_of_a_run_equal_to_the_experiment():
    ds = _dataset(_lobovsky_like())
    late = _dataset(_lobovsky_like(shift=0.2))
    noisy = _dataset(_lobovsky_like(scale=1.2, noise=0.05))
    rows = impact.lobovsky_table({"same": ds, "late": late, "noisy": noisy})
    exp, same, late, sh = rows
    assert exp["run"].startswith("Lobovsky") and exp["impact_t_star"] == pytest.approx(2.4279, abs=1e-4)
    assert abs(same["impact_dt_star"]) < 0.01 and same["impact_within_target"]
    assert abs(same["mean_1_rel_error"]) < 0.01 and abs(same["mean_3_rel_error"]) < 0.01
    assert same["mean_1_within_target"] and same["mean_3_within_target"]
    assert same["wall_per_sim_s"] == pytest.approx(12.0 / 1.2242) and same["steps"] == 5000
    assert late["impact_dt_star"] == pytest.approx(0.2, abs=0.01) and not late["impact_within_target"]
    assert abs(same["peak_rel_error"]) < 0.05  # the resampling cuts the single-point peak a little
    assert sh["mean_1_rel_error"] == pytest.approx(0.2, abs=0.03) and not sh["mean_1_within_target"]
    assert sh["noise_1"] == pytest.approx(0.05, rel=0.2) and sh["noise_1"] > 3 * same["noise_1"]


def test_lobovsky_table_names_a_missing_sensor():
    ds = _dataset({"1": _lobovsky_like()["1"]})
    with pytest.raises(KeyError, match="has no sensor '3'; it has 1"):
        impact.lobovsky_table([ds])
    with pytest.raises(KeyError, match="no sensor series 'other'"):
        impact.lobovsky_table([ds], label="other")


def _spheric_dataset(exp, dt_shift=0.0, t_end=2.0):
    import xarray as xr

    t = np.linspace(0.0, t_end, int(round(t_end / 0.001)) + 1)
    p = {n: (t, impact.value_at(*impact.ordered(*exp[n]), np.clip(t - dt_shift, 0.0001, None))) for n in ("P1", "P3")}
    h = {n: (t, impact.value_at(*impact.ordered(*exp[n]), np.clip(t, 0.0001, None)) + 0.01) for n in ("H2", "H4")}
    a = _dataset(p, label="box_pressure", t_end=t_end)
    b = _dataset(h, label="height", t_end=t_end)
    return xr.merge([a, b], compat="override", combine_attrs="override")


def test_spheric_table():
    exp = impact.spheric_experiment_series()
    rows = {r["quantity"].split(",")[0] if r["quantity"].startswith("H") else r["quantity"]: r
            for r in impact.spheric_table(_spheric_dataset(exp, dt_shift=0.01), experiment=exp)}
    assert rows["H2 water height"]["error"] == pytest.approx(0.01, abs=1e-3)
    assert rows["H4 water height"]["error"] == pytest.approx(0.01, abs=1e-3)
    r = rows["P1 impact (first p > 1 kPa)"]
    assert r["experiment"] == pytest.approx(0.394, abs=1e-3) and r["error"] == pytest.approx(0.01, abs=1e-3)
    assert rows["P1 first peak"]["experiment"] == pytest.approx(11267, abs=2) and abs(rows["P1 first peak"]["error"]) < 0.01
    assert rows["P1 time of the first peak"]["error"] == pytest.approx(0.01, abs=1e-3)
    assert abs(rows["P3 time mean over 0.5-2 s"]["error"]) < 0.01
    assert rows["wall time per simulated second"]["simulation"] == pytest.approx(6.0)


def test_spheric_table_of_a_shorter_run_compares_over_its_span():
    exp = impact.spheric_experiment_series()
    ds = _spheric_dataset(exp, t_end=1.5)
    rows = {r["quantity"]: r for r in impact.spheric_table(ds, experiment=exp)}
    r = rows["P3 time mean over 0.5-1.5 s"]  # the record cut where the run ends, not its 0.5-2 s mean
    assert r["experiment"] == pytest.approx(impact.time_mean(*exp["P3"], 0.5, 1.5), rel=1e-3)
    assert r["experiment"] != pytest.approx(impact.time_mean(*exp["P3"], 0.5, 2.0), rel=1e-3)
    assert abs(r["error"]) < 0.01
    assert any(q.startswith("H2 water height, RMS error over 0-1.5 s") for q in rows)
    # a common end for several runs (the report's): the longer run is cut too
    rows = {r["quantity"]: r for r in impact.spheric_table(_spheric_dataset(exp), experiment=exp, t_end=1.5)}
    assert "P1 time mean over 0.5-1.5 s" in rows


# ---------------------------------------------------------------------------
# The report command
# ---------------------------------------------------------------------------
def test_report_command_writes_table_and_charts(tmp_path, capsys):
    from mpsframe.analysis.impact_report import main

    run = tmp_path / "wc.nc"
    _dataset(_lobovsky_like(shift=0.05, noise=0.02)).to_netcdf(run)
    assert main(["lobovsky", str(run), "--labels", "WC", "--out", str(tmp_path / "rep")]) == 0
    text = (tmp_path / "rep" / "lobovsky.md").read_text()
    assert "| Lobovsky et al. (2014) | 2.428 |" in text and "| WC |" in text and "(within)" in text
    assert sorted(p.name for p in (tmp_path / "rep").glob("*.png")) == [f"lobovsky_{s}.png" for s in ("1", "3", "4")]
    assert "| WC |" in capsys.readouterr().out
    assert main(["spheric", "--out", str(tmp_path / "rep")]) == 0  # the experiment alone
    text = (tmp_path / "rep" / "spheric.md").read_text()
    assert "| P1 | 0.3934 | 11267 | 0.415 |" in text
    assert len(list((tmp_path / "rep").glob("spheric_*.png"))) == 12
    assert main(["lobovsky", str(run), "--label", "nope", "--out", str(tmp_path / "rep")]) == 2


def test_wall_time_per_simulated_second_of_a_restarted_run():
    """A restart's wall_time_s covers the steps since its restart frame, so the span does too."""
    import xarray as xr

    from mpsframe.analysis.impact import wall_time_per_simulated_second

    t = np.array([0.0, 0.5, 1.0, 1.5])
    ds = xr.Dataset({"step": ("time", np.array([0, 100, 200, 300]))}, coords={"time": t},
                    attrs={"wall_time_s": 50.0})
    assert wall_time_per_simulated_second(ds) == pytest.approx(50.0 / 1.5)
    ds.attrs["restart_step"] = 200  # restarted from the frame at t = 1.0 s
    assert wall_time_per_simulated_second(ds) == pytest.approx(50.0 / 0.5)
    ds.attrs["wall_time_s"] = 0.0  # not finished
    assert np.isnan(wall_time_per_simulated_second(ds))
    ds.attrs["wall_time_s"] = 50.0
    ds = ds.assign_coords(gauge_time=("gauge_time", np.array([0.0, 1.0, 1.75])))  # a probe past the last frame
    assert wall_time_per_simulated_second(ds) == pytest.approx(50.0 / 0.75)
