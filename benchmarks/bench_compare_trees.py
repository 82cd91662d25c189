"""Whole-run speed of two source trees of mpsframe on the same dam break, alternated.

Compares a baseline checkout (``--base``, e.g. a ``git worktree`` of an earlier commit)
with this tree (or ``--new``) on the WC-MPS dam break (``configs/dam_break_wc.yaml`` of each tree,
86 particles across: 19,984 particles, to T = 3.1), each run in a fresh process with
``PYTHONPATH`` set to the tree's ``src``, after one untimed warm-up run per tree (so
that both read compiled code from their caches). Pairs alternate their order
(base-new, new-base, ...); the ratio is that of the medians of particle-steps/s
(new / base). Wall times on a shared machine scatter by 10-20 %: ``--callgrind N``
adds the instruction count of N steps (valgrind's callgrind, instrumentation on only
around those N steps, after set-up and 20 steps), which does not depend on the load.

    python benchmarks/bench_compare_trees.py --base /path/to/old/checkout [--pairs 5]
        [--across 86] [--threads 1] [--callgrind 200] [--tiny]

``--tiny``: 10 across, 20 steps, 1 pair (a check that the script runs).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
A = 0.05715  # column width of the dam break [m]

CASE = r'''
import json, sys
from mpsframe.config import load_config
from mpsframe.simulation import Simulation
cfg = load_config(sys.argv[2], list(json.loads(sys.argv[1]).items()))
sim = Simulation(cfg)
res = sim.run(path=sys.argv[3], progress=False)
pos = sim.state.position[sim.fluid_idx]
print(json.dumps(dict(particles=res.particles, fluid=int(sim.fluid_idx.size), steps=res.steps,
                      run_s=res.wall_time_s - res.setup_time_s, rate=res.particle_steps_per_s,
                      checksum=float(abs(pos).sum()))))
'''


def _env(tree: Path, threads: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"), NUMBA_NUM_THREADS=str(threads),
               MPSFRAME_CACHE_DIR=str(Path(tempfile.gettempdir()) / f"mpsframe-bench-{hashlib.md5(str(tree).encode()).hexdigest()[:8]}"))
    return env


def overrides(args, steps=None) -> dict:
    over = {"scene.spacing": A / args.across, "time.end": args.t_end, "output.every": args.t_end,
            "output.variables": ["kind"], "output.progress": False}
    if steps is not None:
        over["time.max_steps"] = steps
    return over


def run(tree: Path, args, steps=None) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-c", CASE, json.dumps(overrides(args, steps)),
               str(tree / "configs" / "dam_break_wc.yaml"), str(Path(tmp) / "b.nc")]
        proc = subprocess.run(cmd, env=_env(tree, args.threads), capture_output=True, text=True, cwd=tmp)
        if proc.returncode != 0:
            raise RuntimeError(f"{tree}: {proc.stderr.strip().splitlines()[-1:]}")
        return json.loads(proc.stdout.strip().splitlines()[-1])


def _callgrind_total(path: Path) -> int:
    """The instruction count (``totals:``, else ``summary:``) of a callgrind output file."""
    found = {}
    for line in path.read_text(errors="replace").splitlines():
        if line.startswith(("summary:", "totals:")):
            key, value = line.split()[:2]
            found[key] = int(value)
    return found.get("totals:", found.get("summary:", 0))


STEPPER = r'''
import json, sys
from mpsframe.config import load_config
from mpsframe.simulation import Simulation
cfg = load_config(sys.argv[2], list(json.loads(sys.argv[1]).items()))
sim = Simulation(cfg)
for _ in range(20):  # past the first steps (loading the compiled loops)
    dt, sim.dt_limit = sim.compute_dt()
    sim.step(dt)
print("READY", flush=True)
sys.stdin.readline()
for _ in range(int(sys.argv[3])):
    dt, sim.dt_limit = sim.compute_dt()
    sim.step(dt)
print("DONE", flush=True)
sys.stdin.readline()
'''


def callgrind(tree: Path, args) -> int:
    """Instructions of ``args.callgrind`` steps, counted by callgrind with instrumentation
    switched on (``callgrind_control -i on``) only around those steps, after set-up and 20 steps."""
    run(tree, args, 20)  # natively first: nothing left to compile under valgrind
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        cmd = ["valgrind", "--tool=callgrind", "--instr-atstart=no", f"--callgrind-out-file={out}",
               sys.executable, "-c", STEPPER, json.dumps(overrides(args)), str(tree / "configs" / "dam_break_wc.yaml"),
               str(args.callgrind)]
        proc = subprocess.Popen(cmd, env=_env(tree, args.threads), stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL, text=True, cwd=tmp)
        assert proc.stdout.readline().strip() == "READY"
        subprocess.run(["callgrind_control", "-i", "on", str(proc.pid)], check=True, capture_output=True)
        proc.stdin.write("go\n")
        proc.stdin.flush()
        assert proc.stdout.readline().strip() == "DONE"
        subprocess.run(["callgrind_control", "-i", "off", str(proc.pid)], check=True, capture_output=True)
        proc.stdin.write("end\n")
        proc.stdin.flush()
        proc.wait()
        return sum(_callgrind_total(p) for p in Path(tmp).glob("callgrind.out*"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", type=Path, required=True, help="baseline checkout (its src/ is imported)")
    ap.add_argument("--new", type=Path, default=ROOT, help="checkout to compare (default: this tree)")
    ap.add_argument("--pairs", type=int, default=5, help="timed pairs (0: instruction count only)")
    ap.add_argument("--across", type=int, default=86, help="particles across the column (86: 19,984 particles)")
    ap.add_argument("--t-end", type=float, default=3.1 / math.sqrt(2 * 9.81 / A), help="end time [s] (default T = 3.1)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--callgrind", type=int, default=0, metavar="N", help="also count the instructions of N steps")
    ap.add_argument("--tiny", action="store_true", help="10 across, 20 steps, 1 pair")
    args = ap.parse_args(argv)
    steps = None
    if args.tiny:
        args.across, args.pairs, steps = 10, 1, 20
    trees = {"base": args.base.resolve(), "new": args.new.resolve()}
    print(f"# {' '.join([Path(sys.argv[0]).name] + (argv if argv is not None else sys.argv[1:]))}")
    print(f"# {time.strftime('%Y-%m-%d %H:%M')}, {platform.machine()} {os.cpu_count()} cores, "
          f"{args.threads} thread(s), load {os.getloadavg()[0]:.2f}")
    for name, tree in trees.items():
        run(tree, args, 20)  # warm-up: compile into the tree's cache
    rates = {"base": [], "new": []}
    sums = {}
    print("| pair | tree | particles (fluid) | steps | run s | particle-steps/s |")
    print("|---|---|---|---|---|---|")
    for k in range(args.pairs):
        order = ("base", "new") if k % 2 == 0 else ("new", "base")
        for name in order:
            r = run(trees[name], args, steps)
            rates[name].append(r["rate"])
            sums.setdefault(name, r["checksum"])
            print(f"| {k + 1} | {name} | {r['particles']} ({r['fluid']}) | {r['steps']} | {r['run_s']:.2f} | {r['rate']:.4g} |")
    if args.pairs:
        ratio = statistics.median(rates["new"]) / statistics.median(rates["base"])
        print(f"\nmedian particle-steps/s: base {statistics.median(rates['base']):.4g}, "
              f"new {statistics.median(rates['new']):.4g}, ratio new/base {ratio:.3f}")
        print(f"final fluid positions: sum |x| base {sums['base']!r}, new {sums['new']!r}")
    if args.callgrind:
        ins = {name: callgrind(tree, args) for name, tree in trees.items()}
        print(f"instructions of {args.callgrind} steps (callgrind): base {ins['base']:,}, new {ins['new']:,}, "
              f"ratio new/base {ins['new'] / ins['base']:.4f}")
    print(f"# load after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
