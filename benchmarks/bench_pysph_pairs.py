"""mpsframe's WC-MPS dam break against PySPH's WCSPH dam break, alternated pairs, one thread each.

Each pair runs, one after the other in fresh processes: mpsframe's
``configs/dam_break_wc.yaml`` at ``--across`` particles across the column (31: 3,814
particles, against PySPH's 3,938 at its default spacing) over the whole run to T = 3.1,
and PySPH's own example through ``shared/bench/pysph_dam_break.sh`` (installed on first
use) to ``--tf`` seconds (0.8 s by default: past the surge's impact on the far wall, not
only its first steps; PySPH 1.0b2's example stopped with a segmentation fault at 1.0 s on
2026-12-22). The order alternates from pair to pair. Printed per pair: both
rates in particle-steps per second (mpsframe's with its first step, which loads the
compiled code, left out; PySPH's from its own log of the run after its compiling
warm-up) and their ratio; then the median ratio.

    python benchmarks/bench_pysph_pairs.py --pysph shared/bench/pysph_dam_break.sh [--pairs 5] [--across 31] [--tf 0.8]
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import re
import statistics
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _fresh_process import run_case_script  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
A = 0.05715  # Martin & Moyce column width [m]

CASE = r'''
import json, sys
from mpsframe.config import load_config
from mpsframe.simulation import Simulation
cfg = load_config(sys.argv[2], list(json.loads(sys.argv[1]).items()))
res = Simulation(cfg).run(path=sys.argv[3], progress=False)
print(json.dumps(dict(status=res.status, particles=res.particles, fluid=res.fluid_particles, steps=res.steps,
                      rate=res.particle_steps_per_s, wall=res.wall_time_s)))
'''


def mpsframe_case(across, t_end):
    over = {"scene.particles_across": across, "time.end": t_end, "output.every": t_end / 10, "output.progress": False}
    return run_case_script(CASE, over, ROOT / "configs" / "dam_break_wc.yaml", 1)


def pysph_case(script, tf):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.run(["bash", script, "--tf", str(tf)], capture_output=True, text=True, env=env)
    m = re.search(r"particles=(\d+) steps=(\d+) run_s=([0-9.]+) particle_steps_per_s=([0-9.e+]+)", proc.stdout)
    if proc.returncode != 0 or not m:
        tail = (proc.stderr or proc.stdout).strip().splitlines()
        return {"error": tail[-1] if tail else f"exit {proc.returncode}"}
    return {"particles": int(m[1]), "steps": int(m[2]), "wall": float(m[3]), "rate": float(m[4])}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pysph", required=True, help="path of shared/bench/pysph_dam_break.sh")
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--across", type=int, default=31)
    ap.add_argument("--t-end", type=float, default=3.1 / (2 * 9.81 / A) ** 0.5, help="mpsframe's end time [s]; default T = 3.1")
    ap.add_argument("--tf", type=float, default=0.8, help="PySPH's end time [s]")
    args = ap.parse_args(argv)
    print(f"# {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.machine()} cores={os.cpu_count()}, "
          f"python {platform.python_version()}, one thread each, load {os.getloadavg()[0]:.2f}")
    print("| pair | first | mpsframe particles (fluid) | steps | M/s | PySPH particles | steps | M/s | ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    ratios = []
    for k in range(args.pairs):
        first = "mpsframe" if k % 2 == 0 else "PySPH"
        if first == "mpsframe":
            ours, peer = mpsframe_case(args.across, args.t_end), pysph_case(args.pysph, args.tf)
        else:
            peer = pysph_case(args.pysph, args.tf)
            ours = mpsframe_case(args.across, args.t_end)
        if "error" in ours or "error" in peer:
            print(f"| {k + 1} | {first} | failed: {ours.get('error') or peer.get('error')} |")
            continue
        ratio = ours["rate"] / peer["rate"]
        ratios.append(ratio)
        print(f"| {k + 1} | {first} | {ours['particles']:,} ({ours['fluid']:,}) | {ours['steps']:,} | {ours['rate'] / 1e6:.2f} "
              f"| {peer['particles']:,} | {peer['steps']:,} | {peer['rate'] / 1e6:.2f} | {ratio:.2f} |", flush=True)
    if ratios:
        print(f"median ratio {statistics.median(ratios):.2f} over {len(ratios)} pairs (min {min(ratios):.2f}, max {max(ratios):.2f})")


if __name__ == "__main__":
    main()
