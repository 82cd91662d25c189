"""Does the particle numbering decay during a run, and what does it cost? (issue 7: reordering)

Runs a config to ``--t-end`` (no output), then times the three neighbour passes of a
WC-MPS step (fused viscous + artificial viscosity, number density + surface asymmetry,
p_hat pressure gradient; best of 40 calls, one thread) twice on the same state: in the
numbering the run has reached, and after renumbering every particle along the Morton
curve (new arrays, neighbour list rebuilt), as a step-time bound on what periodic
renumbering could gain. Also prints a locality figure: the share of neighbour pairs whose
indices differ by less than 256.

    python benchmarks/bench_particle_order.py [--config configs/dam_break_wc.yaml] [--across 86] [--t-end 0.4]
    python benchmarks/bench_particle_order.py --config configs/laminar_channel.yaml --across 0 --t-end 6
    python benchmarks/bench_particle_order.py --random   # a random numbering at t = 0: the worst case
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
A = 0.05715


def _time_passes(sim, pos, vel, pres, kind, nl, fluid):
    """Best-of-40 wall time [ms] of each neighbour pass on the given arrays."""
    n, d = pos.shape
    acc, grad = np.zeros((n, d)), np.zeros((n, d))
    nd_out, asym = np.zeros(n), np.zeros(n)
    ops = sim.ops

    def viscous():
        sim.viscosity.loops.viscous_artificial_acceleration(pos, vel, vel, kind, nl.start, nl.short_end, nl.index, fluid, 1e-6, True,
                                            sim.re_lap, sim.n0_lap, sim.lam, 0.1, sim.sound_speed, sim.l0, sim.re,
                                            sim.n0, sim.period, acc)

    def density():
        ops.number_density_asymmetry(pos, nl.start, nl.short_end, nl.index, fluid, sim.re, sim.n0, sim.l0, sim.period,
                                     nd_out, asym)

    def gradient():
        sim.gradient.loops.pressure_gradient_difference(pos, nl.start, nl.short_end, nl.index, fluid, pres, sim.re, sim.n0, sim.period,
                                         grad)

    out = []
    for fn in (viscous, density, gradient):
        fn()
        best = np.inf
        for _ in range(40):
            t0 = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t0)
        out.append(1e3 * best)
    return out


def _locality(nl, n):
    rows = np.repeat(np.arange(n), np.diff(nl.start[: n + 1]))
    return float(np.mean(np.abs(rows - nl.index[: rows.size]) < 256))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(ROOT / "configs" / "dam_break_wc.yaml"))
    ap.add_argument("--across", type=int, default=86, help="dam break: particles across the column (0: keep the config's spacing)")
    ap.add_argument("--t-end", type=float, default=0.4)
    ap.add_argument("--random", action="store_true", help="start from a random numbering instead of running")
    args = ap.parse_args(argv)

    import numba

    import mpsframe.scenes.layout as layout
    from mpsframe.config import load_config
    from mpsframe.neighbors.cell_list import build_neighbor_list
    from mpsframe.simulation import Simulation

    numba.set_num_threads(1)
    morton = layout.morton_order
    if args.random:
        layout.morton_order = lambda pos, cell: np.random.default_rng(0).permutation(len(pos))
    over = [("time.end", 1e9), ("output.every", 1e9)]
    if args.across:
        over.append(("scene.spacing", A / args.across))
    sim = Simulation(load_config(args.config, over))
    layout.morton_order = morton
    t0 = time.perf_counter()
    while sim.time < (0.0 if args.random else args.t_end):
        dt, _ = sim.compute_dt()
        sim.step(dt)
    print(f"ran to t = {sim.time:.4g} s in {sim.steps} steps, {time.perf_counter() - t0:.0f} s wall")
    st = sim.state
    radius, short = max(sim.re, sim.re_lap) + sim.skin, sim.re + sim.skin
    lo, hi = sim.layout.grid_lo, sim.layout.grid_hi
    nl = build_neighbor_list(st.position, sim.active_mask, radius, lo, hi, sim.period, sim.query_mask, short_radius=short)
    now = _time_passes(sim, st.position, st.velocity, st.pressure, st.kind, nl, sim.fluid_idx)
    order = morton(st.position, 2.0 * sim.l0)
    inverse = np.empty_like(order)
    inverse[order] = np.arange(order.size)
    pos = np.ascontiguousarray(st.position[order])
    nl2 = build_neighbor_list(pos, sim.active_mask[order], radius, lo, hi, sim.period, sim.query_mask[order],
                              short_radius=short)
    renumbered = _time_passes(sim, pos, np.ascontiguousarray(st.velocity[order]), st.pressure[order].copy(),
                              st.kind[order].copy(), nl2, np.sort(inverse[sim.fluid_idx]))
    n = st.capacity
    print(f"{n} particles; locality (share of pairs with |i - j| < 256): {_locality(nl, n):.3f} as run, "
          f"{_locality(nl2, n):.3f} renumbered")
    for label, t in (("as run", now), ("Morton-renumbered", renumbered)):
        print(f"{label:>18}: viscous {t[0]:.2f} ms, number density {t[1]:.2f} ms, gradient {t[2]:.2f} ms, sum {sum(t):.2f} ms")
    print(f"ratio as run / renumbered: {sum(now) / sum(renumbered):.3f}")


if __name__ == "__main__":
    main()
