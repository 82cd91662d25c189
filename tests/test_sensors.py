"""Sensors: time series on their own sampling interval (``pressure_sensor``, ``wave_gauge``, ``force``).

The physics is checked in a resting tank (0.4 m x 0.3 m of water at l0 = 0.01 m,
a hundred steps), against hydrostatics: the weight on the bed, the thrust on a
side wall, the pressure at the bed, the depth. The tolerances are the measured
errors plus a margin (docs/sensors.md lists the measured values). The series
mechanism is checked for the clock (every step, every 1e-3 s), for restarts
(bit for bit), for an interrupted run, and for the reader.
"""

import netCDF4
import numpy as np
import pytest
import yaml

import mpsframe
from mpsframe.cli import main
from mpsframe.config import load_config
from mpsframe.io.reader import VALID_SAMPLES, load_output, open_output
from mpsframe.simulation import Simulation

RHO, G = 1000.0, 9.81
L, H, L0 = 0.4, 0.3, 0.01
TANK = {"scene.name": "hydrostatic", "scene.spacing": L0, "scene.tank_length": L, "scene.water_depth": H,
        "scene.tank_height": 0.4, "output.progress": False}
#: the dam break of tests/test_restart.py, 10 particles across the column
COARSE = {"scene.spacing": 0.005715, "output.every": 0.005, "output.progress": False}


def _tank_run(probes, end=0.01, **extra):
    return mpsframe.run(None, **{**TANK, "output.path": None, "time.end": end, "output.every": 0.005, "probes": probes,
                                 **extra})


# ---------------------------------------------------------------------------- resting tank
@pytest.fixture(scope="module")
def tank():
    """The resting tank with every sensor, in memory (also: an in-memory run returns the series)."""
    probes = [
        {"name": "force", "label": "bed", "solid": "tank", "within": {"lo": [0.0, -1.0], "hi": [L, 0.0]}},
        {"name": "force", "label": "right", "solid": "tank", "within": {"lo": [L, -1.0], "hi": [1.0, 1.0]}},
        {"name": "force", "label": "tank_walls", "solid": "tank"},
        {"name": "pressure_sensor", "label": "p_on_bed", "points": [[0.2, 0.0]]},
        {"name": "pressure_sensor", "label": "p_half", "points": [[0.2, 0.0]], "normal": [0.0, 1.0]},
        {"name": "pressure_sensor", "label": "p_one", "points": [[0.2, 0.0]], "normal": [0.0, 1.0], "offset": L0},
        {"name": "pressure_sensor", "label": "p_face", "points": [[0.2, 0.0]], "normal": [0.0, 1.0], "diameter": 0.02},
        {"name": "wave_gauge", "label": "depth", "points": [[0.2], [0.005], [0.1234]], "names": ["mid", "wall", "x"]},
    ]
    return _tank_run(probes)


def test_force_on_the_bed_and_a_side_wall_is_hydrostatic(tank):
    """Measured over the 123 samples (every step to t = 0.01 s): the bed +0.02 % of rho g V on
    average, at most 1.19 % off (the acoustic oscillation of the start); the right wall (with
    the corner below the bed) -0.31 % of rho g H^2/2, at most 0.42 %; its moment about the
    origin +2.0 % of -rho g H^3/6, at most 2.5 %."""
    weight, thrust = RHO * G * H * L, RHO * G * H * H / 2
    bed, right = tank["bed_force"].values, tank["right_force"].values
    assert tank["bed_force"].dims == ("bed_time", "dim") and tank["bed_force"].attrs["units"] == "N m-1"
    err_bed = bed[:, 1] / -weight - 1  # the fluid pushes the bed down
    err_wall = right[:, 0] / thrust - 1  # and the right wall outwards
    print(f"bed: {err_bed.mean():+.2%} of rho g V (max {np.abs(err_bed).max():.2%}); "
          f"right wall: {err_wall.mean():+.2%} of rho g H^2/2 (max {np.abs(err_wall).max():.2%})")
    assert abs(err_bed.mean()) < 0.005 and np.abs(err_bed).max() < 0.02
    assert abs(err_wall.mean()) < 0.006 and np.abs(err_wall).max() < 0.01
    assert np.abs(bed[:, 0]).max() < 1e-9 * weight  # the bed is symmetric: no horizontal force
    assert np.abs(tank["tank_walls_force"].values[:, 0]).max() < 1e-9 * weight  # left and right walls cancel
    assert np.abs(tank["tank_walls_viscous_force"].values).max() < 1e-6 * weight  # at rest
    # the moment about the origin: the thrust acts at H/3, counter-clockwise positive
    moment = tank["right_moment"].values
    assert tank["right_moment"].dims == ("right_time",) and tank["right_moment"].attrs["units"] == "N m m-1"
    err_m = moment / (-RHO * G * H ** 3 / 6) - 1
    print(f"right wall moment: {err_m.mean():+.2%} of -rho g H^3/6 (max {np.abs(err_m).max():.2%})")
    assert np.abs(err_m).max() < 0.04


def test_pressure_sensor_at_the_bed(tank):
    """Measured over the 123 samples, against rho g (H - y_s), the pressure at the sensing point
    y_s: on the bed -2.3 % on average (at most 3.5 % off); moved l0/2 into the fluid -1.1 %
    (2.1 %; -2.8 % of rho g H); moved l0 -0.7 % (1.1 %; -4.0 % of rho g H)."""
    p_bed = RHO * G * H
    readings = {}
    for label, ys, tol in (("p_on_bed", 0.0, 0.045), ("p_half", 0.5 * L0, 0.03), ("p_one", L0, 0.02)):
        p = tank[label].sel({f"{label}_point": "1"}).values
        assert tank[label].attrs["units"] == "Pa"
        readings[label] = p.mean()
        local = p / (RHO * G * (H - ys)) - 1
        print(f"{label}: {p.mean() / p_bed - 1:+.2%} of rho g H, {local.mean():+.2%} of rho g (H - y_s) "
              f"(max {np.abs(local).max():.2%})")
        assert np.abs(p / p_bed - 1).max() < 0.05
        assert np.abs(local).max() < tol
    assert readings["p_on_bed"] > readings["p_half"] > readings["p_one"]  # the sensing point higher, the pressure lower
    assert abs(tank["p_face"].values[-1, 0] / tank["p_half"].values[-1, 0] - 1) < 0.005  # a flat face at rest: its centre's
    np.testing.assert_array_equal(tank["p_half_position"].values, [[0.2, 0.0]])


def test_wave_gauge_reads_the_depth_of_a_resting_tank(tank):
    """Measured: H + l0/4 at every gauge, beside the wall too."""
    h = tank["depth"]
    assert h.dims == ("depth_time", "depth_point") and h.attrs["units"] == "m"
    assert list(h["depth_point"].values) == ["mid", "wall", "x"]
    assert np.abs(h.values - H).max() <= 0.5 * L0
    np.testing.assert_array_equal(tank["depth_position"].values, [[0.2, 0.0], [0.005, 0.0], [0.1234, 0.0]])


def _with_particles_moved(moves, spray_fraction=0.5):
    """The resting tank at t = 0 with fluid particles from the top right corner moved to ``moves``
    (number densities recomputed); returns the two gauges' readings at x = 0.1 and 0.2."""
    cfg = load_config(None, list({**TANK, "output.path": None, "time.end": 0.0, "probes": [
        {"name": "wave_gauge", "points": [[0.1], [0.2]], "spray_fraction": spray_fraction}]}.items()))
    sim = Simulation(cfg)
    st, fl = sim.state, sim.fluid_idx
    corner = fl[np.argsort(-(st.position[fl, 0] + st.position[fl, 1]))][:len(moves)]
    st.position[corner] = moves
    sim.refresh_indices()
    sim.build_neighbors()
    sim.ops.number_density(st.position, sim.nl.start, sim.nl.short_end, sim.nl.index, sim.query_idx, sim.re,
                           sim.period, st.number_density)
    return sim.run().dataset["wave_gauge"].values[0]


def test_wave_gauge_ignores_a_stray_particle_and_sees_a_droplet():
    """A particle 0.1 m above the water at the gauge: not added (with spray_fraction 0 it would
    wet 1 l0: the spiky kernel's w(0) is 1.40 n0); a 3 x 3 droplet adds its wetted length
    (measured 3.5 l0: 3 l0 of particles and the half spacing beyond each edge row)."""
    rest = _with_particles_moved(np.empty((0, 2)))
    np.testing.assert_array_equal(_with_particles_moved([[0.2, 0.4]]), rest)
    assert _with_particles_moved([[0.2, 0.4]], spray_fraction=0.0)[1] == pytest.approx(rest[1] + L0)
    drop = [[0.1 + i * L0, 0.4 + j * L0] for i in (-1, 0, 1) for j in (-1, 0, 1)]
    added = (_with_particles_moved(drop) - rest) / L0
    assert 2.5 <= added[0] <= 4.0 and added[1] == 0.0


def test_wave_gauge_over_a_dry_spot_reads_the_bottom():
    ds = mpsframe.run(None, **{**COARSE, "output.path": None, "time.end": 0.002, "output.every": 0.002,
                               "probes": [{"name": "wave_gauge", "points": [[0.02], [0.3]]}]})
    h = ds["wave_gauge"].values
    assert np.abs(h[0, 0] - 0.1143) <= 0.5 * 0.005715  # in the column: its height
    np.testing.assert_array_equal(h[:, 1], 0.0)  # ahead of it, dry: the bed


# ---------------------------------------------------------------------------- the clock
def test_every_step_and_every_interval_give_the_right_samples_and_times():
    ds = _tank_run([{"name": "pressure_sensor", "label": "each", "points": [[0.2, 0.0]]},
                    {"name": "pressure_sensor", "label": "ms", "every": 1e-3, "points": [[0.2, 0.0]]}],
                   **{"output.every": 0.004})
    steps = int(ds.attrs["steps"])
    t_each, t_ms = ds["each_time"].values, ds["ms_time"].values
    assert t_each.size == steps + 1 and t_each[0] == 0.0 and np.all(np.diff(t_each) > 0)
    assert t_each[-1] == pytest.approx(0.01, abs=1e-12) and t_each[-1] == pytest.approx(float(ds.time[-1]), abs=1e-15)
    assert ds["each_time"].attrs["units"] == "s"
    assert t_ms.size == 11 and t_ms[0] == 0.0
    for k in range(1, 11):  # the end of the first step that reaches k ms
        first = t_each[np.argmax(t_each >= k * 1e-3 - 1e-12)]
        assert t_ms[k] == first, (k, t_ms[k], first)
    np.testing.assert_array_equal(ds["ms"].values, ds["each"].values[np.searchsorted(t_each, t_ms)])


def test_recorder_clock_skips_sample_times_a_long_step_jumps_over():
    from mpsframe.series import SeriesRecorder

    rec = SeriesRecorder(1e-3)
    assert not rec.due(0.0)  # the first sample is the initial state's, taken at the first drain
    times, values = rec.drain(0.0, lambda: {"v": 1.0})
    assert list(times) == [0.0] and list(values["v"]) == [1.0]
    assert not rec.due(0.0009) and rec.due(0.001 - 1e-13)  # within 1e-9 every of the sample time
    rec.record(0.0025, {"v": 2.0})  # one step over 1 ms and 2 ms: one sample, next at 3 ms
    assert not rec.due(0.0029) and rec.due(0.003)
    assert rec.restart_state()["next_index"] == 3
    times, values = rec.drain(0.003, lambda: {"v": np.nan})
    assert list(times) == [0.0025] and list(values["v"]) == [2.0]
    every_step = SeriesRecorder(0.0)
    every_step.drain(0.0, lambda: {"v": 0.0})
    assert every_step.due(1e-9) and every_step.due(5.0)


# ---------------------------------------------------------------------------- restarts, interrupts, reading
SENSORS = [{"name": "pressure_sensor", "label": "wall_pressure", "points": [[0.0, 0.02], [0.02, 0.0]],
            "normal": [[1.0, 0.0], [0.0, 1.0]], "names": ["left", "bed"]},
           {"name": "wave_gauge", "label": "gauge", "every": 1e-3, "points": [[0.03], [0.1]]},
           {"name": "force", "label": "bed", "solid": "tank", "every": 5e-4, "within": {"lo": [0.0, -1.0], "hi": [0.4, 0.0]}}]


def _config_file(tmp_path, name, end, **extra):
    raw = {"scene": {"name": "dam_break", "spacing": COARSE["scene.spacing"]}, "time": {"end": end},
           "output": {"every": COARSE["output.every"], "progress": False}, "probes": SENSORS}
    for key, value in extra.items():
        raw[key] = value
    path = tmp_path / name
    path.write_text(yaml.safe_dump(raw))
    return path


def _series(ds):
    return {n: ds[n].values for n in ds.variables if any(d.endswith("_time") for d in ds[n].dims)}


def _assert_same_series(a, b):
    sa, sb = _series(a), _series(b)
    assert sorted(sa) == sorted(sb) and len(sa) == 3 + 1 + 1 + 4  # 3 time coordinates, 1 + 1 + 4 variables
    for name in sa:
        np.testing.assert_array_equal(sb[name], sa[name], err_msg=name)


def test_restart_continues_every_series_bit_for_bit(tmp_path):
    """A run to 0.02 s against a run to 0.01 s restarted (appending) to 0.02 s: every series equal,
    bit for bit, without a gap or a duplicate (every step, every 1e-3 s, every 5e-4 s)."""
    full, part = tmp_path / "full.nc", tmp_path / "part.nc"
    assert main(["run", str(_config_file(tmp_path, "a.yaml", 0.02)), "--out", str(full), "-q"]) == 0
    assert main(["run", str(_config_file(tmp_path, "b.yaml", 0.01)), "--out", str(part), "-q"]) == 0
    assert main(["run", "--restart", str(part), "--set", "time.end=0.02", "-q"]) == 0
    a, b = load_output(full), load_output(part)
    _assert_same_series(a, b)
    assert a.sizes["gauge_time"] == 21 and a.sizes["bed_time"] == 41
    assert np.all(np.diff(b["wall_pressure_time"].values) > 0)


def test_interrupted_run_keeps_its_samples_and_restarts(tmp_path, monkeypatch):
    """Ctrl-C between two frames: the file keeps the samples taken up to the interrupt (written
    at the close); the restart from the last frame continues every series exactly."""
    from mpsframe.probes.pressure_sensor import PressureSensor

    full, part = tmp_path / "full.nc", tmp_path / "part.nc"
    assert main(["run", str(_config_file(tmp_path, "a.yaml", 0.01)), "--out", str(full), "-q"]) == 0
    measure = PressureSensor.measure

    def interrupting(self, sim):
        if sim.time > 0.0075:
            raise KeyboardInterrupt
        return measure(self, sim)

    monkeypatch.setattr(PressureSensor, "measure", interrupting)
    main(["run", str(_config_file(tmp_path, "b.yaml", 0.01)), "--out", str(part), "-q"])
    monkeypatch.setattr(PressureSensor, "measure", measure)
    b = load_output(part)
    assert b.attrs["status"] == "interrupted" and float(b.time[-1]) == 0.005
    t = b["wall_pressure_time"].values
    assert t[-1] > 0.0075  # samples after the last frame are kept
    a = load_output(full)
    for name, values in _series(b).items():  # the interrupted run's series: the uninterrupted one's first samples
        np.testing.assert_array_equal(values, _series(a)[name][:len(values)], err_msg=name)
    assert main(["run", "--restart", str(part), "-q"]) == 0
    _assert_same_series(a, load_output(part))


def test_reader_opens_the_series_and_leaves_out_samples_past_valid_samples(tmp_path):
    path = tmp_path / "out.nc"
    assert main(["run", str(_config_file(tmp_path, "a.yaml", 0.005)), "--out", str(path), "-q"]) == 0
    with open_output(path) as ds:
        p = ds["wall_pressure"]
        assert p.dims == ("wall_pressure_time", "wall_pressure_point") and p.attrs["units"] == "Pa"
        left = ds["wall_pressure"].sel(wall_pressure_point="left")
        assert left.dims == ("wall_pressure_time",) and left.values[0] > 0 and np.all(left.values >= 0)
        np.testing.assert_array_equal(ds["wall_pressure_position"].values, [[0.0, 0.02], [0.02, 0.0]])
        assert ds["bed_force"].dims == ("bed_time", "dim") and ds.sizes["gauge_time"] == 6
        n = ds.sizes["wall_pressure_time"]
    with netCDF4.Dataset(path, "a") as nc:  # as a restart from an earlier point leaves it
        nc["wall_pressure_time"].setncattr(VALID_SAMPLES, np.int64(n - 2))
    ds = load_output(path)
    assert ds.sizes["wall_pressure_time"] == n - 2 and ds.sizes["gauge_time"] == 6


# ---------------------------------------------------------------------------- solids, 3D, errors
def test_force_on_a_solid_the_scene_publishes(monkeypatch):
    """A scene's solid (``layout.info["solids"]``, a shape with signed_distance): the force on the
    right wall as a solid equals the force on the tank's particles inside a box around it."""
    from mpsframe.scenes.tanks import Hydrostatic

    class RightOfTank:
        def signed_distance(self, x):
            return L - np.asarray(x)[:, 0]

    build = Hydrostatic.build

    def with_solids(self, ctx):
        layout = build(self, ctx)
        layout.info["solids"] = {"right_wall": RightOfTank()}
        return layout

    monkeypatch.setattr(Hydrostatic, "build", with_solids)
    ds = _tank_run([{"name": "force", "label": "solid", "solid": "right_wall"},
                    {"name": "force", "label": "box", "solid": "right_wall", "within": {"lo": [L, -1.0], "hi": [1.0, 1.0]}}],
                   end=0.002)
    np.testing.assert_array_equal(ds["solid_force"].values, ds["box_force"].values)
    assert ds["solid_force"].values[-1, 0] > 0
    with pytest.raises(mpsframe.errors.ConfigError, match=r"probes\.0\.solid: given 'tank'; the scene's solids: 'right_wall'"):
        _tank_run([{"name": "force", "solid": "tank"}], end=0.002)


def test_sensors_in_3d():
    """A coarse 3D tank (10 particles deep): vectors over dim, the moment a vector; bed force
    measured -3.4 % of rho g V, the depth H + l0/4."""
    d = {"scene.dim": 3, "scene.tank_length": 0.1, "scene.tank_width": 0.1, "scene.water_depth": 0.1,
         "scene.tank_height": 0.15}
    ds = _tank_run([{"name": "force", "label": "bed", "solid": "tank", "within": {"lo": [0, 0, -1], "hi": [0.1, 0.1, 0]}},
                    {"name": "pressure_sensor", "points": [[0.05, 0.05, 0.0]], "normal": [0, 0, 1], "diameter": 0.02},
                    {"name": "wave_gauge", "points": [[0.05, 0.05]]}], end=0.002, **d)
    assert ds["bed_force"].dims == ("bed_time", "dim") and ds["bed_moment"].dims == ("bed_time", "dim")
    assert ds["bed_force"].attrs["units"] == "N"
    assert ds["bed_force"].values[-1, 2] / -(RHO * G * 0.1 ** 3) - 1 == pytest.approx(0, abs=0.06)
    assert ds["wave_gauge"].values[-1, 0] == pytest.approx(0.1, abs=0.5 * L0)
    assert ds["pressure_sensor"].values[-1, 0] == pytest.approx(RHO * G * 0.1, rel=0.12)


@pytest.mark.parametrize("probes, words", [
    ([{"name": "pressure_sensor", "points": [[0.1, 0.0]]}, {"name": "pressure_sensor", "points": [[0.2, 0.0]]}],
     ["probes.1.label", "'pressure_sensor'", "probes.0"]),
    ([{"name": "wave_gauge", "label": "g", "points": [[0.1]]}, {"name": "force", "label": "g", "solid": "tank"}],
     ["probes.1.label", "'g'"]),
    ([{"name": "pressure_sensor", "points": [[0.1, 0.0], [0.1]]}], ["probes.0.points.1", "[0.1]", "2 coordinates (x, y)"]),
    ([{"name": "wave_gauge", "points": [[0.1, 0.0]]}], ["probes.0.points.0", "the horizontal position, 1 coordinate (x)"]),
    ([{"name": "pressure_sensor", "points": [[0.1, 0.0]], "names": ["a", "b"]}], ["probes.0.names", "2 names for 1 points"]),
    ([{"name": "pressure_sensor", "points": [[0.1, 0.0]], "offset": 0.01}], ["probes.0.offset", "needs probes.0.normal"]),
    ([{"name": "pressure_sensor", "points": [[0.1, 0.0]], "normal": [0.0, 0.0]}], ["probes.0.normal", "non-zero"]),
    ([{"name": "force", "solid": "box"}], ["probes.0.solid", "'box'", "'tank'"]),
    ([{"name": "force", "solid": "tank", "within": {"lo": [5, 5], "hi": [6, 6]}}], ["probes.0.solid", "within"]),
    ([{"name": "force", "solid": "tank", "within": {"lo": [0], "hi": [1, 1]}}], ["probes.0.within.lo", "2 coordinates"]),
    ([{"name": "wave_gauge", "points": [[0.1]], "top": -1.0}], ["probes.0.top", "above its bottom"]),
    ([{"name": "wave_gauge", "points": [[0.1]], "every": -1}], ["probes.0.every"]),
])
def test_bad_sensor_config_is_one_line_exit_2(tmp_path, capsys, probes, words):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"scene": {"name": "dam_break", "spacing": 0.005715}, "probes": probes}))
    rc = main(["run", str(path), "--explain", "-q"])
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    assert err.count("\n") == 0 and "Traceback" not in err, err
    for word in words:
        assert word in err, err


# ---------------------------------------------------------------------------- docs, plot
def test_the_sensor_page_config_and_reading_code_work(tmp_path, monkeypatch):
    """docs/sensors.md: its YAML block is the shipped configs/tank_sensors.yaml's (probes), and
    its python block reads that config's output (run here to t = 0.004 s)."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    page = (root / "docs" / "sensors.md").read_text()
    shown = yaml.safe_load(re.search(r"```yaml\n(.*?)```", page, re.S).group(1))["probes"]
    config = yaml.safe_load((root / "configs" / "tank_sensors.yaml").read_text())
    assert all(p in config["probes"] for p in shown)
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(root / "configs" / "tank_sensors.yaml"), "--set", "time.end=0.004", "--set",
                 "output.every=0.002", "-q"]) == 0
    code = re.search(r"```python\n(.*?)```", page, re.S).group(1)
    env = {}
    exec(compile(code, "docs/sensors.md", "exec"), env)
    assert env["bed"].dims == ("wall_pressure_time",) and env["t"].size == env["bed"].size
    assert float(env["fy"][-1]) < 0 < float(env["bed"].mean())


def test_plot_draws_a_series_against_its_own_times(tmp_path):
    from mpsframe.analysis.plotting import Output, series_figure, series_variables

    path = tmp_path / "out.nc"
    assert main(["run", str(_config_file(tmp_path, "a.yaml", 0.004)), "--out", str(path), "-q"]) == 0
    with Output(path) as out:
        assert {"wall_pressure", "gauge", "bed_force", "bed_moment"} <= set(series_variables(out))
        fig, summary = series_figure(out, "wall_pressure")
        lines = fig.axes[0].get_lines()
        assert len(lines) == 2 and summary == "wall_pressure: 2 series"
        np.testing.assert_array_equal(lines[0].get_xdata(), out.ds["wall_pressure_time"].values)
