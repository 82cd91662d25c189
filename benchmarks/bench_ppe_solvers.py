"""PPE pressure solvers side by side on the Martin & Moyce dam break, one numba thread (or ``--threads``).

Jacobi CG (scipy, ``jacobi``; numba, ``jacobi_numba``), incomplete-Cholesky CG
(``ic``, numba; its factor kept across steps, ``ic_reuse``), AMG rebuilt every step
(``amg``) and the reused AMG hierarchy (``amg_reuse``), all at the shipped tolerance, plus the WC-MPS run of the same scene
for the cost ratio per simulated second. Each run is a fresh process; the candidates
run alternately, ``--repeat`` rounds.

    python benchmarks/bench_ppe_solvers.py [--across 40] [--t-end 0.1673] [--repeat 1] [--threads 1]
        [--cases jacobi jacobi_numba ic ic_reuse amg amg_reuse wc]

Columns: case, particles, steps, PPE solves, CG iterations per solve (mean, max),
preconditioner builds, set-up s, solve s (CG without set-up), PPE s (assembly +
set-up + solve), whole-run wall s, wall s per simulated s, front RMS against Martin &
Moyce (``martin_moyce_rms``, in a, T <= 3), load average at the start of the run.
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
import json, os, sys, time
import numpy as np
from mpsframe.config import load_config
from mpsframe.simulation import Simulation
from mpsframe.pressure import ppe
from mpsframe.analysis.metrics import martin_moyce_rms
from mpsframe.io.reader import open_output
acc = dict(n=0, it=0, itmax=0, solve=0.0, solver=None)
orig = ppe.PPESolver.solve
def solve(self, *a, **k):
    t0 = time.perf_counter()
    out = orig(self, *a, **k)
    acc["solve"] += time.perf_counter() - t0
    acc["n"] += 1; acc["it"] += out[1]; acc["itmax"] = max(acc["itmax"], out[1]); acc["solver"] = self.linear_solver
    return out
ppe.PPESolver.solve = solve
over = json.loads(sys.argv[1])
cfg = load_config(sys.argv[2], list(over.items()))
load = os.getloadavg()[0]
sim = Simulation(cfg)
res = sim.run(path=sys.argv[3], progress=False)
out = dict(status=res.status, particles=res.particles, steps=res.steps, wall=res.wall_time_s, setup=res.setup_time_s,
           time=sim.time, load=load, n=acc["n"], it=acc["it"], itmax=acc["itmax"], solve=acc["solve"])
s = acc["solver"]
out["builds"] = s.builds if s is not None else 0
out["pc_setup"] = s.setup_s if s is not None else 0.0
with open_output(sys.argv[3]) as ds:
    try:
        out["rms"] = martin_moyce_rms(ds)
    except ValueError:  # a run that ends before the last reference point
        out["rms"] = float("nan")
    out["ppe_s"] = float(np.nansum(ds["ppe_time_s"].values)) if "ppe_time_s" in ds else float("nan")
print(json.dumps(out))
'''

COLUMNS = ("case", "particles", "steps", "solves", "CG it/solve", "max it", "builds", "set-up s", "solve s", "PPE s",
           "wall s", "wall s / sim s", "front RMS [a]", "load")


def row(case, r):
    if "error" in r:
        return (case,) + ("-",) * (len(COLUMNS) - 2) + ("failed: " + r["error"],)
    n = max(r["n"], 1)
    ppe = r["ppe_s"] if r["n"] else float("nan")
    return (case, str(r["particles"]), str(r["steps"]), str(r["n"]), f"{r['it'] / n:.1f}" if r["n"] else "-",
            str(r["itmax"]) if r["n"] else "-", str(r["builds"]), f"{r['pc_setup']:.1f}",
            f"{r['solve'] - r['pc_setup']:.1f}" if r["n"] else "-", f"{ppe:.1f}" if r["n"] else "-",
            f"{r['wall']:.1f}", f"{(r['wall'] - r['setup']) / r['time']:.0f}", f"{r['rms']:.3f}", f"{r['load']:.2f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--across", type=int, default=40)
    ap.add_argument("--t-end", type=float, default=3.1 / (2 * 9.81 / A) ** 0.5, help="[s]; default T = 3.1")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--threads", type=int, default=1, help="NUMBA_NUM_THREADS of every run")
    ap.add_argument("--cases", nargs="+", default=["jacobi", "amg", "amg_reuse", "wc"])
    ap.add_argument("--markdown", help="also write the table as markdown to this file")
    args = ap.parse_args(argv)
    print(f"# {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.machine()} "
          f"cores={os.cpu_count()}, python {platform.python_version()}, NUMBA_NUM_THREADS={args.threads}, "
          f"{args.across} across, t_end {args.t_end:.4f} s")
    scene = {"scene.spacing": A / args.across, "time.end": args.t_end, "output.progress": False}
    rows = []
    print(" | ".join(COLUMNS), flush=True)
    for _ in range(args.repeat):
        for case in args.cases:
            if case == "wc":
                r = run_case_script(CASE, scene, ROOT / "configs" / "dam_break_wc.yaml", args.threads)
            else:
                over = dict(scene, **{"pressure.preconditioner": case.removesuffix("_numba")})
                if case.endswith("_numba"):
                    over["pressure.cg_backend"] = "numba"
                r = run_case_script(CASE, over, ROOT / "configs" / "dam_break_ppe.yaml", args.threads)
            rows.append(row(case, r))
            print(" | ".join(rows[-1]), flush=True)
    if args.markdown:
        lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
        Path(args.markdown).write_text("\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows]) + "\n")


if __name__ == "__main__":
    main()
