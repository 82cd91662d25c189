"""Where a step's time goes: fluid particles against wall-layer and ghost particles, per stage.

Runs the Martin & Moyce dam break in 3D (``configs/dam_break_wc.yaml`` and/or
``configs/dam_break_ppe.yaml`` with ``scene.dim=3``, a tank as wide as the column,
``--across`` particles across it) for ``--steps`` steps in a fresh process, times every
stage function of the step plan (the first step, which loads the compiled code, left
out), and splits each stage's time between the fluid and the walls with the rule that
fits the stage:

- neighbour-list builds (in whichever stage rebuilds the list: ``neighbours``, or
  ``predict`` at the predicted positions): the list built at the last step's positions
  twice more, once for every query particle (fluid and wall layer) and once for the
  fluid alone; the builds of the timed steps times the first is their cost, times the
  difference the walls' share (ghosts are binned but never queried). The rest of those
  stages is fluid work.
- ``number_density``: the same loop timed on the fluid targets and on the non-fluid
  targets separately (the PPE adds the wall layer; WC-MPS with extrapolated wall
  pressures computes it for the fluid only).
- ``pressure``: the PPE's assembly and CG by the share of the matrix's nonzeros in
  wall-layer rows (both cost one pass over the nonzeros per product); the equation of
  state by the share of wall-layer targets.
- ``after_pressure`` (wall-layer and ghost pressures): all walls.
- every other stage (viscosity, gradient, predict, correct, body force) loops over
  fluid particles only: all fluid (their wall neighbours are fluid work).

    python benchmarks/bench_wall_cost.py [--solver eos ppe] [--across 20] [--steps 200] [--threads 1]

Prints, per solver: fluid / wall-layer / ghost particle counts, and per stage the ms
per step, the fluid and the wall/ghost part; then the totals.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _fresh_process import run_case_script  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
A = 0.05715  # Martin & Moyce column width [m]

CASE = r'''
import json, sys, time
import numpy as np
from mpsframe.config import load_config
from mpsframe.simulation import Simulation
from mpsframe.scheduler import Plan
from mpsframe.neighbors.cell_list import build_neighbor_list
from mpsframe.state import FLUID, WALL, GHOST
over = json.loads(sys.argv[1])
cfg = load_config(sys.argv[2], list(over.items()))
acc, calls, builds0 = {}, [0], [0]
def run(self, sim):
    first = calls[0] == 0
    if calls[0] == 1:
        builds0[0] = sim.counters["neighbor_builds"]
    for f in self.functions:
        t0 = time.perf_counter()
        f.call(sim)
        if not first:
            key = f"{f.stage}|{f.owner}|{f.name}"
            acc[key] = acc.get(key, 0.0) + time.perf_counter() - t0
    calls[0] += 1
Plan.run = run
nnz_wall = [0, 0]
from mpsframe.pressure import ppe
orig_solve = ppe.PPESolver.solve
def solve(self, A, b, diag, x0, key=None):
    if key is not None:  # the rows' particles: split the nonzeros by the rows' kind
        wall_rows = sim.state.kind[key] != FLUID
        counts = np.diff(A.indptr)
        nnz_wall[0] += int(counts[wall_rows].sum()); nnz_wall[1] += int(counts.sum())
    return orig_solve(self, A, b, diag, x0, key)
ppe.PPESolver.solve = solve
sim = Simulation(cfg)
res = sim.run(path=sys.argv[3], progress=False)
steps = calls[0] - 1
st = sim.state
kind = st.kind
def best(fn, reps=5):
    out = []
    for _ in range(reps):
        t0 = time.perf_counter(); fn(); out.append(time.perf_counter() - t0)
    return min(out)
lo, hi = sim.layout.grid_lo, sim.layout.grid_hi
radius = max(sim.re, sim.re_lap) + sim.skin
fluid_query = kind == FLUID
t_all = best(lambda: build_neighbor_list(st.position, sim.active_mask, radius, lo, hi, sim.period, sim.query_mask, short_radius=sim.re + sim.skin))
t_fluid = best(lambda: build_neighbor_list(st.position, sim.active_mask, radius, lo, hi, sim.period, fluid_query, short_radius=sim.re + sim.skin))
nl = sim.nl
out = np.zeros(st.capacity)
targets = sim.density_targets
tf = targets[kind[targets] == FLUID]
tw = targets[kind[targets] != FLUID]
nd_f = best(lambda: sim.ops.number_density(st.position, nl.start, nl.short_end, nl.index, tf, sim.re, sim.period, out))
nd_w = best(lambda: sim.ops.number_density(st.position, nl.start, nl.short_end, nl.index, tw, sim.re, sim.period, out)) if len(tw) else 0.0
pt = sim.pressure_targets
print(json.dumps(dict(status=res.status, steps=steps, fluid=int((kind == FLUID).sum()), wall=int((kind == WALL).sum()),
                      ghost=int((kind == GHOST).sum()), stages=acc, nb_all=t_all, nb_fluid=t_fluid, nd_fluid=nd_f, nd_wall=nd_w,
                      ppe_wall_nnz_share=nnz_wall[0] / nnz_wall[1] if nnz_wall[1] else 0.0,
                      pressure_wall_share=float((kind[pt] != FLUID).mean()),
                      builds=int(sim.counters["neighbor_builds"] - builds0[0]),
                      wall_s=res.wall_time_s, setup=res.setup_time_s)))
'''


def wall_share(stage, r):
    """Share of a stage's time spent on wall-layer and ghost particles (the module's rules)."""
    if stage == "number_density":
        total = r["nd_fluid"] + r["nd_wall"]
        return r["nd_wall"] / total if total > 0 else 0.0
    if stage == "pressure":
        return r["ppe_wall_nnz_share"] if r["ppe_wall_nnz_share"] > 0 else r["pressure_wall_share"]
    if stage == "after_pressure":
        return 1.0
    return 0.0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solver", nargs="+", default=["eos", "ppe"], choices=["eos", "ppe"])
    ap.add_argument("--across", type=int, default=20, help="fluid particles across the column")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)
    print(f"# {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.machine()} "
          f"cores={os.cpu_count()}, python {platform.python_version()}, NUMBA_NUM_THREADS={args.threads}, "
          f"3D dam break, {args.across} across, {args.steps} steps, load {os.getloadavg()[0]:.2f}")
    for solver in args.solver:
        config = ROOT / "configs" / ("dam_break_wc.yaml" if solver == "eos" else "dam_break_ppe.yaml")
        over = {"scene.dim": 3, "scene.tank_width": A, "scene.particles_across": args.across, "time.end": 10.0,
                "time.max_steps": args.steps, "output.every": 10.0, "output.progress": False, "probes": [],
                "output.variables": ["kind"]}
        r = run_case_script(CASE, over, config, args.threads)
        if "error" in r:
            print(f"{solver}: failed: {r['error']}")
            continue
        n = r["steps"]
        print(f"\n{config.name}: {r['fluid']:,} fluid, {r['wall']:,} wall-layer, {r['ghost']:,} ghost particles; "
              f"{n} steps timed, {r['builds']} neighbour-list builds")
        print("| stage | component | ms / step | fluid ms | wall + ghost ms |")
        print("|---|---|---|---|---|")
        tot_f = tot_w = 0.0
        builds_ms = 1e3 * r["builds"] * r["nb_all"] / n  # ms per step in neighbour-list builds
        builds_wall = 1e3 * r["builds"] * max(r["nb_all"] - r["nb_fluid"], 0.0) / n
        for key, t in sorted(r["stages"].items(), key=lambda kv: -kv[1]):
            stage, owner, _ = key.split("|", 2)
            ms = 1e3 * t / n
            if stage in ("neighbours", "predict") and builds_ms > 0:
                took = min(builds_ms, ms)  # the builds happen in one of these stages
                builds_ms -= took
                ms -= took
            w = wall_share(stage, r)
            tot_f += ms * (1 - w)
            tot_w += ms * w
            print(f"| {stage} | {owner} | {ms:.2f} | {ms * (1 - w):.2f} | {ms * w:.2f} |")
        nb = 1e3 * r["builds"] * r["nb_all"] / n
        tot_f += nb - builds_wall
        tot_w += builds_wall
        print(f"| neighbour-list builds ({r['builds']}) | mps step | {nb:.2f} | {nb - builds_wall:.2f} | {builds_wall:.2f} |")
        print(f"| **step** | | **{tot_f + tot_w:.2f}** | **{tot_f:.2f}** ({100 * tot_f / (tot_f + tot_w):.0f} %) | "
              f"**{tot_w:.2f}** ({100 * tot_w / (tot_f + tot_w):.0f} %) |")


if __name__ == "__main__":
    main()
