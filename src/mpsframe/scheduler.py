"""The scheduler: composes the components' stage functions into the plan of one step.

The plan is built once at set-up (:func:`build_plan`) from what the components
declare (:class:`~mpsframe.stages.StageFunction`); the step then runs it
(:meth:`Plan.run`). Nothing here knows a component by name or type: the order
is the stage order of :data:`~mpsframe.stages.STAGES`, then the order of the
components as given.

Fusion of pair terms: a function that declares ``pair_term="T"`` is dropped
from the plan when another function of the same stage lists ``T`` in its
``hosts``; the host is told to evaluate the term inside its own neighbour loop
(``hosts[T](component)``), and ``--explain`` shows the host as ``name + T``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from mpsframe.errors import ConfigError
from mpsframe.stages import STAGES, StageFunction


@dataclass
class Plan:
    """The stage functions of one step, in execution order.

    Attributes
    ----------
    functions : list of StageFunction
        What the step runs, in order.
    fused : list of (StageFunction, StageFunction)
        (host, term) pairs: terms evaluated inside a host's neighbour loop.
    """

    functions: list = field(default_factory=list)
    fused: list = field(default_factory=list)

    def __post_init__(self):
        self._calls = tuple(f.call for f in self.functions)

    def run(self, sim) -> None:
        """Run every stage function of the plan once, in order."""
        for call in self._calls:
            call(sim)

    def stages(self) -> list[str]:
        """The stages that run, in order, each once."""
        out = []
        for f in self.functions:
            if not out or out[-1] != f.stage:
                out.append(f.stage)
        return out

    def rows(self) -> list[tuple[str, str, str, str, str]]:
        """(stage, component, what, reads, writes) for every function, in order."""
        return [(f.stage, f.owner, f.name, ", ".join(f.reads), ", ".join(f.writes)) for f in self.functions]

    def format(self) -> str:
        """The plan as a fixed-width table (what ``mpsframe run --explain`` prints)."""
        head = ("stage", "component", "computes", "reads", "writes")
        rows = [head] + self.rows()
        widths = [max(len(r[k]) for r in rows) for k in range(4)]
        lines = []
        for r in rows:
            lines.append("  ".join(r[k].ljust(widths[k]) for k in range(4)) + "  " + r[4])
        lines.insert(1, "  ".join("-" * w for w in widths) + "  " + "-" * max(len(r[4]) for r in rows))
        return "\n".join(lines)


def build_plan(components, sim, available=()) -> Plan:
    """Collect, order, fuse and check the stage functions of ``components``.

    Parameters
    ----------
    components : sequence of (label, component)
        In set-up order; ``label`` names the component in the plan and in errors
        (e.g. ``"pressure eos"``, ``"stabilisers.0 xsph"``).
    sim : Simulation
        Passed to each component's ``stage_functions``.
    available : iterable of str
        Quantities that exist before the first step (the initial state and the
        components' state arrays).

    Raises
    ------
    ConfigError
        A stage function reads a quantity that no function writes and that is not
        available from the start.
    """
    functions = []
    for label, comp in components:
        for f in comp.stage_functions(sim):
            if f.stage not in STAGES:
                raise ConfigError(f"{label}: stage function {f.name!r} names stage {f.stage!r}; stages are {', '.join(STAGES)}")
            f.owner, f.component = label, comp
            functions.append(f)
    order = {s: k for k, s in enumerate(STAGES)}
    functions.sort(key=lambda f: order[f.stage])  # stable: component order within a stage
    kept, fused = [], []
    for f in functions:
        host = None
        if f.pair_term is not None:
            host = next((h for h in functions if h is not f and h.stage == f.stage and f.pair_term in h.hosts
                         and h.component is not f.component), None)
        if host is None:
            kept.append(f)
            continue
        host.hosts[f.pair_term](f.component)
        host.name = f"{host.name} + {f.pair_term}"
        host.reads = tuple(dict.fromkeys(host.reads + f.reads))
        host.writes = tuple(dict.fromkeys(host.writes + f.writes))
        fused.append((host, f))
    written = set(available)
    for f in kept:
        written.update(f.writes)
    for f in kept:
        missing = [r for r in f.reads if r not in written]
        if missing:
            raise ConfigError(
                f"{f.owner}: {f.name!r} reads {', '.join(repr(m) for m in missing)}, which no component of this "
                f"config writes; written: {', '.join(sorted(written))}")
    return Plan(kept, fused)


def explain_plan(plan: Plan) -> str:
    """The text of ``mpsframe run --explain``: the plan table and the fused pair terms."""
    text = plan.format()
    if plan.fused:
        text += "\n\nfused pair terms (one neighbour loop each):\n" + "\n".join(
            f"  {t.pair_term} of {t.owner} inside {h.owner}" for h, t in plan.fused)
    return text


__all__ = ["Plan", "StageFunction", "build_plan", "explain_plan"]
