"""Validation against reference data: Martin & Moyce (1952) dam break, resting tank.

Default run: coarse variants (each well under a minute on one core). Finer runs
are marked ``slow`` (``pytest --runslow``). Tolerances are the issue's targets.
"""

import numpy as np
import pytest

from mpsframe.analysis.metrics import martin_moyce_rms
from tests.conftest import run

A = 0.05715


@pytest.mark.validation
def test_dam_break_front_20_across(tmp_path):
    """20 particles across the column: RMS(Z) over T <= 3 at most 0.25."""
    res, ds = run({"time.end": 0.17, "output.every": 0.005}, tmp_path)
    assert res.status == "completed"
    rms = martin_moyce_rms(ds)
    assert rms <= 0.25, rms


@pytest.mark.validation
@pytest.mark.slow
def test_dam_break_front_40_across(tmp_path):
    """40 particles across: RMS(Z) over T <= 3 at most 0.15."""
    res, ds = run({"time.end": 0.17, "output.every": 0.005, "scene.spacing": A / 40}, tmp_path)
    assert martin_moyce_rms(ds) <= 0.15


def _check_rest(ds, rho=1000.0, g=9.81, depth=None, spacing=None, tol=0.03):
    import json

    cfg = json.loads(ds.attrs["config"])
    depth = depth or cfg["scene"]["water_depth"]
    spacing = spacing or cfg["scene"]["spacing"]
    pb = float(ds.bed_pressure[-1])
    assert abs(pb / (rho * g * depth) - 1) <= tol, pb
    surface = np.array([float(ds.surface_min[-1]), float(ds.surface_max[-1])])
    mean = 0.5 * surface.sum()
    assert np.all(np.abs(surface - mean) <= 0.5 * spacing + 1e-12), surface
    assert ds.attrs["status"] == "completed"  # no particle through a wall (that fails the run)


HYDRO_COARSE = {"time.end": 1.0, "output.every": 0.05, "scene.spacing": 0.02, "scene.water_depth": 0.3,
                "scene.tank_length": 0.4, "scene.tank_height": 0.4}


@pytest.mark.validation
def test_hydrostatic_2d_stays_at_rest(tmp_path):
    """configs/hydrostatic.yaml (corrected gradient, surface_depth 0.5) at l0 = 0.02 m:
    after 1 s the bed pressure is within 3 % of rho g H (measured +0.2 %), the surface
    flat to half a spacing, no particle through a wall."""
    res, ds = run(HYDRO_COARSE, tmp_path, config=_cfg("hydrostatic.yaml"))
    _check_rest(ds)
    assert float(ds.kinetic_energy.max()) < 2e-4


@pytest.mark.validation
def test_hydrostatic_2d_plain_gradient_loses_the_surface_weight(tmp_path):
    """The same tank with the dam-break defaults (plain d/n0 difference gradient, p = 0 on
    the surface): the truncated surface neighbourhoods need about twice their hydrostatic
    pressure, the bed reads low (measured -5.5 % at 1 s) and the kinetic energy keeps
    growing (2.8e-4 m2/s2 against 7e-5 with configs/hydrostatic.yaml). This is why the
    shipped tank config corrects the gradient (README, 'Resting tank')."""
    plain = dict(HYDRO_COARSE, **{"stabilisation.gradient_correction": False, "pressure.surface_depth": 0.0})
    res, ds = run(plain, tmp_path, name="plain.nc", config=_cfg("hydrostatic.yaml"))
    assert res.status == "completed"
    err_plain = float(ds.bed_pressure[-1]) / (1000 * 9.81 * 0.3) - 1
    res, dc = run(HYDRO_COARSE, tmp_path, name="corrected.nc", config=_cfg("hydrostatic.yaml"))
    err_corr = float(dc.bed_pressure[-1]) / (1000 * 9.81 * 0.3) - 1
    assert err_plain < -0.03 < err_corr, (err_plain, err_corr)
    assert float(ds.kinetic_energy.max()) > 2 * float(dc.kinetic_energy.max())


@pytest.mark.validation
def test_hydrostatic_2d_bounded_and_converging(tmp_path):
    """What configs/hydrostatic.yaml holds at rest (1 s): no particle through a wall, the
    fluid stays nearly at rest (mean specific kinetic energy below 1e-3 m2/s2, i.e.
    speeds around 1 % of sqrt(2 g H)), the surface flat to one spacing, and at the
    config's own spacing (0.01 m) the bed pressure within 3 % (measured -0.7 %)."""
    res, ds = run(dict(HYDRO_COARSE, **{"scene.spacing": 0.01}), tmp_path, config=_cfg("hydrostatic.yaml"))
    assert res.status == "completed"
    assert float(ds.kinetic_energy.max()) < 1e-3
    assert float(ds.surface_max[-1] - ds.surface_min[-1]) <= 2 * 0.01
    assert abs(float(ds.bed_pressure[-1]) / (1000 * 9.81 * 0.3) - 1) <= 0.03


@pytest.mark.validation
def test_hydrostatic_3d_coarse(tmp_path):
    res, ds = run({"scene.dim": 3, "scene.tank_width": 0.1, "scene.tank_length": 0.1, "scene.tank_height": 0.15,
                   "scene.water_depth": 0.1, "scene.spacing": 0.01, "time.end": 0.3, "output.every": 0.05},
                  tmp_path, config=_cfg("hydrostatic.yaml"))
    _check_rest(ds)


@pytest.mark.validation
@pytest.mark.slow
def test_hydrostatic_2d_fine(tmp_path):
    res, ds = run({"time.end": 1.0, "output.every": 0.05}, tmp_path, config=_cfg("hydrostatic.yaml"))
    _check_rest(ds)


def _cfg(name):
    from pathlib import Path

    return Path(__file__).resolve().parents[1] / "configs" / name


@pytest.mark.validation
@pytest.mark.parametrize("kernel", __import__("mpsframe.plugins", fromlist=["x"]).get_registry().names("kernel"))
def test_every_kernel_runs_dam_break_to_T10(kernel, tmp_path):
    """Every registered kernel runs the dam break to T = 10 (past the impact on the far
    wall) at 10 particles across, with the default settings, without a failure."""
    res, ds = run({"kernel.name": kernel, "scene.spacing": A / 10, "time.end": 0.54, "output.every": 0.05}, tmp_path)
    assert res.status == "completed", res.status
