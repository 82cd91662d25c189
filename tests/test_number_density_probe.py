"""The number-density error probe and metric: the prepared tank reads the compression each
solver starts from, and the metric averages the frames."""

import numpy as np

import mpsframe
from mpsframe.analysis.metric_plugins import NumberDensityErrorMetric

TANK = {"scene": {"name": "hydrostatic", "spacing": 0.02, "tank_length": 0.2, "water_depth": 0.1, "tank_height": 0.2},
        "probes": [{"name": "number_density_error"}], "output.path": None, "time.end": 0.02, "output.every": 0.01}


def test_probe_reads_the_prepared_compression_of_each_solver():
    """Frame 0 is the prepared tank: WC-MPS starts from the hydrostatic compression of its
    equation of state, on average about g (H/2) / c0^2 (Tait, linearised), while the
    projection method starts from the lattice (n = n0 up to the wall's discretisation)."""
    import json

    wc = mpsframe.run(None, **TANK)
    c0 = json.loads(wc.attrs["config"])["pressure"]["sound_speed"]
    expected = 9.81 * 0.05 / c0**2
    assert 0.8 * expected < float(wc["number_density_error_mean"][0]) < 1.3 * expected
    ppe = mpsframe.run(None, **dict(TANK, **{"pressure.solver": "ppe"}))
    assert float(ppe["number_density_error_rms"][0]) < 0.05 * expected
    for ds in (wc, ppe):
        rms = ds["number_density_error_rms"].values
        peak = ds["number_density_error_max"].values
        assert np.all(np.isfinite(rms)) and np.all(peak >= rms - 1e-15)


def test_metric_averages_the_frames_after_the_first():
    ds = mpsframe.run(None, **dict(TANK, **{"time.end": 0.05}))
    out = NumberDensityErrorMetric().compute(ds, None)
    rms = ds["number_density_error_rms"].values[1:]
    np.testing.assert_allclose(out["number_density_error_rms"], rms.mean(), rtol=1e-12)
    np.testing.assert_allclose(out["number_density_error_peak"], ds["number_density_error_max"].values[1:].max(),
                               rtol=1e-12)
