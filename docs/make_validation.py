"""Regenerate the validation page (docs/validation.md) and its figures.

The case is the default one, ``mpsframe run``: the dam break of Martin & Moyce
(1952), square-base column n^2 = 2, a = 0.05715 m, 20 particles across the
column, to T = t sqrt(2g/a) = 10. The script runs it, draws the figures with
``mpsframe plot`` and writes the page with the errors and the exact commands::

    python docs/make_validation.py            # about 20 s of compute on one core, plus compilation
    python docs/make_validation.py --keep     # also keep docs/validation/dam_break.nc (git-ignored)

The figures (PNG) and the page are committed; the netCDF file is not.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "validation"
PAGE = ROOT / "docs" / "validation.md"
THREADS = "1"


def sh(cmd: list[str], env: dict) -> str:
    """Run a command from the repository root, echo it, return its stdout."""
    print("$", " ".join(shlex.quote(c) for c in cmd), flush=True)
    if cmd[0] == "mpsframe":  # the console script of this interpreter's mpsframe
        cmd = [sys.executable, "-m", "mpsframe.cli", *cmd[1:]]
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    sys.stdout.write(r.stdout)
    sys.stderr.write(r.stderr)
    if r.returncode != 0:
        raise SystemExit(f"command failed with exit status {r.returncode}")
    return r.stdout


def git_revision() -> str:
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT, capture_output=True,
                               text=True).stdout.strip()
        return rev + (" with uncommitted changes" if dirty else "")
    except OSError:
        return "unknown"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keep", action="store_true", help="keep the netCDF output")
    args = ap.parse_args(argv)

    import numpy as np
    from mpsframe.analysis.metrics import front_series, martin_moyce_rms
    from mpsframe.analysis.reference import martin_moyce_front
    from mpsframe.io.reader import load_output

    OUT.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "NUMBA_NUM_THREADS": THREADS}
    nc = "docs/validation/dam_break.nc"
    run_cmd = ["mpsframe", "run", "--out", nc, "--overwrite", "-q"]
    plot_cmd = ["mpsframe", "plot", nc, "--T", "2", "6", "--format", "png", "--out-dir", "docs/validation",
                "--prefix", "dam_break"]
    t0 = time.time()
    summary = sh(run_cmd, env).strip().splitlines()[-1]
    elapsed = time.time() - t0
    sh(plot_cmd, env)

    ds = load_output(ROOT / nc)
    cfg = json.loads(ds.attrs["config"])
    T, Z = front_series(ds)
    Tr, Zr = martin_moyce_front()
    rms3 = martin_moyce_rms(ds, 3.0)
    rms_all = martin_moyce_rms(ds, float(Tr.max()))
    errs = np.interp(Tr, T, Z) - Zr
    worst = int(np.argmax(np.abs(errs)))
    k = np.sqrt(2 * cfg["fluid"]["gravity"] / cfg["scene"]["column_width"])
    frames = {Tq: int(np.argmin(np.abs(ds.time.values * k - Tq))) for Tq in (2, 6)}
    status = ds.attrs["status"]
    steps = int(ds.attrs["steps"])
    wall, setup = float(ds.attrs["wall_time_s"]), float(ds.attrs["setup_time_s"])
    particles = int(cfg["derived"]["particles"])
    rate = particles * (steps - 1) / (wall - setup) if wall > setup else float("nan")
    result = dict(status=status, rms_T3=rms3, rms_all=rms_all, particles=particles,
                  fluid=int(cfg["derived"]["fluid_particles"]), steps=steps, wall_time_s=wall, setup_time_s=setup)
    (OUT / "dam_break.json").write_text(json.dumps(result, indent=2) + "\n")
    if not args.keep:
        (ROOT / nc).unlink()

    st = cfg["stabilisation"]
    pr = cfg["pressure"]
    rows = "\n".join(f"| {t:.2f} | {z:.2f} | {z + e:.2f} | {e:+.2f} |" for t, z, e in zip(Tr, Zr, errs))
    page = f"""# Validation

*This page and its figures are written by `python docs/make_validation.py` (one command: it runs the
case, draws the figures and fills in the numbers below); commit the result.*

## Dam break: Martin & Moyce (1952)

A water column of width a = {cfg['scene']['column_width']} m and height 2a (n² = 2) collapses
along a dry tank {cfg['scene']['tank_length'] / cfg['scene']['column_width']:.0f}a long. The reference is
the surge-front position of Martin & Moyce (1952), Table 2, as dimensionless Z = x_front / a against
T = t sqrt(2g/a).

The case is the default config, `mpsframe run` (identical to `configs/dam_break_wc.yaml`):
{cfg['derived']['fluid_particles']} fluid particles (spacing l0 = a/{cfg['scene']['column_width'] / cfg['scene']['spacing']:.0f} = {cfg['scene']['spacing']} m),
{particles} particles in all, kernel `{cfg['kernel']['name']}` (re = {cfg['kernel']['re']} l0,
re_laplacian = {cfg['kernel']['re_laplacian']} l0), pressure `{pr['solver']}`
(c0 = {cfg['derived']['sound_speed']:.3g} m/s), viscosity `{cfg['viscosity']['model']}`, pressure
gradient `{st['gradient']}`, artificial viscosity alpha = {st['artificial_viscosity']}, to t = {cfg['time']['end']} s
(T = {cfg['time']['end'] * k:.1f}).

The front is that of the connected body: the largest x of the fluid particles that have at least
two fluid neighbours within 1.5 spacings, plus half a spacing (the `front` probe), so that single
spray particles ahead of the body do not count.

### Result

| | |
|---|---|
| run status | {status} |
| RMS(Z - Z_ref), T ≤ 3 | **{rms3:.3f}** |
| RMS(Z - Z_ref), all {len(Tr)} points (T ≤ {Tr.max():.2f}) | {rms_all:.3f} |
| largest error | {errs[worst]:+.2f} at T = {Tr[worst]:.2f} |
| steps | {steps} |
| wall time | {wall:.1f} s, of which set-up (config, scene, compilation, first step) {setup:.1f} s |
| throughput | {rate:.3g} particle-steps/s ({particles} particles, {THREADS} numba thread) |
| machine | {platform.machine()}, {os.cpu_count()} cores (shared), Python {platform.python_version()} |
| mpsframe | {ds.attrs.get('mpsframe_version', '?')}, git {git_revision()} |

![Front position against Martin & Moyce](validation/dam_break_front_position.png)

### Resolution and the converged front

This page's run is one resolution, 20 particles across (a/20). The self-convergence study
(`configs/studies/self_convergence.yaml`, [studies page](studies.md#self_convergence-what-the-front-converges-to))
runs the same case at a/20, a/40 and a/80: this front (the connected body) is not converged in
the spacing. It moves forward with every refinement (RMS over 0.5 <= T <= 3: 0.086 a from a/20
to a/40, 0.060 a from a/40 to a/80; observed order 0.53), and the RMS distance of the a/20 front
from the Richardson-extrapolated front is 0.28 a, larger than its error against the experiment
(RMS(Z) 0.113). The extrapolated WC-MPS front is 0.26 a ahead of Martin & Moyce on average; the
front of the film at least 6 mm thick moves less (PPE-MPS: 0.027 a from a/80 to a/160, order 0.34,
extrapolated front 0.14 a RMS from the experiment) but has not converged either. The agreement of the a/20 score with the experiment is
therefore partly a cancellation of a front that is slow at coarse spacings, not a converged result.

### Snapshots at T = 2 and T = 6

Particles coloured by pressure, wall layer dark grey, ghost layers light grey; the panel titles give
the exact time of the nearest output frame (frames every {cfg['output']['every']} s):
T = {ds.time.values[frames[2]] * k:.2f} and T = {ds.time.values[frames[6]] * k:.2f}.

![Dam break at T = 2 and T = 6](validation/dam_break_snapshot_pressure.png)

### Point by point

| T | Z (Martin & Moyce) | Z (mpsframe) | difference |
|---|---|---|---|
{rows}

### Commands

```bash
NUMBA_NUM_THREADS={THREADS} {' '.join(shlex.quote(c) for c in run_cmd)}
NUMBA_NUM_THREADS={THREADS} {' '.join(shlex.quote(c) for c in plot_cmd)}
```

The run printed:

```text
{summary}
```

(the whole script took {elapsed:.0f} s of wall time for the run, on a machine shared with other jobs).
"""
    PAGE.write_text(page)
    print(f"wrote {PAGE.relative_to(ROOT)}; RMS(Z) T<=3: {rms3:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
