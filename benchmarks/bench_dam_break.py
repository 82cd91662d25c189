"""Dam-break throughput benchmark: particle-steps per second at four resolutions.

Runs the shipped WC-MPS dam break (configs/dam_break_wc.yaml) at about 2k, 8k, 20k
(issue 7's target 1) and 36k particles, with and without viscosity, for a fixed number of steps, and prints
one table row per case: particles, threads, steps, steady particle-steps/s (the
output-file definition: particles x (steps - 1) / (wall - setup)), setup s.
Compile time is measured separately: a run in a fresh process with an empty numba
cache (cold), then again with the cache filled (warm: the time to the first step).

    python benchmarks/bench_dam_break.py [--threads 1 2] [--steps 400] [--quick] [--sizes 20k]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
A = 0.05715
# particles across the column -> total particles including walls: 20 -> 2,032, 50 -> 8,032, 86 -> 19,984,
# 120 -> 36,032
RESOLUTIONS = {"2k": 20, "8k": 50, "20k": 86, "36k": 120}

CASE = r'''
import json, sys, time
t0 = time.perf_counter()
from mpsframe.config import load_config
from mpsframe.simulation import Simulation
over = json.loads(sys.argv[1])
cfg = load_config(sys.argv[2], list(over.items()))
sim = Simulation(cfg)
res = sim.run(path=sys.argv[3], progress=False)
print(json.dumps(dict(particles=res.particles, steps=res.steps, wall=res.wall_time_s, setup=res.setup_time_s,
                      rate=res.particle_steps_per_s, fluid=int(sim.fluid_idx.size))))
'''


def run_case(overrides, threads, cache_dir):
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), MPSFRAME_CACHE_DIR=str(cache_dir), NUMBA_CACHE_DIR=str(cache_dir))
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([sys.executable, "-c", CASE, json.dumps(overrides), str(ROOT / "configs" / "dam_break_wc.yaml"),
                              str(Path(tmp) / "b.nc")], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, nargs="+", default=[1])
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--quick", action="store_true", help="only the 2k case")
    ap.add_argument("--sizes", nargs="+", choices=list(RESOLUTIONS), help="only these cases")
    ap.add_argument("--repeat", type=int, default=1, help="runs per case (rows printed one by one)")
    args = ap.parse_args(argv)
    print(f"# machine: {platform.machine()} {platform.processor() or ''} cores={os.cpu_count()} python={platform.python_version()}")
    print("# load average at start (1, 5, 15 min): %.2f %.2f %.2f" % os.getloadavg())
    cache = Path(tempfile.mkdtemp(prefix="mpsframe-bench-cache-"))
    base = {"time.end": 10.0, "time.max_steps": args.steps, "output.every": 10.0, "output.variables": ["kind"],
            "output.progress": False}
    cold = run_case(dict(base, **{"scene.spacing": A / 20, "time.max_steps": 2}), 1, cache)
    warm = run_case(dict(base, **{"scene.spacing": A / 20, "time.max_steps": 2}), 1, cache)
    print(f"compile (cold cache, first step reached): {cold['setup']:.1f} s; warm cache: {warm['setup']:.2f} s")
    print(f"{'case':>6} {'viscosity':>10} {'threads':>7} {'particles':>9} {'steps':>6} {'Mps/s':>7} {'setup_s':>7}")
    for label, across in RESOLUTIONS.items():
        if (args.quick and label != "2k") or (args.sizes and label not in args.sizes):
            continue
        for visc in ("newtonian", "none"):
            over = dict(base, **{"scene.spacing": A / across})
            if visc == "none":
                over["viscosity"] = {"model": "none"}
            for th in [t for _ in range(args.repeat) for t in args.threads]:
                r = run_case(over, th, cache)
                print(f"{label:>6} {visc:>10} {th:>7} {r['particles']:>9} {r['steps']:>6} {r['rate'] / 1e6:>7.2f} {r['setup']:>7.2f}")
    print("# load average at end (1, 5, 15 min): %.2f %.2f %.2f" % os.getloadavg())


if __name__ == "__main__":
    main()
