"""A scene pays only for what it declares."""

import numpy as np

from mpsframe.config import load_config
from mpsframe.simulation import Simulation


def _sim(**over):
    cfg = load_config(None, list(over.items()) + [("output.progress", False), ("scene.spacing", 0.005715)])
    return Simulation(cfg)


def test_inviscid_run_never_calls_viscous_pass(tmp_path):
    raw_over = {"viscosity": {"model": "none"}}
    from mpsframe.config import default_raw, validate_config

    raw = default_raw()
    raw.update(raw_over)
    raw["scene"]["spacing"] = 0.005715
    raw["time"]["end"] = 0.01
    cfg = validate_config(raw)
    sim = Simulation(cfg)
    sim.run(path=tmp_path / "inv.nc", progress=False)
    assert sim.steps > 0
    assert "forces" in sim.plan.stages() and all(f.owner != "viscosity none" for f in sim.plan.functions)


def test_viscous_run_calls_viscous_pass(tmp_path, monkeypatch):
    sim = _sim(**{"time.end": 0.005})
    calls = []
    fused = sim.viscosity.loops.viscous_artificial_acceleration
    monkeypatch.setattr(sim.viscosity.loops, "viscous_artificial_acceleration", lambda *a: (calls.append(1), fused(*a)))
    sim.run(path=tmp_path / "v.nc", progress=False)
    assert len(calls) == sim.steps


def test_no_optional_arrays_for_newtonian_2d():
    sim = _sim()
    assert sim.state.extra == {}
    assert sim.state.position.shape[1] == 2
    assert sim.gradient.name == "difference"  # p_hat is computed inside the gradient pass
