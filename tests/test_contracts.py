"""Contract tests: every registered component of every kind, built-in or third-party.

The cases are generated from the registry (:func:`mpsframe.plugins.get_registry`),
so a new component, e.g. the kernel of the installed plugin mpsframe-wendland, is
tested without a test of its own. Each component declares a small example
(the class attribute ``example_config``, a nested dict merged over the default
dam break made tiny by ``BASE_OVERRIDES`` below; for a kernel, which is a :class:`~mpsframe.kernels.Kernel`
object, the example ``{"kernel": {"name": ...}}`` is generated here). For each
component but the metrics:

- the example builds through :func:`mpsframe.config.validate_config`, the
  component is in the run (``sim.components``, or ``sim.kernel``), the run
  completes, and every variable that the run's components declare (per particle,
  all of them chosen; per step; per frame, with its coordinates; time series,
  with their time coordinates) is in the file with a ``units`` attribute
  (flags: ``flag_values`` and ``flag_meanings``; names need none);
- a run stopped at frame 1 and restarted from it (``Simulation.from_restart``,
  into a new file) ends bit for bit where the uninterrupted run ends (one numba
  thread, restart from the file's last complete frame: see tests/test_restart.py):
  positions, velocities, pressures, kinds, time, step and dt at every frame from
  the restart frame on, every per-frame sample and per-step statistic of the
  components (wall-clock timings excepted), and every time series from the
  restart on;
- an unknown key in its config section is exit 2 with one line naming the dotted key.

Metrics score a stored result instead: the run of their ``example_config``, made
once per session. Every component's ``Params`` forbids unknown keys, and the
parametrisation covers every registered name of every kind.

The core's own declarations are held to the same rules: the per-step variables of
the fractional step have units, and the scene is a component of the run.
"""

from __future__ import annotations

import copy
import json
import math

import netCDF4
import numpy as np
import pytest
import yaml
from pydantic import ValidationError

from mpsframe.cli import main
from mpsframe.config import default_raw, particle_variable_names, validate_config
from mpsframe.plugins import KINDS, get_registry
from mpsframe.simulation import Simulation
from mpsframe.io.reader import load_output

#: the tiny default dam break every example is merged over: 10 particles across the
#: column (832 particles), two frames of 0.002 s (27 steps each)
BASE_OVERRIDES = {"scene": {"spacing": 0.05715 / 10}, "time": {"end": 0.004},
                  "output": {"every": 0.002, "progress": False}}
BOGUS = "contract_bogus_key"

#: (kind, name) -> reason, for a component that cannot run in a tiny example (none at present)
CANNOT_RUN_TINY: dict = {}

# ---------------------------------------------------------------------------- examples
def merged(base: dict, over: dict) -> dict:
    """``over`` merged into a copy of ``base``: mappings recursively, everything else (lists too) replaced."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merged(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def base_raw() -> dict:
    return merged(default_raw(), BASE_OVERRIDES)


def example_of(kind: str, comp) -> dict:
    """The component's example (kernels: generated from the name)."""
    if kind == "kernel":
        return {"kernel": {"name": comp.name}}
    return comp.example_config


def example_raw(kind: str, comp) -> dict:
    return merged(base_raw(), example_of(kind, comp))


def _list_section(key, comp, raw):
    names = [item.get("name") for item in raw.get(key) or [] if isinstance(item, dict)]
    assert comp.name in names, f"the example_config of {comp.name!r} must list it in {key}: given {raw.get(key)}"
    return f"{key}.{names.index(comp.name)}"


#: kind -> the dotted config section of a component's keys, given the component and its example
SECTIONS = {
    "kernel": lambda comp, raw: "kernel",
    "pressure": lambda comp, raw: "pressure",
    "viscosity": lambda comp, raw: "viscosity",
    "turbulence": lambda comp, raw: "turbulence",
    "gradient": lambda comp, raw: "stabilisation",  # the gradient forms take their keys from stabilisation.*
    "boundary": lambda comp, raw: f"boundaries.{comp.name}",
    "scene": lambda comp, raw: "scene",
    "probe": lambda comp, raw: _list_section("probes", comp, raw),
    "stabiliser": lambda comp, raw: _list_section("stabilisers", comp, raw),
    "metric": lambda comp, raw: "study.metrics.0",  # a study file's metrics: entry
}


def in_run(sim, kind: str, comp) -> bool:
    """Whether the component ``comp`` of ``kind`` is part of the run ``sim``."""
    if kind == "kernel":
        return sim.kernel is comp
    if kind == "scene":  # not in sim.components: see test_scene_is_a_component_of_the_run
        return sim.config.scene.name == comp.name
    return any(label.split(" ", 1)[0] == kind and type(c) is comp for label, c in sim.components)


# ---------------------------------------------------------------------------- cases
_REG = get_registry()
ALL = [(kind, name) for kind in KINDS for name in _REG.names(kind)]
RUN = [case for case in ALL if case[0] != "metric"]


def _id(case):
    return f"{case[0]}-{case[1]}"


def _params(cases):
    return [pytest.param(*case, id=_id(case)) for case in cases]


def test_parametrisation_covers_every_registered_component():
    """Every kind has a section rule here and at least one component; the cases are
    exactly the registered names (a plugin registering later, or a kind added to
    KINDS without contract handling, fails here); every component but the kernels
    declares a non-empty example_config."""
    reg = get_registry()
    assert set(SECTIONS) == set(KINDS), f"kinds without contract handling: {sorted(set(KINDS) - set(SECTIONS))}"
    for kind in KINDS:
        assert reg.names(kind), f"no registered {kind} component to test the contract on"
        assert sorted(n for k, n in ALL if k == kind) == reg.names(kind), f"{kind}: cases differ from the registry"
    assert sorted(RUN + [c for c in ALL if c[0] == "metric"]) == sorted(ALL)  # metrics score a stored result
    missing = [f"{k} {e.name} ({e.origin})" for k in KINDS if k != "kernel" for e in reg.entries(k)
               if not isinstance(e.component.example_config, dict) or not e.component.example_config]
    assert not missing, f"components without an example_config: {', '.join(missing)}"


@pytest.mark.parametrize("kind, name", _params(ALL))
def test_params_reject_unknown_keys(kind, name):
    params = get_registry().get(kind, name).Params
    assert params.model_config.get("extra") == "forbid", f"{kind} {name}: Params must set extra='forbid'"
    with pytest.raises(ValidationError) as exc:
        params.model_validate({BOGUS: 1})
    assert any(e["type"] == "extra_forbidden" and tuple(e["loc"]) == (BOGUS,) for e in exc.value.errors())


# ---------------------------------------------------------------------------- run, output, restart
def _has_units(v) -> bool:
    attrs = set(v.ncattrs())
    return "units" in attrs or {"flag_values", "flag_meanings"} <= attrs


def _check_declared_variables(sim, cfg, ds) -> None:
    """Every variable the run's components declare is in ``ds``, with units (or flags)."""
    problems, declared = [], []
    for label, comp in sim.components:
        for v in comp.particle_variables:
            declared.append((label, "particle", v.name, ("time", "particle") + tuple(v.dims)))
            if v.name not in sim.output_variables:
                problems.append(f"{label}: particle variable {v.name!r} is not written although output.variables "
                                f"names every declared one ({cfg.output.variables})")
        for v in comp.step_variables(sim):
            declared.append((label, "step", v.name, ("time",)))
        for v in comp.frame_variables(sim):
            declared.append((label, "frame", v.name, ("time",) + tuple(v.dims)))
            declared += [(label, "coordinate", dim, (dim,)) for dim in v.coords]
        for v in comp.series_variables(sim):
            declared.append((label, "series", v.name, (v.series,) + tuple(v.dims)))
            declared.append((label, "series time", v.series, (v.series,)))
            for name, spec in v.coords.items():  # names (strings) need no units
                dims = (name,) if len(spec) == 2 else tuple(spec[0])
                if np.asarray(spec[-2]).dtype.kind in "USO":
                    if name not in ds.variables or ds[name].dimensions != dims:
                        problems.append(f"{label}: series coordinate {name!r} with dims {dims} is not in the file")
                else:
                    declared.append((label, "series coordinate", name, dims))
    for name in cfg.output.variables:
        if name not in ds.variables:
            problems.append(f"output.variables chose {name!r}, which is not in the file")
    for label, scope, name, dims in declared:
        if name not in ds.variables:
            problems.append(f"{label}: {scope} variable {name!r} is not in the file")
            continue
        v = ds[name]
        if v.dimensions != dims:
            problems.append(f"{label}: {scope} variable {name!r} has dims {v.dimensions}, expected {dims}")
        if not _has_units(v):
            problems.append(f"{label}: {scope} variable {name!r} has no units attribute (nor flag_values and "
                            f"flag_meanings): {dict((a, v.getncattr(a)) for a in v.ncattrs())}")
    assert not problems, "\n".join(problems)


#: the state a restart must reproduce exactly, at every frame from the restart frame on
STATE = ("time", "step", "dt", "dt_limit", "position", "velocity", "pressure", "kind")


def _frames(path, names) -> dict:
    """Every frame of each variable, rows the writer left unwritten (equal to frame 0) filled in."""
    from mpsframe.io.reader import frame_values

    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        return {v: np.array([frame_values(ds[v], f) for f in range(len(ds.dimensions["time"]))]) for v in names}


def _compared_outputs(sim):
    """(per-frame samples, per-step statistics) of the run's components that a restart
    must reproduce: every per-frame variable; every per-step one but the core's
    (in STATE) and wall-clock timings (long_name "wall time ...")."""
    frame = [v.name for _, c in sim.components for v in c.frame_variables(sim)]
    step = [v.name for _, c in sim.components for v in c.step_variables(sim)
            if v.name not in STATE and "wall time" not in v.long_name]
    return frame, step


@pytest.mark.parametrize("kind, name", _params(RUN))
def test_component_runs_writes_its_variables_and_restarts_exactly(kind, name, tmp_path):
    if (kind, name) in CANNOT_RUN_TINY:
        pytest.skip(CANNOT_RUN_TINY[(kind, name)])
    comp = get_registry().get(kind, name)
    raw = example_raw(kind, comp)
    # write every per-particle variable that the chosen components declare
    raw["output"]["variables"] = particle_variable_names(validate_config(raw))
    cfg = validate_config(raw)
    every, end = cfg.output.every, cfg.time.end
    assert end >= 2.0 * every * (1 - 1e-9), f"the example must run two frames or more: time.end {end}, output.every {every}"

    sim = Simulation(cfg)
    assert in_run(sim, kind, comp), f"{kind} {name} is not in the run: {[label for label, _ in sim.components]}"
    full = tmp_path / "full.nc"
    res = sim.run(path=full, progress=False)
    assert res.status == "completed", res.status
    with netCDF4.Dataset(full) as ds:
        assert ds.getncattr("status") == "completed"
        assert len(ds.dimensions["time"]) >= 3
        _check_declared_variables(sim, cfg, ds)

    # the same run stopped at frame 1, then continued from that frame into a new file
    part = tmp_path / "part.nc"
    res = Simulation(validate_config(merged(raw, {"time": {"end": every}}))).run(path=part, progress=False)
    assert res.status == "completed", res.status
    from mpsframe.io.restart import complete_frames

    with netCDF4.Dataset(part) as ds:  # (rows equal to frame 0 are left unwritten: the frame marker tells)
        masked = [v.name for v in ds.variables.values() if v.dimensions[:1] == ("time",) and np.ma.is_masked(v[1])
                  and "unwritten_rows" not in v.ncattrs()]
        assert complete_frames(ds) == 2, f"frame 1 of {part.name} is not marked complete"
    assert not masked, f"frame 1 of {part.name} is incomplete: {masked}"
    rsim = Simulation.from_restart(cfg, part, frame=1)
    assert rsim.restart_info.frame == 1
    cont = tmp_path / "cont.nc"
    res = rsim.run(path=cont, progress=False)
    assert res.status == "completed", res.status

    frame_vars, step_vars = _compared_outputs(sim)
    names = STATE + tuple(frame_vars) + tuple(step_vars)
    a, b = _frames(full, names), _frames(cont, names)
    # the continuation's frame 0 is the restart frame (frame 1 of the uninterrupted run), then the frames after it
    for var in ("position", "velocity", "pressure", "kind"):
        np.testing.assert_array_equal(b[var][-1], a[var][-1], err_msg=f"{var} of the last frame after the restart")
    for var in STATE + tuple(frame_vars):
        np.testing.assert_array_equal(b[var], a[var][1:], err_msg=f"{var} after the restart")
    for var in step_vars:  # statistics since the previous frame: none at the restart frame itself
        np.testing.assert_array_equal(b[var][1:], a[var][2:], err_msg=f"{var} after the restart")
    # time series: the continuation holds the samples the uninterrupted run took after the restart frame
    t_restart = float(a["time"][1])
    full_ds, cont_ds = load_output(full), load_output(cont)
    for series in dict.fromkeys(v.series for _, c in sim.components for v in c.series_variables(sim)):
        after = full_ds[series].values > t_restart
        assert after.any(), f"series {series}: no sample after the restart frame"
        np.testing.assert_array_equal(cont_ds[series].values, full_ds[series].values[after], err_msg=f"{series} after the restart")
        for v in [v for _, c in sim.components for v in c.series_variables(sim) if v.series == series]:
            np.testing.assert_array_equal(cont_ds[v.name].values, full_ds[v.name].values[after],
                                          err_msg=f"{v.name} after the restart")


def test_core_step_variables_declare_units():
    from mpsframe.fractional_step import FractionalStep

    bad = [v.name for v in FractionalStep(None, None).step_variables(None)
           if v.units is None and not {"flag_values", "flag_meanings"} <= set(v.attrs)]
    assert not bad, f"declared without units or flags: {bad}"


@pytest.mark.parametrize("name", _REG.names("scene"))
def test_scene_is_a_component_of_the_run(name):
    comp = get_registry().get("scene", name)
    sim = Simulation(validate_config(example_raw("scene", comp)))
    assert any(type(c) is comp for _, c in sim.components), [label for label, _ in sim.components]


# ---------------------------------------------------------------------------- unknown keys
def _set_path(raw: dict, dotted: str, value) -> None:
    """Set ``dotted`` in ``raw`` (mappings created, list entries by index)."""
    cur = raw
    parts = dotted.split(".")
    for p in parts[:-1]:
        if isinstance(cur, list):
            cur = cur[int(p)]
        else:
            if not isinstance(cur.get(p), (dict, list)):
                cur[p] = {}
            cur = cur[p]
    cur[parts[-1]] = value


def _one_line_naming(err: str, prefix: str, key: str) -> None:
    assert err.count("\n") == 1 and err.endswith("\n"), f"not one line: {err!r}"
    assert err.startswith(prefix) and key in err, f"does not name {key}: {err!r}"


@pytest.mark.parametrize("kind, name", _params(ALL))
def test_unknown_key_in_the_config_file_is_exit_2(kind, name, tmp_path, capsys):
    """The unknown key written into the component's section of the file (metrics: of a study file)."""
    comp = get_registry().get(kind, name)
    raw = example_raw(kind, comp)
    key = f"{SECTIONS[kind](comp, raw)}.{BOGUS}"
    path = tmp_path / "contract.yaml"
    if kind == "metric":
        study = {"base": raw, "metrics": [{"name": name, BOGUS: 1}], "results": str(tmp_path / "results.nc")}
        path.write_text(yaml.safe_dump(study))
        rc, prefix = main(["study", str(path), "--list"]), "mpsframe: invalid study: "
    else:
        _set_path(raw, key, 1)
        path.write_text(yaml.safe_dump(raw))
        rc, prefix = main(["run", str(path), "--explain", "-q"]), "mpsframe: invalid config: "
    captured = capsys.readouterr()
    assert rc == 2, captured
    _one_line_naming(captured.err, prefix, key)


@pytest.mark.parametrize("kind, name", _params(RUN))
def test_unknown_key_set_on_the_command_line_is_exit_2(kind, name, tmp_path, capsys):
    """``mpsframe run EXAMPLE.yaml --set <section>.<bogus>=1``."""
    comp = get_registry().get(kind, name)
    raw = example_raw(kind, comp)
    key = f"{SECTIONS[kind](comp, raw)}.{BOGUS}"
    path = tmp_path / "contract.yaml"
    path.write_text(yaml.safe_dump(raw))
    rc = main(["run", str(path), "--set", f"{key}=1", "--explain", "-q"])
    captured = capsys.readouterr()
    assert rc == 2, captured
    _one_line_naming(captured.err, "mpsframe: invalid config: ", key)


# ---------------------------------------------------------------------------- metrics
@pytest.fixture(scope="session")
def stored_result(tmp_path_factory):
    """The output file of a run config, run once per session (metrics sharing an example share the run)."""
    cache = {}

    def get(raw):
        key = json.dumps(raw, sort_keys=True)
        if key not in cache:
            path = tmp_path_factory.mktemp("stored") / "result.nc"
            res = Simulation(validate_config(raw)).run(path=path, progress=False)
            assert res.status == "completed", res.status
            cache[key] = path
        return cache[key]

    return get


@pytest.mark.parametrize("name", _REG.names("metric"))
def test_metric_scores_a_stored_result(name, stored_result):

    from mpsframe.analysis.metric_plugins import evaluate_metrics, outcome_from_file

    cls = get_registry().get("metric", name)
    if ("metric", name) in CANNOT_RUN_TINY:
        pytest.skip(CANNOT_RUN_TINY[("metric", name)])
    assert cls.outputs, f"metric {name} declares no outputs"
    for var, meta in cls.outputs.items():
        assert "units" in meta, f"metric {name}: output {var} declares no units"
    ds = load_output(stored_result(example_raw("metric", cls)))
    metric = cls()
    values = metric.compute(ds, outcome_from_file(ds))
    assert set(values) == set(cls.outputs)
    bad = {k: v for k, v in values.items() if not (isinstance(v, (int, float)) and math.isfinite(v))}
    assert not bad, f"metric {name}: not finite numbers: {bad}"
    # as a study evaluates it: the same values, no note
    again, notes = evaluate_metrics([cls()], ds, outcome_from_file(ds))
    assert not notes and again == {k: float(v) for k, v in values.items()}
