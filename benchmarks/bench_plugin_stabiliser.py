"""Plugin-stabiliser speed: the XSPH stabiliser of plugins/mpsframe-xsph against the same
stabiliser with an in-tree copy of its loop template (``xsph_loops_intree.py``, registered
as ``xsph_intree`` by ``plugin_xsph_intree.py``), on the WC-MPS dam break at about 20k
particles, each run in a fresh process, the two alternated (AB BA AB ...), one thread.

    python benchmarks/bench_plugin_stabiliser.py [--repeat 5] [--steps 400] [--across 86] [--threads 1]
    python benchmarks/bench_plugin_stabiliser.py --tiny      # 20 across, 20 steps, 2 pairs (a smoke test)

Per run it prints the time of the XSPH stage function alone (its call wrapped with
time.perf_counter, summed over every step but the first, whose call loads the compiled
loop) as fluid particle-steps/s of the stage, and the whole run's particle-steps/s (as
``mpsframe run`` reports it). Then the ratios of the medians, plugin / in-tree, for both
(the target is at least 0.95; 1 means the plugin's loop is as fast as one in the tree),
and whether the two give the same result (final fluid positions, velocities and
corrections). mpsframe-xsph is used installed (entry point) or, if not, from
plugins/mpsframe-xsph/src through the same hook.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
A = 0.05715
NAMES = ("xsph", "xsph_intree")  # plugin, in-tree copy

CASE = r'''
import json, sys, time
import numpy as np
from mpsframe.plugins import get_registry
reg = get_registry()
if "xsph" not in reg.names("stabiliser"):  # not installed: the plugin's hook, by module
    sys.path.insert(0, sys.argv[5])
    import mpsframe_xsph
    reg.register_plugin(mpsframe_xsph, "mpsframe-xsph (path)")
sys.path.insert(0, sys.argv[4])
import plugin_xsph_intree
reg.register_plugin(plugin_xsph_intree, "benchmarks/plugin_xsph_intree.py")
from mpsframe.config import load_config
from mpsframe.simulation import Simulation
over = json.loads(sys.argv[1])
cls = reg.get("stabiliser", over["stabilisers"][0]["name"])
timer = {"s": 0.0, "calls": 0}
untimed = cls.apply

def timed(self, sim):
    t0 = time.perf_counter()
    untimed(self, sim)
    dt = time.perf_counter() - t0
    timer["calls"] += 1
    if timer["calls"] > 1:  # the first call loads the compiled loop from the cache
        timer["s"] += dt

cls.apply = timed
cfg = load_config(sys.argv[2], list(over.items()))
sim = Simulation(cfg)
res = sim.run(path=sys.argv[3], progress=False)
fl = sim.fluid_idx
st = sim.state
print(json.dumps(dict(particles=res.particles, fluid=int(fl.size), steps=res.steps, rate=res.particle_steps_per_s,
                      stage_s=timer["s"], stage_calls=timer["calls"] - 1,
                      position=float(np.abs(st.position[fl]).sum()), velocity=float(np.abs(st.velocity[fl]).sum()),
                      correction=float(st.extra["xsph_correction"][fl].sum()))))
'''


def run(name, across, steps, threads, cache):
    over = {"time.end": 10.0, "time.max_steps": steps, "output.every": 10.0, "output.variables": ["kind"],
            "output.progress": False, "scene.spacing": A / across, "stabilisers": [{"name": name, "epsilon": 0.3}]}
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    if cache is not None:
        env.update(NUMBA_CACHE_DIR=str(cache), MPSFRAME_CACHE_DIR=str(cache))
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([sys.executable, "-c", CASE, json.dumps(over), str(ROOT / "configs" / "dam_break_wc.yaml"),
                              str(Path(tmp) / "b.nc"), str(Path(__file__).resolve().parent),
                              str(ROOT / "plugins" / "mpsframe-xsph" / "src")],
                             env=env, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{name}: the run failed:\n{out.stderr.strip()}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="pairs of runs (plugin and in-tree, alternated)")
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--across", type=int, default=86, help="particles across the column (86: 19,984 particles)")
    ap.add_argument("--threads", type=int, default=1, help="NUMBA_NUM_THREADS of every run")
    ap.add_argument("--tiny", action="store_true",
                    help="20 across, 20 steps, 2 pairs, the usual compile cache (a smoke test of a few seconds per run)")
    ap.add_argument("--json", action="store_true", help="also print the summary as one JSON line at the end")
    args = ap.parse_args(argv)
    if args.tiny:
        args.across, args.steps, args.repeat = 20, 20, 2
        cache = None  # the usual cache (~/.cache/mpsframe or MPSFRAME_CACHE_DIR): compiled once for all runs
    else:
        cache = Path(tempfile.mkdtemp(prefix="mpsframe-bench-cache-"))  # both compiled alike, outside the timing
    print(f"# {platform.machine()} cores={os.cpu_count()} python={platform.python_version()} threads={args.threads} "
          f"across={args.across} steps={args.steps} pairs={args.repeat}")
    print("# load average at start (1, 5, 15 min): %.2f %.2f %.2f" % os.getloadavg())
    for name in NAMES:  # compile (or load) both once, outside the timing
        run(name, 20, 2, args.threads, cache)
    results = {n: [] for n in NAMES}
    print(f"{'stabiliser':>12} {'particles':>9} {'fluid':>6} {'steps':>5} {'stage ms':>9} {'stage us/step':>13} "
          f"{'stage M fl-steps/s':>18} {'run M p-steps/s':>15}")
    for k in range(args.repeat):
        for name in (NAMES if k % 2 == 0 else NAMES[::-1]):
            r = run(name, args.across, args.steps, args.threads, cache)
            r["stage_rate"] = r["fluid"] * r["stage_calls"] / r["stage_s"] if r["stage_s"] > 0 else float("nan")
            results[name].append(r)
            print(f"{name:>12} {r['particles']:>9} {r['fluid']:>6} {r['steps']:>5} {1e3 * r['stage_s']:>9.2f} "
                  f"{1e6 * r['stage_s'] / max(r['stage_calls'], 1):>13.1f} {r['stage_rate'] / 1e6:>18.2f} "
                  f"{r['rate'] / 1e6:>15.3f}", flush=True)
    med = {n: {q: statistics.median(r[q] for r in results[n]) for q in ("stage_rate", "rate")} for n in NAMES}
    stage_ratio = med["xsph"]["stage_rate"] / med["xsph_intree"]["stage_rate"]
    run_ratio = med["xsph"]["rate"] / med["xsph_intree"]["rate"]
    a, b = results["xsph"][-1], results["xsph_intree"][-1]
    keys = ("position", "velocity", "correction")
    agree = all(abs(a[q] - b[q]) <= 1e-12 * abs(b[q]) for q in keys)
    identical = all(a[q] == b[q] for q in keys)
    print(f"median stage rate: plugin {med['xsph']['stage_rate'] / 1e6:.2f}, in-tree {med['xsph_intree']['stage_rate'] / 1e6:.2f} "
          f"M fluid particle-steps/s; plugin / in-tree: {stage_ratio:.3f} (target >= 0.95)")
    print(f"median whole run: plugin {med['xsph']['rate'] / 1e6:.3f}, in-tree {med['xsph_intree']['rate'] / 1e6:.3f} "
          f"M particle-steps/s; plugin / in-tree: {run_ratio:.3f}")
    print(f"same result (fluid positions, velocities, corrections): {agree} (bit-identical: {identical})")
    print("# load average at end (1, 5, 15 min): %.2f %.2f %.2f" % os.getloadavg())
    if args.json:
        print(json.dumps(dict(stage_ratio=stage_ratio, run_ratio=run_ratio, agree=agree, identical=identical,
                              pairs=args.repeat, across=args.across, steps=args.steps, threads=args.threads)))
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())
