"""Issue-7 targets in one table: throughput, cost per simulated second, start-up, output, memory.

Every case runs in a fresh process (its own numba thread count and peak-memory reading)
on the shipped dam-break configs at about 20,000 particles (86 particles across):

1. WC-MPS (``configs/dam_break_wc.yaml``) on 1 and 2 threads: particle-steps/s.
2. PPE-MPS (``configs/dam_break_ppe.yaml``) on the same scene and the same simulated time:
   wall s per simulated s against WC-MPS's, CG iterations per step, share of the step in
   assembly and in the CG solve (from the output's ``ppe_time_s`` and ``ppe_solve_s``).
3. Scaling (``--scale``): the resting tank at 2e4 and 1e6 particles (``bench_scale.py``'s
   case), particle-steps/s and peak resident memory per particle.
4. Start-up: compilation into an empty cache, and the time to the first step of a second
   run of the same config (warm cache).
5. Output: the WC-MPS run with a frame every 0.01 s against the same run writing only its
   first and last frame.

With ``--pysph PATH`` (``shared/bench/pysph_dam_break.sh``) PySPH's WCSPH dam break runs
beside mpsframe's WC-MPS dam break at a matching particle count and the ratio is printed.

    python benchmarks/bench_targets.py [--threads 1 2] [--t-end 0.05] [--scale] [--pysph PATH]
        [--markdown results.md]

Each row: target, case, threads, particles, steps, particle-steps/s, wall s per simulated s,
setup (compile) s, peak MB, notes. The load average is printed before and after: on a
shared 2-core machine a busy neighbour changes the 2-thread figures most.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _fresh_process import run_case_script  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
A = 0.05715  # Martin & Moyce column width [m]

CASE = r'''
import json, resource, sys
import numpy as np
from mpsframe.config import load_config
from mpsframe.simulation import Simulation
over = json.loads(sys.argv[1])
cfg = load_config(sys.argv[2] if sys.argv[2] != "-" else None, list(over.items()))
sim = Simulation(cfg)
res = sim.run(path=sys.argv[3], progress=False)
out = dict(particles=res.particles, steps=res.steps, wall=res.wall_time_s, setup=res.setup_time_s,
           rate=res.particle_steps_per_s, time=sim.time,
           peak=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
import netCDF4
with netCDF4.Dataset(sys.argv[3]) as ds:
    if "ppe_time_s" in ds.variables:
        out["ppe_s"] = float(np.nansum(ds["ppe_time_s"][:]))
        out["cg_s"] = float(np.nansum(ds["ppe_solve_s"][:])) if "ppe_solve_s" in ds.variables else float("nan")
        it = np.asarray(ds["cg_iterations_mean"][:], float)
        out["cg_it"] = float(np.nanmean(it[1:])) if it.size > 1 else float("nan")
print(json.dumps(out))
'''


def run_case(config, overrides, threads, cache, env_extra=None):
    """Run one case of CASE in a fresh process; its JSON dict, or {'error': ...}."""
    return run_case_script(CASE, overrides, config, threads, cache, env_extra)


class Table:
    COLUMNS = ("target", "case", "threads", "particles", "steps", "Mps/s", "wall s / sim s", "setup s", "peak MB", "notes")

    def __init__(self):
        self.rows = []
        print(" | ".join(self.COLUMNS), flush=True)

    def add(self, target, case, threads, r, notes=""):
        if "error" in r:
            row = (target, case, str(threads), "-", "-", "-", "-", "-", "-", "failed: " + r["error"])
        else:
            steady = max(r["wall"] - r["setup"], 1e-12)
            # simulated time after the first step, over the same steady wall time as particle-steps/s
            t = r.get("time")
            per_sim = f"{steady / (t * (r['steps'] - 1) / r['steps']):.0f}" if t and r["steps"] > 1 else "-"
            row = (target, case, str(threads), str(r["particles"]), str(r["steps"]), f"{r['rate'] / 1e6:.2f}",
                   per_sim, f"{r['setup']:.1f}", f"{r['peak'] / 2**20:.0f}", notes)
        self.rows.append(row)
        print(" | ".join(row), flush=True)

    def markdown(self):
        lines = ["| " + " | ".join(self.COLUMNS) + " |", "|" + "---|" * len(self.COLUMNS)]
        lines += ["| " + " | ".join(r) + " |" for r in self.rows]
        return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--across", type=int, default=86, help="particles across the column (86: 19,984 particles)")
    ap.add_argument("--t-end", type=float, default=0.05, help="simulated time of each dam-break run [s]")
    ap.add_argument("--scale", action="store_true", help="also the resting tank at 2e4 and 1e6 particles (target 3)")
    ap.add_argument("--pysph", help="path of shared/bench/pysph_dam_break.sh: PySPH side by side")
    ap.add_argument("--markdown", help="also write the table as markdown to this file")
    args = ap.parse_args(argv)
    print(f"# machine: {platform.machine()} {platform.processor() or ''} cores={os.cpu_count()} "
          f"python={platform.python_version()}")
    print("# load average at start (1, 5, 15 min): %.2f %.2f %.2f" % os.getloadavg())
    cache = Path(tempfile.mkdtemp(prefix="mpsframe-targets-cache-"))
    wc, ppe = ROOT / "configs" / "dam_break_wc.yaml", ROOT / "configs" / "dam_break_ppe.yaml"
    quiet = {"output.progress": False, "output.variables": ["kind"]}
    scene = {"scene.spacing": A / args.across, "time.end": args.t_end}
    table = Table()

    # 4. start-up: empty cache, then the same config again
    short = dict(quiet, **scene, **{"time.max_steps": 2, "output.every": 10.0})
    cold = run_case(wc, short, 1, cache)
    warm = run_case(wc, short, 1, cache)
    table.add("4 start-up", "WC dam break, empty cache (compilation)", 1, cold)
    table.add("4 start-up", "same config again (warm cache)", 1, warm, "target: first step within 3 s")
    run_case(ppe, short, 1, cache)  # compile the PPE too, outside the timed rows

    # 1 and 2: the same scene and simulated time, frames only at the ends
    ends = dict(quiet, **scene, **{"output.every": args.t_end})
    per_sim = {}
    for th in args.threads:
        r = run_case(wc, ends, th, cache)
        table.add("1 WC-MPS", "dam break", th, r, "target: 3 M (1 thread), 5 M (2 threads)")
        if "error" not in r:
            per_sim[("wc", th)] = r
    for th in args.threads:
        r = run_case(ppe, ends, th, cache)
        note = ""
        if "error" not in r:
            steady = r["wall"] - r["setup"]
            note = (f"CG {r.get('cg_it', float('nan')):.0f} it/step; assembly {100 * (r['ppe_s'] - r['cg_s']) / steady:.0f} %, "
                    f"CG {100 * r['cg_s'] / steady:.0f} % of the steady wall time")
            w = per_sim.get(("wc", th))
            if w is not None:
                ratio = ((r["wall"] - r["setup"]) / r["time"]) / ((w["wall"] - w["setup"]) / w["time"])
                note += f"; wall per simulated s = {ratio:.2f} x WC (target <= 2)"
        table.add("2 PPE-MPS", "dam break", th, r, note)

    # 5. output: a frame every 0.01 s against frames only at the ends (1 thread)
    frames = dict(quiet, **scene, **{"output.every": 0.01, "output.variables": ["position", "velocity", "pressure",
                                                                                  "number_density", "kind"]})
    r_out = run_case(wc, frames, 1, cache)
    r_end = run_case(wc, dict(frames, **{"output.every": args.t_end}), 1, cache)
    note = ""
    if "error" not in r_out and "error" not in r_end:
        extra = (r_out["wall"] - r_end["wall"]) / r_out["wall"]
        note = f"frames every 0.01 s: {100 * extra:+.1f} % of the wall time against end frames only (target < 10 %)"
    table.add("5 output", "dam break, frame every 0.01 s", 1, r_out, note)
    table.add("5 output", "dam break, end frames only", 1, r_end)

    # 3. scaling: resting tank at 2e4 and 1e6 particles
    if args.scale:
        sys.path.insert(0, str(ROOT / "benchmarks"))
        from bench_scale import case as tank_case

        for th in args.threads:
            small = tank_case(2e4, 2, "eos", 40, th)
            big = tank_case(1e6, 2, "eos", 40, th)
            for n, r in (("2e4", small), ("1e6", big)):
                note = ""
                if n == "1e6" and "error" not in r and "error" not in small:
                    note = (f"{r['rate'] / small['rate']:.2f} x the 2e4 rate (target >= 0.75); "
                            f"{r['peak'] / r['particles']:.0f} B/particle (target <= 1024)")
                table.add("3 scaling", f"resting tank {n}", th, r, note)

    # PySPH side by side at a matching particle count (one thread)
    if args.pysph:
        proc = subprocess.run(["bash", args.pysph, "--tf", "0.3"], capture_output=True, text=True)
        m = re.search(r"particles=(\d+) steps=(\d+) run_s=([0-9.]+) particle_steps_per_s=([0-9.e+]+)", proc.stdout)
        if m:
            n_peer, rate_peer = int(m.group(1)), float(m.group(4))
            across = max(4, round(28 * (n_peer / 3280) ** 0.5))  # a/28 gives 3,280 particles
            ours = run_case(wc, dict(ends, **{"scene.spacing": A / across}), 1, cache)
            table.add("PySPH", f"mpsframe WC-MPS at a/{across}", 1, ours,
                      f"PySPH WCSPH {n_peer} particles: {rate_peer / 1e6:.2f} M; ratio "
                      f"{ours.get('rate', float('nan')) / rate_peer:.2f}")
        else:
            print("# PySPH run failed:", (proc.stderr or proc.stdout).strip().splitlines()[-1:])
    print("# load average at end (1, 5, 15 min): %.2f %.2f %.2f" % os.getloadavg())
    if args.markdown:
        Path(args.markdown).write_text(table.markdown())
        print(f"wrote {args.markdown}")


if __name__ == "__main__":
    main()
