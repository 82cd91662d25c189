"""Scaling benchmark: WC-MPS and PPE-MPS from 10^3 to 10^6 particles, throughput, CG work, memory.

Runs the 2D resting tank (``hydrostatic``; a square tank, water depth 3/4 of the
height) or the Martin & Moyce dam break (``--scene dam_break``, sizes set by the
particles across the column) at several particle counts with a fixed number of
steps, each case in a fresh process. WC-MPS is ``pressure.solver: eos``; PPE-MPS
runs with the preconditioners given by ``--preconditioner`` (default ``ic_reuse``,
the dam break's; ``jacobi`` with the numba CG for comparison). Optionally the 3D
tank at about 10^5 particles (``--3d``).

    python benchmarks/bench_scale.py [--sizes 1e3 1e4 1e5 1e6] [--threads 1 2] [--solver eos ppe]
        [--preconditioner ic_reuse jacobi] [--scene tank|dam_break] [--3d] [--steps 20]
        [--plot docs/scaling.png] [--json out.json]

Columns: dim, solver, threads, fluid / all particles, steps, steady all-particle and
fluid-particle steps per second (the first step, which loads the compiled code, left
out), peak resident memory, and for the PPE: CG iterations per solve, unknowns, the
step's time in the PPE's assembly, preconditioner set-up and CG solve [ms per step],
and the solve's time per unknown against one WC-MPS step's time per particle of the
same size (``solve/WC``; both in ns, the WC-MPS row of the same size and threads).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _fresh_process import run_case_script  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

CASE = r'''
import json, resource, sys, time
from mpsframe.config import load_config
from mpsframe.simulation import Simulation
from mpsframe.pressure import ppe
over = json.loads(sys.argv[1])
cfg = load_config(sys.argv[2] if sys.argv[2] != "-" else None, list(over.items()))
acc = dict(calls=0, solves=0, it=0, unknowns=0, compute=0.0, solve=0.0, pc_setup=0.0)
orig_compute, orig_solve = ppe.PPESolver.compute, ppe.PPESolver.solve
def compute(self, sim):
    # the first step loads the compiled code: left out of the split, as it is of the rate
    t0, s0 = time.perf_counter(), self.linear_solver.setup_s
    orig_compute(self, sim)
    if acc["calls"]:
        acc["compute"] += time.perf_counter() - t0
        acc["pc_setup"] += self.linear_solver.setup_s - s0
    acc["calls"] += 1
def solve(self, A, b, diag, x0, key=None):
    t0 = time.perf_counter()
    out = orig_solve(self, A, b, diag, x0, key)
    if acc["calls"]:
        acc["solve"] += time.perf_counter() - t0
        acc["solves"] += 1; acc["it"] += out[1]; acc["unknowns"] += b.shape[0]
    return out
ppe.PPESolver.compute, ppe.PPESolver.solve = compute, solve
sim = Simulation(cfg)
res = sim.run(path=sys.argv[3], progress=False)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(json.dumps(dict(status=res.status, particles=res.particles, fluid=res.fluid_particles, steps=res.steps,
                      rate=res.particle_steps_per_s, fluid_rate=res.fluid_particle_steps_per_s, peak=peak,
                      setup=res.setup_time_s, wall=res.wall_time_s, **acc)))
'''


def tank_overrides(n_target, dim):
    """Config overrides of a square resting tank of ~n_target particles, water 3/4 of its height."""
    cells = max(8, int(round((n_target / 0.75) ** (1.0 / dim))) - 8)  # the water fills 3/4 of the tank
    l0 = 1.0 / cells
    depth_cells = int(round(0.75 * cells))
    scene = {"name": "hydrostatic", "dim": dim, "spacing": l0, "tank_length": cells * l0,
             "tank_height": cells * l0, "water_depth": depth_cells * l0}
    if dim == 3:
        scene["tank_width"] = cells * l0
    return {"scene": scene}


def dam_break_overrides(n_target):
    """Overrides of the shipped dam-break configs for ~n_target particles in all.

    The particles across the column follow from 19,984 particles at 86 across
    (tank 7a x 4a, column a x 2a: the count grows with the square of the particles across).
    """
    return {"scene.particles_across": max(10, int(round(86 * (n_target / 19984.0) ** 0.5)))}


def case(n_target, dim, solver, steps, threads, preconditioner="ic_reuse", scene="tank"):
    """One fresh-process run; returns the CASE dict (or {"error": ...}).

    The tank is built from defaults plus :func:`tank_overrides` (PPE with the difference
    gradient, as configs/hydrostatic_ppe.yaml); the dam break runs the shipped
    configs/dam_break_wc.yaml or configs/dam_break_ppe.yaml at the size asked.
    """
    config = "-"
    if scene == "tank":
        over = tank_overrides(n_target, dim)
        over["pressure.solver"] = solver
        if solver == "ppe":
            over["stabilisation.gradient"] = "difference"
    else:
        if dim != 2:
            raise ValueError("the dam-break scaling runs in 2D")
        over = dam_break_overrides(n_target)
        config = str(ROOT / "configs" / ("dam_break_wc.yaml" if solver == "eos" else "dam_break_ppe.yaml"))
    over.update({"time.end": 100.0, "time.max_steps": steps, "output.every": 100.0,
                 "output.variables": ["kind"], "output.progress": False, "probes": []})
    if solver == "ppe":
        over["pressure.preconditioner"] = preconditioner
        if preconditioner in ("jacobi", "none"):
            over["pressure.cg_backend"] = "numba"
    return run_case_script(CASE, over, config, threads)


COLUMNS = ("dim", "solver", "threads", "fluid / all", "steps", "M/s all", "M/s fluid", "peak MB", "CG it", "unknowns",
           "assembly ms", "set-up ms", "solve ms", "solve/WC")


def label(solver, preconditioner):
    return "WC-MPS" if solver == "eos" else f"PPE {preconditioner}"


def row_cells(r, wc=None):
    """The table row of one case; ``wc``: the WC-MPS case of the same size and threads."""
    cells = [str(r["dim"]), label(r["solver"], r.get("preconditioner")), str(r["threads"]),
             f"{r['fluid']:,} / {r['particles']:,}", str(r["steps"]), f"{r['rate'] / 1e6:.2f}",
             f"{r['fluid_rate'] / 1e6:.2f}", f"{r['peak'] / 2**20:.0f}"]
    n = r["calls"] - 1
    if r["solver"] == "ppe" and n > 0 and r["solves"]:
        per_unknown = r["solve"] / r["unknowns"]  # s per unknown per solve
        ratio = "-"
        if wc is not None and wc["rate"] > 0:
            ratio = f"{per_unknown * wc['rate']:.1f}"  # (s per unknown) / (s per particle-step)
        cells += [f"{r['it'] / r['solves']:.1f}", f"{r['unknowns'] // r['solves']:,}",
                  f"{1e3 * (r['compute'] - r['solve']) / n:.1f}", f"{1e3 * r['pc_setup'] / n:.1f}",
                  f"{1e3 * (r['solve'] - r['pc_setup']) / n:.1f}", ratio]
    else:
        cells += ["-"] * 6
    return cells


def plot(rows, path, machine=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    keys = sorted({(r["solver"], r.get("preconditioner"), r["threads"]) for r in rows if r["dim"] == 2})
    for k, key in enumerate(keys):
        colour = f"C{k}"
        sel = sorted((r for r in rows if r["dim"] == 2 and (r["solver"], r.get("preconditioner"), r["threads"]) == key),
                     key=lambda r: r["particles"])
        name = f"{label(key[0], key[1])}, {key[2]} thread{'s' if key[2] > 1 else ''}"
        ax.plot([r["particles"] for r in sel], [r["fluid_rate"] for r in sel], "o-", color=colour, label=name)
        ppe_rows = [r for r in sel if r["solver"] == "ppe" and r["solves"]]
        if ppe_rows:
            ax2.plot([r["unknowns"] / r["solves"] for r in ppe_rows], [r["it"] / r["solves"] for r in ppe_rows],
                     "o-", color=colour, label=name)
    for axis, xlabel, ylabel in ((ax, "particles (fluid, wall layer and ghosts)", "fluid-particle steps per second"),
                                 (ax2, "PPE unknowns", "CG iterations per solve")):
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel(xlabel)
        axis.set_ylabel(ylabel)
        axis.grid(True, which="both", alpha=0.3)
        axis.legend(fontsize=8)
    fig.suptitle(f"2D {rows[0]['scene']}, {machine or platform.machine()}, {rows[0]['steps']} steps")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=float, nargs="+", default=[1e3, 1e4, 1e5, 1e6])
    ap.add_argument("--threads", type=int, nargs="+", default=[1])
    ap.add_argument("--solver", nargs="+", default=["eos"], choices=["eos", "ppe"])
    ap.add_argument("--preconditioner", nargs="+", default=["ic_reuse"],
                    help="PPE preconditioners (jacobi and none run on the numba CG)")
    ap.add_argument("--scene", choices=["tank", "dam_break"], default="tank")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--max-jacobi", type=float, default=1e5, help="largest particle count run with Jacobi CG")
    ap.add_argument("--3d", dest="three", action="store_true", help="also the 3D scene at ~1e5 particles")
    ap.add_argument("--plot", help="write the chart (fluid-particle rate and CG iterations against size)")
    ap.add_argument("--json", help="also write every case as JSON")
    ap.add_argument("--machine", help="the machine's name in the chart's title (default: platform.machine())")
    args = ap.parse_args(argv)
    print(f"# {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.machine()} "
          f"cores={os.cpu_count()}, python {platform.python_version()}, scene {args.scene}, {args.steps} steps, "
          f"load {os.getloadavg()[0]:.2f}")
    print(" | ".join(COLUMNS), flush=True)
    todo = []
    for th in args.threads:
        for dim, sizes in [(2, args.sizes)] + ([(3, [1e5])] if args.three else []):
            for n in sizes:
                for solver in args.solver:
                    for pc in (args.preconditioner if solver == "ppe" else [None]):
                        if pc in ("jacobi", "none") and n > args.max_jacobi:
                            continue
                        todo.append((dim, solver, pc, n, th))
    rows = []
    for dim, solver, pc, n, th in todo:
        r = case(n, dim, solver, args.steps, th, pc or "ic_reuse", args.scene)
        if "error" in r:
            print(f"{dim} | {label(solver, pc)} | {th} | ~{int(n):,} | failed: {r['error']}", flush=True)
            continue
        r.update(dim=dim, solver=solver, preconditioner=pc, threads=th, size=n, scene=args.scene)
        rows.append(r)
        wc = next((w for w in rows if w["solver"] == "eos" and w["dim"] == dim and w["size"] == n
                   and w["threads"] == th), None)
        print(" | ".join(row_cells(r, wc)), flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    if args.plot and rows:
        plot(rows, args.plot, args.machine)


if __name__ == "__main__":
    main()
