"""The scheduler: the step is the plan the components declare, and the core knows no component."""

import ast
from pathlib import Path

import pytest

from mpsframe.cli import main
from mpsframe.components import Params, Stabiliser
from mpsframe.config import load_config
from mpsframe.hookspecs import hookimpl
from mpsframe.plugins import get_registry
from mpsframe.scheduler import Plan
from mpsframe.simulation import Simulation
from mpsframe.stages import STAGES, StageFunction

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "mpsframe"
#: the core: scheduler, run loop and io
CORE = [SRC / "scheduler.py", SRC / "simulation.py", SRC / "io" / "netcdf.py", SRC / "io" / "restart.py"]
TINY = [("scene.spacing", 0.05715 / 10), ("output.progress", False)]


def _calls(path):
    tree = ast.parse(path.read_text())
    return [n for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)]


@pytest.mark.parametrize("path", CORE, ids=lambda p: p.name)
def test_core_probes_no_component(path):
    """No getattr/hasattr/isinstance in the core, and no probing hidden in an except clause."""
    tree = ast.parse(path.read_text())
    probes = [f"line {c.lineno}: {c.func.id}" for c in _calls(path) if c.func.id in ("getattr", "hasattr", "isinstance")]
    assert probes == []
    for node in ast.walk(tree):
        if isinstance(node, ast.ExceptHandler) and node.type is not None:
            names = {n.id for n in ast.walk(node.type) if isinstance(n, ast.Name)}
            assert not names & {"AttributeError", "TypeError"}, f"line {node.lineno}: except {names}"


def test_scheduler_imports_no_component():
    tree = ast.parse((SRC / "scheduler.py").read_text())
    modules = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    modules |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    assert {m for m in modules if m.startswith("mpsframe")} <= {"mpsframe.errors", "mpsframe.stages"}


def _recorded(sim, steps=3):
    """Run ``steps`` steps recording every stage function called, in order."""
    seen = []

    def wrap(f):
        call = f.call

        def recorder(s):
            seen.append((f.stage, f.owner, f.name))
            call(s)
        return recorder

    for f in sim.plan.functions:
        f.call = wrap(f)
    sim.plan = Plan(sim.plan.functions, sim.plan.fused)
    for _ in range(steps):
        dt, sim.dt_limit = sim.compute_dt()
        sim.step(dt)
    return seen


SMALL = {"dam_break_wc.yaml": 0.05715 / 10, "dam_break_ppe.yaml": 0.05715 / 10, "hydrostatic.yaml": 0.02,
         "kaolinite_cv20.yaml": 0.004}


@pytest.mark.parametrize("config", sorted(SMALL))
def test_step_runs_exactly_the_explained_plan(config, capsys):
    over = [("scene.spacing", SMALL[config]), ("output.progress", False)]
    sim = Simulation(load_config(ROOT / "configs" / config, over))
    rows = [(r[0], r[1], r[2]) for r in sim.plan.rows()]
    assert _recorded(sim, 3) == rows * 3
    # the CLI prints the same plan, one line per stage function, and exits 0 without running
    assert main(["run", str(ROOT / "configs" / config), "--explain", "--set", f"scene.spacing={SMALL[config]}"]) == 0
    out = capsys.readouterr().out
    for stage, owner, name in rows:
        assert any(line.split()[0] == stage and owner in line and name in line for line in out.splitlines())
    assert [s for s in STAGES if s in sim.plan.stages()] == sim.plan.stages()  # in stage order


def test_a_stage_nobody_asked_for_does_not_run():
    sim = Simulation(load_config(None, TINY + [("viscosity.model", "none"), ("stabilisation.artificial_viscosity", 0.0)]))
    owners = {f.owner for f in sim.plan.functions}
    assert "viscosity none" not in owners and not any(o.startswith("stabiliser") for o in owners)
    assert "stabilise" not in sim.plan.stages() and "before_step" not in sim.plan.stages()


def test_artificial_viscosity_is_fused_into_the_newtonian_pass_only():
    sim = Simulation(load_config(None, TINY))
    forces = [f for f in sim.plan.functions if f.stage == "forces"]
    assert [f.owner for f in forces] == ["mps step", "viscosity newtonian"]
    assert forces[1].name.endswith("+ artificial_viscosity") and len(sim.plan.fused) == 1
    sim = Simulation(load_config(ROOT / "configs" / "kaolinite_cv20.yaml", [("output.progress", False), ("scene.spacing", 0.004)]))
    owners = [f.owner for f in sim.plan.functions if f.stage == "forces"]
    assert owners[-1].startswith("stabiliser artificial_viscosity") and not sim.plan.fused


class _ReadsVorticity(Stabiliser):
    """A stabiliser that reads a quantity no component writes."""

    name = "reads_vorticity"
    Params = type("VorticityParams", (Params,), {})

    def stage_functions(self, sim):
        return [StageFunction("stabilise", "needs vorticity", lambda s: None, reads=("vorticity",))]


class _Plugin:
    @staticmethod
    @hookimpl
    def mpsframe_register(registry):
        registry.add("stabiliser", _ReadsVorticity)


@pytest.fixture
def vorticity_plugin():
    get_registry().register_plugin(_Plugin, "tests/test_scheduler.py")
    yield
    get_registry(reload=True)


def test_a_read_nobody_writes_is_a_config_error(vorticity_plugin, capsys):
    code = main(["run", "--set", "stabilisers=[{name: reads_vorticity}]", "--set", f"scene.spacing={0.05715 / 10}",
                 "--explain"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert "reads_vorticity" in err and "'vorticity'" in err and "no component" in err


def test_symmetric_gradient_with_correction_is_a_config_error(capsys):
    code = main(["run", "--set", "stabilisation.gradient=symmetric", "--set", "stabilisation.gradient_correction=true",
                 "--explain"])
    err = capsys.readouterr().err
    assert code == 2 and "stabilisation.gradient_correction" in err and "corrected" in err


def test_gradient_forms_and_stabilisers_are_listed(capsys):
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    for name in ("difference", "corrected", "symmetric", "artificial_viscosity", "collision", "shifting"):
        assert f"  {name} " in out
    assert "gradient:" in out and "stabiliser:" in out


def test_old_and_new_stabiliser_keys_choose_the_same_plan():
    old = Simulation(load_config(None, TINY + [("stabilisation.shifting.enabled", True), ("stabilisation.collision.enabled", True)]))
    new = Simulation(load_config(None, TINY + [("stabilisers", [{"name": "collision"}, {"name": "shifting"}])]))
    assert [r[2] for r in old.plan.rows()] == [r[2] for r in new.plan.rows()]
    with pytest.raises(Exception, match="stabilisation.shifting"):
        load_config(None, [("stabilisation.shifting.enabled", True), ("stabilisers", [{"name": "shifting"}])])


def test_architecture_page_shows_the_generated_dam_break_plan():
    page = (ROOT / "docs" / "architecture.md").read_text()
    sim = Simulation(load_config(ROOT / "configs" / "dam_break_wc.yaml", [("output.progress", False)]))
    assert sim.explain() in page, "regenerate the plan block: mpsframe run configs/dam_break_wc.yaml --explain"
