"""Swapping the pressure solver with ``--set pressure.solver=...`` on every shipped config.

The ``pressure`` section (mpsframe.config_sections): shared keys flat (beta,
surface_asymmetry, surface_depth, clip_negative), each solver's own keys in
``pressure.eos:`` / ``pressure.ppe:``, read only when that solver is chosen. So every
shipped config validates with the other solver, and runs a few steps with it, except
the open-boundary configs with the ppe solver, which refuses inflow/outflow (exit 2,
the reason in the message: the ghost rows of the open boundaries are outside its
Poisson system, so the outflow's known pressure would not be imposed).
"""

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from mpsframe.cli import main
from mpsframe.config import ConfigError, load_config, validate_config
from mpsframe.io.reader import open_output

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))
#: scenes that add inflow and outflow handlers: the ppe solver refuses them
OPEN_SCENES = ("open_channel", "ice_sheet")
OPEN_REASON = "does not support open boundaries"
#: a few steps, small output
FEW_STEPS = {"time.end": 0.002, "time.max_steps": 3, "output.every": 0.001, "output.variables": "[position,pressure,kind]"}


def _raw(path):
    return yaml.safe_load(path.read_text())


def _other(raw):
    return "ppe" if (raw.get("pressure") or {}).get("solver", "eos") == "eos" else "eos"


def _run(args):
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        rc = main(["run", *args, "-q"])
    return rc, err.getvalue()


def test_the_shipped_configs_use_the_layout():
    """No shipped config gives a solver's own key flat (they go in pressure.eos / pressure.ppe)."""
    from mpsframe.plugins import get_registry
    from mpsframe.config_sections import SHARED, own_keys

    reg = get_registry()
    own = {k for n in reg.names("pressure") for k in own_keys(reg.get("pressure", n).Params)}
    for path in CONFIGS:
        flat = set((_raw(path).get("pressure") or {})) - {"solver", *reg.names("pressure"), *SHARED}
        assert not (flat & own), f"{path.name}: solver-specific keys given flat: {sorted(flat & own)}"


@pytest.mark.parametrize("path", CONFIGS, ids=[p.stem for p in CONFIGS])
def test_every_shipped_config_swaps_solver(path, tmp_path):
    raw = _raw(path)
    other = _other(raw)
    cfg = load_config(path, [("pressure.solver", other)])  # validates with the other solver
    assert cfg.pressure.solver == other
    out = tmp_path / "swap.nc"
    sets = [f"{k}={v}" for k, v in {"pressure.solver": other, **FEW_STEPS}.items()]
    rc, err = _run([str(path), *[a for s in sets for a in ("--set", s)], "--out", str(out)])
    if other == "ppe" and raw["scene"]["name"] in OPEN_SCENES:
        # documented limitation (PPESolver._refuse_open_boundaries): exit 2, one line with the reason
        assert rc == 2, err
        line = err.strip()
        assert "\n" not in line and 'pressure.solver: given "ppe"' in line and OPEN_REASON in line, line
        assert "outflow" in line or "inflow" in line
        return
    assert rc == 0, err
    with open_output(out) as ds:
        assert ds.attrs["status"] == "completed"
        resolved = json.loads(ds.attrs["config"])
    # the resolved config stays flat: the chosen solver's keys, no subsections
    assert resolved["pressure"]["solver"] == other
    assert not {"eos", "ppe"} & set(resolved["pressure"])
    for key, value in ((raw.get("pressure") or {}).get(other) or {}).items():
        assert resolved["pressure"][key] == value


def test_the_open_boundary_configs_are_the_ones_refused():
    """The list the swap test treats as refused: the configs whose scene has inflow/outflow."""
    refused = {p.stem for p in CONFIGS if _raw(p)["scene"]["name"] in OPEN_SCENES}
    assert refused == {"ice_sheet", "ice_sheet_fine", "ice_sheet_short", "laminar_channel", "open_channel",
                       "open_channel_coarse"}
    assert all("inflow" in (_raw(ROOT / "configs" / f"{n}.yaml").get("boundaries") or {}) for n in refused)


# ---------------------------------------------------------------------------
# the layout of the pressure section
# ---------------------------------------------------------------------------
BOTH = {"beta": 0.95, "surface_depth": 0.5,
        "eos": {"gamma": 5.0, "sound_speed_factor": 12.0},
        "ppe": {"relaxation": 0.4, "tolerance": 1e-6, "gravity_dt": 0.02}}


@pytest.mark.parametrize("solver", ["eos", "ppe"])
def test_chosen_subsection_is_read_the_other_ignored(solver):
    p = validate_config({"pressure": {"solver": solver, **BOTH}}).pressure
    assert p.solver == solver and p.beta == 0.95 and p.surface_depth == 0.5
    for key, value in BOTH[solver].items():
        assert getattr(p, key) == value
    other = "ppe" if solver == "eos" else "eos"
    assert not any(hasattr(p, key) for key in BOTH[other])


def test_subsection_and_flat_keys_resolve_the_same():
    """Backward compatibility: a solver's own keys flat, as before the subsections."""
    for solver in ("eos", "ppe"):
        nested = validate_config({"pressure": {"solver": solver, **BOTH}}).model_dump()
        flat = validate_config({"pressure": {"solver": solver, "beta": 0.95, "surface_depth": 0.5, **BOTH[solver]}}).model_dump()
        assert nested == flat


def test_each_solver_keeps_its_own_default_when_unset():
    assert validate_config({"pressure": {"solver": "eos"}}).pressure.beta == 0.96
    assert validate_config({"pressure": {"solver": "ppe"}}).pressure.beta == 0.97
    assert load_config(ROOT / "configs" / "dam_break_wc.yaml", [("pressure.solver", "ppe")]).pressure.beta == 0.97
    assert load_config(ROOT / "configs" / "hydrostatic_ppe.yaml", [("pressure.solver", "eos")]).pressure.beta == 0.96
    # a shared key given in the config applies to the swapped solver too
    assert load_config(ROOT / "configs" / "hydrostatic.yaml", [("pressure.solver", "ppe")]).pressure.surface_depth == 0.5


@pytest.mark.parametrize("pressure, start", [
    ({"solver": "eos", "ppe": {"tolerancee": 1e-6}}, "pressure.ppe.tolerancee: given 1e-06; unknown key; allowed here: amg_rebuild_ratio, cg_backend,"),
    ({"solver": "eos", "ppe": {"tolerance": 2}}, "pressure.ppe.tolerance: given 2; "),
    ({"solver": "ppe", "eos": {"number_density": "magic"}}, 'pressure.eos.number_density: given "magic"; '),
    ({"solver": "ppe", "eos": {"beta": 0.9}}, "pressure.eos.beta: given 0.9; shared by the pressure solvers: give it flat, as pressure.beta"),
    ({"solver": "eos", "gamma": 3.0, "eos": {"gamma": 5.0}}, "pressure.eos.gamma: given 5.0; also given flat as pressure.gamma (3.0): give it once"),
    ({"solver": "ppe", "ppe": 3}, "pressure.ppe: given 3; expected a mapping"),
    ({"solver": "ppe", "gamma": 7.0}, "pressure.gamma: given 7.0; unknown key; allowed here: "),
    ({"solver": "eos", "tolerance": 1e-6}, "pressure.tolerance: given 1e-06; unknown key; allowed here: "),
])
def test_layout_errors_are_one_line_naming_the_key(pressure, start):
    with pytest.raises(ConfigError) as exc:
        validate_config({"pressure": pressure})
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(start), msg


def test_flat_key_of_the_other_solver_says_where_it_goes():
    with pytest.raises(ConfigError) as exc:
        validate_config({"pressure": {"solver": "ppe", "gamma": 7.0}})
    msg = str(exc.value)
    assert "relaxation" in msg and "tolerance" in msg and "eos" in msg and "ppe" in msg  # allowed keys, subsections
    assert msg.endswith("(gamma is a setting of the eos solver: give it as pressure.eos.gamma, read only when pressure.solver is eos)")


def test_flat_and_subsection_key_is_exit_2(tmp_path, capsys):
    raw = _raw(ROOT / "configs" / "dam_break_wc.yaml")
    raw["pressure"]["gamma"] = 7.0  # also in pressure.eos
    cfg = tmp_path / "both.yaml"
    cfg.write_text(yaml.safe_dump(raw))
    assert main(["run", str(cfg), "-q", "--set", "time.end=0"]) == 2
    assert "pressure.eos.gamma: given 7.0; also given flat as pressure.gamma" in capsys.readouterr().err


def test_override_of_a_flat_key_replaces_the_subsection_value():
    """--set pressure.gamma=5 (the contract's flat keys) on a config with pressure.eos.gamma:
    the override replaces it (no flat-and-subsection error); likewise the other way round."""
    wc = ROOT / "configs" / "dam_break_wc.yaml"
    assert load_config(wc, ["pressure.gamma=5", "pressure.sound_speed_factor=8"]).pressure.gamma == 5.0
    assert load_config(wc, ["pressure.eos.gamma=5"]).pressure.gamma == 5.0
    assert load_config(None, ["pressure.gamma=6", "pressure.eos.gamma=5"]).pressure.gamma == 5.0
    ppe = ROOT / "configs" / "dam_break_ppe.yaml"
    assert load_config(ppe, ["pressure.tolerance=1e-6"]).pressure.tolerance == 1e-6
    # the other solver's key set flat still is an error
    with pytest.raises(ConfigError, match=r"^pressure\.gamma: given 5; unknown key"):
        load_config(ppe, ["pressure.gamma=5"])


def test_study_axis_on_a_subsection_key():
    """The shipped stability study sweeps pressure.sound_speed_factor over a base that has it in pressure.eos."""
    from mpsframe.study.spec import load_study

    st = load_study(ROOT / "configs" / "studies" / "stability.yaml")
    wc = [c for c in st.cases if c.sweep == "wc"]
    factors = sorted({validate_config(c.raw).pressure.sound_speed_factor for c in wc})
    assert factors == [0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0]


# ---------------------------------------------------------------------------
# surface_depth: the same for both solvers
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("solver", ["eos", "ppe"])
def test_surface_depth_sets_the_surface_pressure_of_both_solvers(solver, tmp_path):
    """Free-surface (ppe: Dirichlet) particles at p = rho |g| surface_depth l0, and it is the
    clipping floor: the smallest fluid pressure of a resting tank is that value (0 by default)."""
    l0, rho, g = 0.02, 1000.0, 9.81
    mins = {}
    for depth in (0.0, 0.5):
        out = tmp_path / f"{depth}.nc"
        sets = {"pressure.solver": solver, "pressure.surface_depth": depth, "scene.spacing": l0,
                "time.end": 0.004, "output.every": 0.002, "output.variables": "[position,pressure,kind]"}
        rc, err = _run([str(ROOT / "configs" / "hydrostatic.yaml"), *[a for k, v in sets.items() for a in ("--set", f"{k}={v}")],
                        "--out", str(out)])
        assert rc == 0, err
        with open_output(out) as ds:
            p = ds.pressure.values[-1][ds.kind.values[-1] == 0]
        mins[depth] = p.min()
        assert np.count_nonzero(p == p.min()) >= 10  # the surface row
    assert mins[0.0] == 0.0
    assert mins[0.5] == pytest.approx(rho * g * 0.5 * l0, rel=1e-12)
