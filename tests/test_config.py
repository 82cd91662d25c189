"""Config loading, dotted overrides, one-line errors, schema."""

import json
from pathlib import Path

import pytest

from mpsframe.config import ConfigError, default_raw, json_schema, load_config, validate_config

ROOT = Path(__file__).resolve().parents[1]


def test_default_equals_shipped_dam_break_config():
    a = load_config(None).model_dump()
    b = load_config(ROOT / "configs" / "dam_break_wc.yaml").model_dump()
    a["output"]["path"] = b["output"]["path"]
    assert a == b


@pytest.mark.parametrize(
    "key,value",
    [("scene.spacing", 0.005715), ("scene.column_width", 0.1143), ("fluid.density", 998.0),
     ("fluid.gravity", 9.8), ("viscosity.mu", 2e-3), ("kernel.re", 2.5), ("kernel.re_laplacian", 3.5),
     ("pressure.sound_speed", 30.0), ("pressure.gamma", 7.0), ("time.end", 0.1), ("time.courant", 0.1),
     ("output.path", "x.nc"), ("output.every", 0.02)],
)
def test_contract_dotted_keys_override(key, value):
    cfg = load_config(None, [(key, value)])
    obj = cfg
    for part in key.split("."):
        obj = getattr(obj, part)
    assert obj == value


def test_set_strings_are_parsed_as_yaml():
    cfg = load_config(None, ["time.end=0.25", "kernel.name=quadratic", "output.progress=false"])
    assert cfg.time.end == 0.25 and cfg.kernel.name == "quadratic" and cfg.output.progress is False


@pytest.mark.parametrize(
    "override,expect",
    [
        (("kernel.name", "nope"), ["kernel.name", '"nope"', "spiky", "quadratic"]),
        (("viscosity.tau_B", 3.0), ["viscosity.tau_B", "unknown key", "allowed here: ", "model", "mu"]),
        (("time.bogus", 1), ["time.bogus", "allowed here: courant, dt_max, end"]),
        (("stabilisation.collision.foo", 1), ["stabilisation.collision.foo", "distance, enabled, restitution"]),
        (("kernel.re", 0.5), ["kernel.re", "0.5", "greater than 1"]),
        (("time.courant", "fast"), ["time.courant", '"fast"']),
        (("stabilisation.gradient", "magic"), ["stabilisation.gradient", "symmetric"]),
        (("pressure.solver", "bogus"), ["pressure.solver", "eos"]),
        (("scene.name", "moon"), ["scene.name", "dam_break", "hydrostatic"]),
        (("nonsense", 1), ["nonsense", "unknown key", "scene", "time"]),
    ],
)
def test_errors_name_key_value_and_allowed(override, expect):
    with pytest.raises(ConfigError) as exc:
        load_config(None, [override])
    msg = str(exc.value)
    assert "\n" not in msg
    for part in expect:
        assert part in msg, msg


def test_key_of_another_solver_lists_the_chosen_solvers_keys():
    """A solver-specific key given flat (not in its pressure.eos subsection) when --set switches
    the solver: exit-2 message names the key and lists what the chosen solver takes."""
    with pytest.raises(ConfigError) as exc:
        load_config(None, [("pressure.gamma", 7.0), ("pressure.solver", "ppe")])
    msg = str(exc.value)
    assert msg.startswith("pressure.gamma: given 7.0; unknown key; allowed here:"), msg
    assert "relaxation" in msg and "tolerance" in msg


def test_missing_required_field():
    raw = {"scene": {"name": "hydrostatic", "spacing": 0.01, "tank_length": 0.4, "tank_height": 0.4}}
    raw["scene"].pop("spacing")
    cfg = validate_config(raw)  # spacing has a default for hydrostatic
    assert cfg.scene.spacing == 0.01
    raw = {"scene": {"name": "hydrostatic", "dim": 3}}
    with pytest.raises(ConfigError, match="tank_width"):
        validate_config(raw)


def test_schema_lists_every_component():
    text = json.dumps(json_schema())
    for name in ("spiky", "eos", "newtonian", "none", "dam_break", "hydrostatic", "wall"):
        assert name in text


def test_time_end_zero_is_valid():
    assert load_config(None, [("time.end", 0)]).time.end == 0
