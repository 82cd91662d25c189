"""The shipped Lobovsky et al. (2014) dam break with its wall pressure sensors.

Default run: a coarse variant (H / spacing = 20, to the impact) of both shipped configs. On
request (``--runslow``): the shipped H / spacing = 50 runs to t* = 7 against the figures of
docs/impact_pressure.md.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mpsframe.analysis.impact import impact_time, lobovsky_series, lobovsky_table
from mpsframe.cli import main
from mpsframe.io.reader import load_output

ROOT = Path(__file__).resolve().parents[1]
H, G = 0.3, 9.81


def _run(config, tmp_path, *sets):
    out = tmp_path / f"{config}.nc"
    args = ["run", str(ROOT / "configs" / f"{config}.yaml"), "--out", str(out), "-q"]
    for s in sets:
        args += ["--set", s]
    assert main(args) == 0
    return load_output(out)


@pytest.mark.parametrize("config", ["lobovsky_wc", "lobovsky_ppe"])
def test_coarse_lobovsky_sees_the_impact_at_sensor_1(config, tmp_path):
    """H/20 to t* = 3.3: the surge reaches the downstream wall; sensor 1 (z = 3 mm) sees the
    impact near the measured t* = 2.43 (late at this spacing: within 2.3-3.1), sensors above it later."""
    t_end = 3.3 / math.sqrt(G / H)
    ds = _run(config, tmp_path, "scene.spacing=0.015", f"time.end={t_end}", "output.every=0.05")
    series = lobovsky_series(ds)
    assert set(series) == {"1", "3", "4"}
    t1 = impact_time(*series["1"], 0.5)
    assert 2.3 < t1 < 3.1, t1
    t4 = impact_time(*series["4"], 0.05)
    assert t4 >= t1 - 1e-9
    t, p = series["1"]
    assert np.all(np.diff(t) > 0) and np.all(p[t < 2.0] == 0.0)  # dry before the surge arrives
    assert ds["wall_pressure"].attrs["units"] == "Pa"


@pytest.mark.slow
@pytest.mark.parametrize("config", ["lobovsky_wc", "lobovsky_ppe"])
def test_lobovsky_h50_against_the_experiment(config, tmp_path):
    """The shipped H/50 runs (docs/impact_pressure.md: impact +0.21 / +0.19 t* late, mean p* at
    sensor 1 13 % low) stay where the docs say they are."""
    ds = _run(config, tmp_path)
    exp, row = lobovsky_table({"run": ds})
    assert 0.0 < row["impact_dt_star"] < 0.3
    assert abs(row["mean_1_rel_error"]) < 0.2
    assert abs(row["mean_3_rel_error"]) < 0.35
