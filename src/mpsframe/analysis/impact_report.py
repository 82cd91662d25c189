"""Validation table and charts of impact runs (``python -m mpsframe.analysis.impact_report``).

Two cases, from the output files of their configs:

- ``lobovsky``: the dam break of Lobovsky et al. (2014), H = 300 mm
  (``configs/lobovsky_wc.yaml``, ``configs/lobovsky_ppe.yaml``); the pressure
  sensors 1, 3, 4 on the downstream wall against the experiment's curves, p*
  against t*;
- ``spheric``: SPHERIC test 2, the 3D dam break on a box (Kleefsman et al.
  2005, ``configs/spheric_test2.yaml``); pressures P1-P8 and water heights
  H1-H4 against the MARIN record.

Usage (several runs, e.g. two resolutions or both solvers, on one chart)::

    python -m mpsframe.analysis.impact_report lobovsky lobovsky_wc.nc lobovsky_ppe.nc --labels WC PPE --out report
    python -m mpsframe.analysis.impact_report spheric spheric_test2.nc --out report

Each writes ``<out>/<case>.md`` (the table of :func:`mpsframe.analysis.impact.lobovsky_table`
or :func:`~mpsframe.analysis.impact.spheric_table`, in markdown) and one PNG per
sensor (``<out>/<case>_<sensor>.png``), and prints the table. Without run files
the table and charts hold the experiment alone.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from mpsframe.analysis import impact


# ---------------------------------------------------------------------------
# Charts
# ---------------------------------------------------------------------------
def sensor_figure(runs, experiment, *, xlabel, ylabel, title, experiment_label, xlim=None):
    """One sensor: the runs (labelled lines) against the experiment (black).

    Parameters
    ----------
    runs : list of (str, ndarray, ndarray)
        (label, t, y) of each run.
    experiment : (ndarray, ndarray)
        (t, y) of the experiment, drawn as its polyline.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0), constrained_layout=True)
    te, ye = impact.ordered(*experiment)
    ax.plot(te, ye, "-", color="k", lw=1.5, label=experiment_label, zorder=2)
    for k, (label, t, y) in enumerate(runs):
        t, y = impact.ordered(t, y)
        ax.plot(t, y, "-", color=f"C{k}", lw=0.9, label=label, zorder=3)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    if xlim is not None:
        ax.set_xlim(*xlim)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def lobovsky_figures(runs, label="wall_pressure", H=None):
    """{sensor: figure} of p* against t* at the sensors 1, 3, 4; ``runs``: list of (label, Dataset)."""
    from mpsframe.analysis.reference import LOBOVSKY_H300, lobovsky_pressure

    ref = lobovsky_pressure()
    series = [(name, impact.lobovsky_series(ds, label, H)) for name, ds in runs]
    figs = {}
    for sensor, da in ref.items():
        z = LOBOVSKY_H300["sensor_z"][sensor]
        figs[sensor] = sensor_figure(
            [(name, *s[sensor]) for name, s in series if sensor in s], (da["t_star"].values, da.values),
            xlabel="t* = t $\\sqrt{g/H}$", ylabel="p* = p / ($\\rho$ g H)",
            title=f"Lobovsky et al. (2014), H = 300 mm: sensor {sensor} (z = {1000 * z:g} mm)",
            experiment_label="experiment (Lobovsky et al. 2014)", xlim=(0, 7))
    return figs


def spheric_figures(runs, labels=("box_pressure", "box_top_pressure", "height"), experiment=None):
    """{sensor: figure} of the SPHERIC test-2 sensors P1-P8 [kPa] and H1-H4 [m] against time
    (up to the runs' last frame; the whole record without runs). A run's sensor is looked up by
    its name in the sensor series ``labels``."""
    exp = impact.spheric_experiment_series() if experiment is None else experiment
    ends = [float(ds["time"].values.max()) for _, ds in runs if "time" in ds.variables and ds.sizes["time"]]
    t_max = max(ends) if ends else 7.4
    figs = {}
    for sensor, (te, ye) in exp.items():
        pressure = sensor.startswith("P")
        sims = []
        for name, ds in runs:
            lab = next((lab for lab in labels if lab in ds and f"{lab}_point" in ds.variables
                        and sensor in impact._point_names(ds, lab)), None)
            if lab is not None:
                t, y = impact.sensor_series(ds, lab, sensor)
                sims.append((name, t, y / 1000.0 if pressure else y))
        figs[sensor] = sensor_figure(
            sims, (te, ye / 1000.0 if pressure else ye), xlabel="t [s]",
            ylabel="p [kPa]" if pressure else "water height [m]",
            title=f"SPHERIC test 2: {sensor}" + (" (record less its offset over 0-0.3 s)" if pressure else ""),
            experiment_label="experiment (Kleefsman et al. 2005)", xlim=(0, t_max))
    return figs


# ---------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------
def _f(x, fmt):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return ""
    return format(x, fmt)


def _pct(x):
    return _f(100 * x, "+.1f") + " %" if x is not None and math.isfinite(x) else ""


def _mark(flag):
    return "" if flag is None else (" (within)" if flag else " (outside)")


def lobovsky_markdown(rows) -> str:
    """The rows of :func:`mpsframe.analysis.impact.lobovsky_table` as a markdown table."""
    m0, m1 = rows[0]["mean_window"]
    head = ["run", "t* impact (1)", "dt* vs exp.", "p* peak (1)", "t* peak", "peak vs exp.",
            f"mean p* (1), {m0:g}-{m1:.3g}", "vs exp.", "mean p* (3)", "vs exp.", "noise (1)", "noise (3)",
            "wall s / simulated s", "steps"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["run"], _f(r["impact_t_star"], ".3f"),
                 _f(r.get("impact_dt_star"), "+.3f") + _mark(r.get("impact_within_target")),
                 _f(r["peak_p_star"], ".3f"), _f(r["peak_t_star"], ".3f"), _pct(r.get("peak_rel_error")),
                 _f(r["mean_1"], ".3f"), _pct(r.get("mean_1_rel_error")) + _mark(r.get("mean_1_within_target")),
                 _f(r["mean_3"], ".3f"), _pct(r.get("mean_3_rel_error")) + _mark(r.get("mean_3_within_target")),
                 _f(r["noise_1"], ".3f"), _f(r["noise_3"], ".3f"), _f(r["wall_per_sim_s"], ".4g"),
                 "" if r["steps"] is None else str(r["steps"])]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    lines.append(f"Targets: |dt* impact| <= {impact.LOBOVSKY_IMPACT_TARGET:g}, mean p* within "
                 f"{100 * impact.LOBOVSKY_MEAN_TARGET:g} %. Noise: RMS of p* minus its moving mean over "
                 f"{impact.LOBOVSKY_NOISE_WINDOW:g} t*, over {impact.LOBOVSKY_NOISE_INTERVAL[0]:g} <= t* <= "
                 f"{m1 - 0.5 * impact.LOBOVSKY_NOISE_WINDOW:.3g}.")
    return "\n".join(lines) + "\n"


_UNIT_FORMAT = {"s": ".4f", "m": ".4f", "Pa": ".0f"}


def spheric_markdown(tables) -> str:
    """{run label: rows of :func:`mpsframe.analysis.impact.spheric_table`} as one markdown table."""
    labels = list(tables)
    head = ["quantity", "unit", "experiment"] + [x for lab in labels for x in (lab, "error")]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    first = tables[labels[0]] if labels else []
    for k, row in enumerate(first):
        fmt = _UNIT_FORMAT.get(row["unit"], ".4g")
        cells = [row["quantity"], row["unit"], _f(row["experiment"], fmt)]
        for lab in labels:
            r = tables[lab][k]
            err = _pct(r["error"]) if r["error_kind"] == "relative" else _f(r["error"], ("+" if r["error_kind"] == "difference" else "") + fmt)
            cells += [_f(r["simulation"], fmt), err]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def spheric_experiment_markdown(experiment=None) -> str:
    """The record's own figures at P1-P4 (offset removed): impact, first peak, mean over 0.5-2 s."""
    exp = impact.spheric_experiment_series() if experiment is None else experiment
    m0, m1 = impact.SPHERIC_MEAN_WINDOW
    lines = ["| sensor | first p > 1 kPa [s] | first peak [Pa] | at [s] | mean "
             f"{m0:g}-{m1:g} s [Pa] |", "|---|---|---|---|---|"]
    for s in ("P1", "P2", "P3", "P4"):
        t, p = exp[s]
        ti = impact.impact_time(t, p, impact.SPHERIC_IMPACT_THRESHOLD)
        pk, tp = impact.first_peak(t, p, ti, impact.SPHERIC_PEAK_WINDOW)
        lines.append(f"| {s} | {ti:.4f} | {pk:.0f} | {tp:.3f} | {impact.time_mean(t, p, m0, m1):.0f} |")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------
def _open(paths, labels):
    from mpsframe.io.reader import open_output

    if labels and len(labels) != len(paths):
        raise SystemExit(f"--labels: {len(labels)} given for {len(paths)} run files")
    labels = labels or [Path(p).stem for p in paths]
    return [(lab, open_output(p)) for lab, p in zip(labels, paths)]


def main(argv=None) -> int:
    from mpsframe.analysis.plotting import save
    from mpsframe.io.reader import unlock_hdf5

    unlock_hdf5()  # before netCDF4 starts HDF5: read a file that a run is writing
    ap = argparse.ArgumentParser(prog="python -m mpsframe.analysis.impact_report", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="case", required=True)
    for case, text in (("lobovsky", "Lobovsky et al. (2014) dam break, H = 300 mm: wall pressures"),
                       ("spheric", "SPHERIC test 2: box pressures and water heights")):
        a = sub.add_parser(case, help=text)
        a.add_argument("runs", nargs="*", metavar="RUN.nc", help="output files (none: the experiment alone)")
        a.add_argument("--labels", nargs="+", help="one legend label per run (default the file names)")
        a.add_argument("--out", default=".", help="folder for the table (<case>.md) and charts (default .)")
        if case == "lobovsky":
            a.add_argument("--label", default="wall_pressure", help="the pressure_sensor probe's label")
            a.add_argument("--H", type=float, default=None, help="column height [m] (default 0.3)")
        else:
            a.add_argument("--pressure-label", default="box_pressure",
                           help="label of the pressure_sensor probe with P1-P4 (the box face)")
            a.add_argument("--top-label", default="box_top_pressure",
                           help="label of the pressure_sensor probe with P5-P8 (the box top; charts only)")
            a.add_argument("--height-label", default="height", help="the wave_gauge probe's label")
    args = ap.parse_args(argv)
    runs = _open(args.runs, args.labels)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        if args.case == "lobovsky":
            text = lobovsky_markdown(impact.lobovsky_table(dict(runs), args.label, args.H))
            figs = lobovsky_figures(runs, args.label, args.H)
        else:
            exp = impact.spheric_experiment_series()
            # one span for every run, so that each row compares the runs over the same interval
            end = min((impact.spheric_run_end(ds, args.pressure_label, args.height_label) for _, ds in runs),
                      default=None)
            tables = {lab: impact.spheric_table(ds, args.pressure_label, args.height_label, exp, t_end=end)
                      for lab, ds in runs}
            text = (spheric_markdown(tables) + "\n" if tables else "") + spheric_experiment_markdown(exp)
            figs = spheric_figures(runs, (args.pressure_label, args.top_label, args.height_label), exp)
    except KeyError as exc:
        print(f"mpsframe: {exc.args[0]}", file=sys.stderr)
        return 2
    finally:
        for _, ds in runs:
            ds.close()
    (out / f"{args.case}.md").write_text(text)
    for sensor, fig in figs.items():
        save(fig, out / f"{args.case}_{sensor}", formats=("png",))
    print(text, end="")
    print(f"wrote {out / (args.case + '.md')} and {len(figs)} charts", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
