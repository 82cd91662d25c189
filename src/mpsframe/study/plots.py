"""Charts of study results (matplotlib, written as PNG and SVG).

- :func:`accuracy_cost`: error against wall time, log-log, one marker per
  pressure solver and one colour per kernel, the Pareto front drawn;
- :func:`stability_map`: outcome over two swept axes, coloured by time to failure;
- :func:`convergence`: error against spacing per method, with the observed order
  p of a least-squares fit error ~ h^p.

Each takes the results Dataset of :mod:`mpsframe.study.results` and returns the
matplotlib Figure; :func:`plot_study` makes the charts a study file names.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "*")


def _mpl():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _values(ds, key):
    if key in ds.variables:
        return np.asarray(ds[key].values)
    raise KeyError(f"the results have no variable or coordinate {key!r}; they have: "
                   f"{', '.join(sorted(str(v) for v in ds.variables))}")


def _label(v):
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.4g}"
    return str(v)


def _axis_values(values) -> list:
    """Plain Python values of an axis coordinate; a null (NaN) value, i.e. the
    component's default, becomes the label "default"."""
    out = []
    for v in np.asarray(values).tolist():
        out.append("default" if isinstance(v, float) and math.isnan(v) else v)
    return out


def time_to_failure(ds) -> np.ndarray:
    """Failure time where the case failed numerically, the time reached where it
    completed, NaN where it did not run (config error, crash) [s]."""
    if "time_to_failure" in ds:
        t = np.asarray(ds["time_to_failure"].values, float).copy()
    else:
        st = _values(ds, "status").astype(str)
        t = np.where(st == "failed", _values(ds, "failure_time"), _values(ds, "end_time")).astype(float)
    st = _values(ds, "status").astype(str)
    t[~np.isin(st, ("completed", "failed", "interrupted"))] = np.nan
    return t


def pareto_front(cost, error):
    """Indices of the non-dominated points (no other point is both cheaper and more
    accurate), ordered by cost."""
    cost, error = np.asarray(cost, float), np.asarray(error, float)
    ok = np.flatnonzero(np.isfinite(cost) & np.isfinite(error))
    order = ok[np.lexsort((error[ok], cost[ok]))]
    front, best = [], math.inf
    for i in order:
        if error[i] < best:
            front.append(int(i))
            best = error[i]
    return front


def observed_order(h, e) -> float:
    """Slope p of the least-squares line log e = p log h + c (NaN with < 2 spacings)."""
    h, e = np.asarray(h, float), np.asarray(e, float)
    ok = np.isfinite(h) & np.isfinite(e) & (h > 0) & (e > 0)
    if np.unique(h[ok]).size < 2:
        return math.nan
    return float(np.polyfit(np.log(h[ok]), np.log(e[ok]), 1)[0])


def accuracy_cost(ds, error, cost="wall_time_s", marker_by="pressure.solver", colour_by="kernel.name", title=None):
    """Error against cost, log-log, with the Pareto front.

    Parameters
    ----------
    ds : xarray.Dataset
        Study results.
    error : str
        Metric variable on the vertical axis (e.g. ``front_rms``).
    cost : str
        Variable on the horizontal axis (default ``wall_time_s``).
    marker_by, colour_by : str
        Coordinates that choose the marker (default the pressure solver) and
        the colour (default the kernel).
    """
    plt = _mpl()
    e = np.abs(np.asarray(_values(ds, error), float))
    c = np.asarray(_values(ds, cost), float)
    ok = np.isfinite(e) & np.isfinite(c) & (e > 0) & (c > 0)
    mk = _values(ds, marker_by).astype(str) if marker_by in ds.variables else np.full(e.size, "")
    co = _values(ds, colour_by).astype(str) if colour_by in ds.variables else np.full(e.size, "")
    mk_names = sorted(set(mk[ok]))
    co_names = sorted(set(co[ok]))
    cmap = plt.get_cmap("tab10" if len(co_names) <= 10 else "tab20")
    fig, ax = plt.subplots(figsize=(7.0, 5.0), constrained_layout=True)
    for i in np.flatnonzero(ok):
        ax.scatter(c[i], e[i], marker=MARKERS[mk_names.index(mk[i]) % len(MARKERS)],
                   color=cmap(co_names.index(co[i]) % cmap.N), s=46, edgecolor="k", linewidth=0.5, zorder=3)
    front = pareto_front(np.where(ok, c, np.nan), np.where(ok, e, np.nan))
    if front:
        fx, fy = c[front], e[front]
        ax.step(np.r_[fx, fx[-1] * 1.5], np.r_[fy, fy[-1]], where="post", color="0.3", lw=1.2, ls="--", zorder=2,
                label="Pareto front")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"{cost} [{ds[cost].attrs.get('units', '')}]".replace(" []", ""))
    ax.set_ylabel(f"{error}" + (f" [{ds[error].attrs['units']}]" if ds[error].attrs.get("units", "1") != "1" else ""))
    ax.grid(True, which="both", alpha=0.3)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], ls="", marker="s", markersize=9, color=cmap(k % cmap.N), label=n) for k, n in enumerate(co_names)]
    handles += [Line2D([], [], ls="", marker=MARKERS[k % len(MARKERS)], color="0.5", markeredgecolor="k", label=n)
                for k, n in enumerate(mk_names)]
    if front:
        handles.append(Line2D([], [], color="0.3", ls="--", label="Pareto front"))
    ax.legend(handles=handles, fontsize=8, loc="best", title=f"colour: {colour_by}\nmarker: {marker_by}", title_fontsize=8)
    n_bad = int((~ok).sum())
    ax.set_title(title or f"{ds.attrs.get('study', 'study')}: accuracy vs cost"
                 + (f" ({n_bad} case(s) without a score not shown)" if n_bad else ""), fontsize=10)
    return fig


def stability_map(ds, x, y, title=None):
    """Outcome over two swept axes, coloured by time to failure.

    Cells: colour = time to failure [s] (the worst case where other axes vary);
    a completed case is marked "ok", a failed one with its failure time, a case
    that did not run (config error, crash) is grey with its status.
    """
    plt = _mpl()
    xv, yv = _axis_values(_values(ds, x)), _axis_values(_values(ds, y))
    order = lambda v: (isinstance(v, str), v)
    xs, ys = sorted(set(xv), key=order), sorted(set(yv), key=order)
    ttf = time_to_failure(ds)
    st = _values(ds, "status").astype(str)
    grid = np.full((len(ys), len(xs)), np.nan)
    text = [["" for _ in xs] for _ in ys]
    for i in range(len(xv)):
        a, b = xs.index(xv[i]), ys.index(yv[i])
        if np.isfinite(ttf[i]):
            if not np.isfinite(grid[b, a]) or ttf[i] < grid[b, a]:
                grid[b, a] = ttf[i]
                text[b][a] = "ok" if st[i] == "completed" else f"{ttf[i]:.3g} s"
            elif st[i] != "completed" and text[b][a] == "ok":
                text[b][a] = f"{ttf[i]:.3g} s"
        elif not text[b][a]:
            text[b][a] = st[i].replace("_", "\n")
    xlabels, ylabels = [_label(v) for v in xs], [_label(v) for v in ys]
    long_x = max(len(t) for t in xlabels) > 7
    fig, ax = plt.subplots(figsize=(2.0 + 1.1 * len(xs), max(3.2, 1.2 + 0.7 * len(ys)) + (0.8 if long_x else 0.0)),
                           constrained_layout=True)
    cmap = plt.get_cmap("viridis").with_extremes(bad="0.85")
    vmax = np.nanmax(grid) if np.isfinite(grid).any() else 1.0
    im = ax.imshow(np.ma.masked_invalid(grid), origin="lower", cmap=cmap, vmin=0.0, vmax=vmax, aspect="auto")
    for b in range(len(ys)):
        for a in range(len(xs)):
            v = grid[b, a]
            dark = np.isfinite(v) and v < 0.6 * vmax
            ax.text(a, b, text[b][a], ha="center", va="center", fontsize=8, color="w" if dark else "k")
    ax.set_xticks(range(len(xs)), xlabels, rotation=30 if long_x else 0, ha="right" if long_x else "center")
    ax.set_yticks(range(len(ys)), ylabels)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    fig.colorbar(im, ax=ax, label="time to failure [s]\n(end time where completed)")
    ax.set_title(title or f"{ds.attrs.get('study', 'study')}: stability map (time to failure)", fontsize=10)
    return fig


def convergence(ds, error, spacing="scene.spacing", group_by=None, title=None):
    """Error against spacing (log-log) per method, with the observed order p.

    Parameters
    ----------
    group_by : list of str, optional
        Coordinates that define a method (one line each); default the swept
        axes other than ``spacing``, else kernel and pressure solver.
    """
    plt = _mpl()
    h = np.asarray(_values(ds, spacing), float)
    e = np.abs(np.asarray(_values(ds, error), float))
    if group_by is None:
        axes = [a for a in json.loads(ds.attrs.get("axes", "[]")) if a != spacing]
        group_by = axes or [k for k in ("kernel.name", "pressure.solver") if k in ds.variables]
    keys = [tuple(_label(_values(ds, g)[i]) for g in group_by) for i in range(h.size)]
    fig, ax = plt.subplots(figsize=(7.0, 5.0), constrained_layout=True)
    orders = {}
    for k, grp in enumerate(sorted(set(keys))):
        idx = np.array([i for i in range(h.size) if keys[i] == grp])
        ok = idx[np.isfinite(e[idx]) & (e[idx] > 0) & np.isfinite(h[idx])]
        if ok.size == 0:
            continue
        ok = ok[np.argsort(h[ok])]
        p = observed_order(h[ok], e[ok])
        orders[" / ".join(grp)] = p
        lab = " / ".join(grp) + (f": p = {p:.2f}" if np.isfinite(p) else "")
        ax.plot(h[ok], e[ok], marker=MARKERS[k % len(MARKERS)], label=lab)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"{spacing} [m]")
    ax.set_ylabel(error)
    ax.grid(True, which="both", alpha=0.3)
    if orders:
        ax.legend(fontsize=8, title=" / ".join(group_by), title_fontsize=8)
    ax.set_title(title or f"{ds.attrs.get('study', 'study')}: convergence (p: observed order, error ~ h^p)", fontsize=10)
    fig.orders = orders
    return fig


def save(fig, stem, formats=("png", "svg"), dpi=150) -> list[Path]:
    """Write ``fig`` as ``stem.png`` and ``stem.svg``; return the paths."""
    plt = _mpl()
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in formats:
        p = stem.with_suffix(f".{fmt}")
        fig.savefig(p, dpi=dpi, metadata={"Date": None} if fmt == "svg" else None)
        paths.append(p)
    plt.close(fig)
    return paths


CHARTS = {"accuracy_cost": accuracy_cost, "stability": stability_map, "convergence": convergence}
_TITLES = {"accuracy_cost": "accuracy vs cost", "stability": "stability map (time to failure)",
           "convergence": "convergence (p: observed order, error ~ h^p)"}


def select(ds, where: dict):
    """The cases of ``ds`` whose coordinates equal the given values.

    Parameters
    ----------
    ds : xarray.Dataset
        Study results (dimension ``case``).
    where : dict
        ``{coordinate or variable: value}``, e.g. ``{"sweep": "ppe"}`` or
        ``{"pressure.solver": "eos"}``; floats match to a relative 1e-9.

    Returns
    -------
    xarray.Dataset
        The matching cases; KeyError naming the coordinate if ``ds`` lacks it,
        ValueError naming the values present if none matches.
    """
    keep = np.ones(ds.sizes.get("case", 0), bool)
    for key, want in (where or {}).items():
        vals = _values(ds, key)
        if vals.dtype.kind == "f" and isinstance(want, (int, float)) and not isinstance(want, bool):
            keep &= np.isclose(vals.astype(float), float(want), rtol=1e-9, atol=0.0)
        else:
            keep &= vals.astype(str) == str(want)
        if not keep.any():
            present = ", ".join(sorted({_label(v) for v in _axis_values(vals)}))
            raise ValueError(f"select {key}={want!r}: no case matches; values present: {present}")
    return ds.isel(case=np.flatnonzero(keep))


def plot_study(ds, plots: dict, out_dir, prefix="study", formats=("png", "svg")) -> list[Path]:
    """Make the charts named in a study file's ``plots`` section.

    ``plots`` maps a chart (``accuracy_cost``, ``stability``, ``convergence``,
    or any name with ``kind:`` one of them) to the keyword arguments of its
    function, plus ``select: {coordinate: value}`` to chart only the matching
    cases (e.g. one sweep); files are ``<out_dir>/<prefix>_<name>.png|svg``.
    """
    paths = []
    for name, opts in (plots or {}).items():
        opts = dict(opts or {})
        kind = opts.pop("kind", name)
        if kind not in CHARTS:
            raise ValueError(f"plots.{name}: unknown chart {kind!r}; charts: {', '.join(CHARTS)}")
        where = opts.pop("select", None)
        sub = select(ds, where) if where else ds
        if where and "title" not in opts:
            opts["title"] = (f"{ds.attrs.get('study', 'study')} ({', '.join(f'{k}={v}' for k, v in where.items())}): "
                             f"{_TITLES[kind]}")
        fig = CHARTS[kind](sub, **opts)
        paths += save(fig, Path(out_dir) / f"{prefix}_{name}", formats)
    return paths
