"""Plugin-kernel speed (issue 7, target 4): the built-in ``spiky`` kernel against the same
kernel registered from outside the package as a plugin (``plugin_spiky_copy.py``), on the
WC-MPS dam break at about 20k particles, runs alternated in one sitting, one thread.

    python benchmarks/bench_plugin_kernel.py [--repeat 3] [--steps 400] [--across 86]

Prints particle-steps/s per run and the ratio of the medians (plugin / built-in; the target
is at least 0.9). The two kernels must give the same result: the script checks that the
final positions agree to round-off.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
A = 0.05715

CASE = r'''
import json, sys
sys.path.insert(0, sys.argv[4])
from mpsframe.plugins import get_registry
import plugin_spiky_copy
get_registry().register_plugin(plugin_spiky_copy, "benchmarks/plugin_spiky_copy.py")
from mpsframe.config import load_config
from mpsframe.simulation import Simulation
over = json.loads(sys.argv[1])
cfg = load_config(sys.argv[2], list(over.items()))
sim = Simulation(cfg)
res = sim.run(path=sys.argv[3], progress=False)
pos = sim.state.position[sim.fluid_idx]
print(json.dumps(dict(particles=res.particles, steps=res.steps, rate=res.particle_steps_per_s,
                      checksum=float(abs(pos).sum()))))
'''


def run(kernel, across, steps, cache):
    over = {"time.end": 10.0, "time.max_steps": steps, "output.every": 10.0, "output.variables": ["kind"],
            "output.progress": False, "scene.spacing": A / across, "kernel.name": kernel}
    env = dict(os.environ, NUMBA_NUM_THREADS="1", NUMBA_CACHE_DIR=str(cache), MPSFRAME_CACHE_DIR=str(cache))
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([sys.executable, "-c", CASE, json.dumps(over), str(ROOT / "configs" / "dam_break_wc.yaml"),
                              str(Path(tmp) / "b.nc"), str(Path(__file__).parent)],
                             env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--across", type=int, default=86, help="particles across the column (86: 19,984 particles)")
    args = ap.parse_args(argv)
    print("# load average at start (1, 5, 15 min): %.2f %.2f %.2f" % os.getloadavg())
    cache = Path(tempfile.mkdtemp(prefix="mpsframe-bench-cache-"))
    for k in ("spiky", "spiky_copy"):  # compile both once, outside the timing
        run(k, 20, 2, cache)
    rates = {"spiky": [], "spiky_copy": []}
    sums = {}
    for _ in range(args.repeat):
        for k in rates:
            r = run(k, args.across, args.steps, cache)
            rates[k].append(r["rate"])
            sums[k] = r["checksum"]
            print(f"{k:>11} {r['particles']:>7} particles {r['steps']:>5} steps {r['rate'] / 1e6:6.2f} M particle-steps/s")
    ratio = statistics.median(rates["spiky_copy"]) / statistics.median(rates["spiky"])
    same = abs(sums["spiky"] - sums["spiky_copy"]) <= 1e-9 * abs(sums["spiky"])
    print(f"plugin / built-in (medians): {ratio:.3f}; same final positions: {same}")
    print("# load average at end (1, 5, 15 min): %.2f %.2f %.2f" % os.getloadavg())


if __name__ == "__main__":
    main()
