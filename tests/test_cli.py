"""The command line: exit statuses, messages, listing, output contract."""

import json
import subprocess
import sys

import netCDF4
import numpy as np
import pytest

from mpsframe.cli import main
from mpsframe.io.reader import load_output


def test_bad_config_exits_2_with_one_line(capsys, tmp_path):
    rc = main(["run", "--set", "viscosity.tau_B=3", "--out", str(tmp_path / "x.nc")])
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "viscosity.tau_B" in err and "Traceback" not in err


def test_bad_yaml_file_exits_2(tmp_path, capsys):
    p = tmp_path / "bad.yaml"
    p.write_text("scene: [unclosed")
    assert main(["run", str(p)]) == 2
    assert main(["run", str(tmp_path / "missing.yaml")]) == 2


def test_plugins_lists_kinds_and_origin(capsys):
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    for kind in ("kernel:", "pressure:", "viscosity:", "boundary:", "scene:", "probe:"):
        assert kind in out
    assert "spiky" in out and "mpsframe 0.1.0" in out


def test_schema_is_json(capsys):
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert "properties" in schema and "scene" in schema["properties"]


def test_time_end_zero_writes_initial_frame_with_contract(tmp_path, capsys):
    out = tmp_path / "z.nc"
    assert main(["run", "--set", "time.end=0", "--out", str(out), "-q"]) == 0
    ds = load_output(out)
    assert ds.sizes["time"] == 1 and float(ds.time[0]) == 0.0
    assert list(ds["dim"].values) == ["x", "y"]
    assert ds.position.dims == ("time", "particle", "dim")
    assert ds.velocity.attrs["units"] == "m s-1" and ds.pressure.attrs["units"] == "Pa"
    assert ds.position.attrs["units"] == "m"
    assert ds.kind.dtype == np.int8
    assert ds.kind.attrs["flag_meanings"].split()[:4] == ["fluid", "wall", "ghost", "storage"]
    assert ds.attrs["status"] == "completed"
    cfg = json.loads(ds.attrs["config"])
    assert cfg["pressure"]["sound_speed"] == pytest.approx(10 * np.sqrt(2 * 9.81 * 0.1143))
    for a in ("mpsframe_version", "steps", "wall_time_s", "setup_time_s"):
        assert a in ds.attrs


def test_run_line_counts_fluid_particles_apart(tmp_path, capsys):
    """The closing line gives all particles and the fluid among them, and both rates."""
    import re

    out = tmp_path / "r.nc"
    assert main(["run", "--set", "time.max_steps=5", "--out", str(out), "-q"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    m = re.search(r"(\d+) particles \((\d+) fluid\).* ([0-9.e+]+) particle-steps/s \(([0-9.e+]+) fluid\)", line)
    assert m, line
    total, fluid, rate, fluid_rate = int(m[1]), int(m[2]), float(m[3]), float(m[4])
    kind = load_output(out).kind.values[0]
    assert total == kind.size and fluid == int((kind == 0).sum()) and 0 < fluid < total
    assert fluid_rate == pytest.approx(rate * fluid / total, rel=0.01)


def test_only_requested_variables_written(tmp_path):
    out = tmp_path / "v.nc"
    assert main(["run", "--set", "time.end=0", "--set", "output.variables=[position, kind]", "--out", str(out), "-q"]) == 0
    ds = load_output(out)
    assert "position" in ds and "kind" in ds and "pressure" not in ds and "velocity" not in ds


def test_numerical_failure_exits_3_and_keeps_frames(tmp_path, capsys):
    """A sound speed far too low for the column lets particles pile into the bed:
    the run must stop with status 3, a one-line diagnostic, and the frames so far."""
    out = tmp_path / "f.nc"
    rc = main(["run", "--set", "pressure.sound_speed=0.3", "--set", "time.end=0.3", "--set", "output.every=0.01",
               "--set", "scene.spacing=0.005715", "--out", str(out), "-q"])
    assert rc == 3
    err = capsys.readouterr().err
    assert "numerical failure" in err and "at step" in err
    ds = load_output(out)
    assert ds.attrs["status"].startswith("failed: ")
    assert "at t=" in ds.attrs["status"]
    assert ds.sizes["time"] >= 1


def test_ctrl_c_leaves_readable_file(tmp_path):
    """SIGINT during a run: exit 130, status 'interrupted', every frame readable."""
    import signal
    import time

    out = tmp_path / "int.nc"
    proc = subprocess.Popen([sys.executable, "-m", "mpsframe.cli", "run", "--set", "time.end=5", "--set", "output.every=0.002",
                             "--out", str(out), "-q"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    from tests.test_restart import _frames_written

    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None and _frames_written(out) < 3:
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    rc = proc.wait(timeout=60)
    assert rc == 130
    ds = load_output(out)
    assert ds.attrs["status"] == "interrupted"
    assert ds.sizes["time"] >= 3
    assert np.isfinite(ds.position.values).all()


def test_python_dash_m_runs_the_same_command_line():
    out = subprocess.run([sys.executable, "-m", "mpsframe", "--version"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0
    from mpsframe._version import __version__

    assert __version__ in out.stdout + out.stderr
