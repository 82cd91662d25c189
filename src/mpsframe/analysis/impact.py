"""Impact pressures and water heights against experiments: Lobovsky et al. (2014) and SPHERIC test 2.

Functions of one time series (simulated or experimental), then the validation
tables built from output files of the sensor probes.

Series conventions
------------------
A series is a pair of arrays ``t`` [s or t*] and ``p`` (any quantity). It may be
unevenly sampled and unordered; samples with a NaN are dropped (a sensor with
no fluid in reach, a row not yet written) and the rest ordered by time with a
stable sort, so that points sharing one time keep their order. Digitised curves
draw a steep rise as several points at one time: the series is read as the
polyline through the points in that order, a vertical stroke at such a time
encloses no area, and the value *at* a shared time is that of its last point
(the one the polyline leaves from).

Output files
------------
A sensor probe with ``label: L`` writes ``L`` with dims (``L_time``,
``L_point``), the sample times in ``L_time`` [s] and the sensor names in
``L_point``: pressures in Pa (``pressure_sensor``), water heights in m
(``wave_gauge``).

Sources: Lobovsky, Botia-Vera, Castellana, Mas-Soler & Souto-Iglesias (2014),
J. Fluids Struct. 48:407-434; Kleefsman, Fekken, Veldman, Iwanowski & Buchner
(2005), J. Comput. Phys. 206:363-393, and the SPHERIC test-case 2 document
(Issa & Violeau 2006).
"""

from __future__ import annotations

import json
import math

import numpy as np

G = 9.81  # [m s-2] when a file's config names none
RHO = 1000.0  # [kg m-3]

#: Lobovsky: the impact is the first p* > 0.5 at sensor 1; targets of the comparison
LOBOVSKY_IMPACT_THRESHOLD = 0.5
LOBOVSKY_IMPACT_TARGET = 0.1  # |t*_impact - t*_impact,exp|
LOBOVSKY_MEAN_WINDOW = (2.4, 7.0)  # t*
LOBOVSKY_MEAN_TARGET = 0.10  # relative error of the time-mean p*
LOBOVSKY_PEAK_WINDOW = 0.5  # t* after the impact
LOBOVSKY_NOISE_WINDOW = 0.2  # t*, width of the moving mean
LOBOVSKY_NOISE_INTERVAL = (3.0, 7.0)  # t*, after the impact peak
#: SPHERIC test 2
SPHERIC_IMPACT_THRESHOLD = 1000.0  # [Pa]
SPHERIC_OFFSET_WINDOW = (0.0, 0.3)  # [s], before the water reaches P1-P4
SPHERIC_PEAK_WINDOW = 0.1  # [s] after the impact
SPHERIC_MEAN_WINDOW = (0.5, 2.0)  # [s]


# ---------------------------------------------------------------------------
# One series
# ---------------------------------------------------------------------------
def ordered(t, p):
    """The series without NaN samples, ordered by time (stable: points at one time keep their order).

    Returns
    -------
    (ndarray, ndarray)
    """
    t = np.asarray(t, float).ravel()
    p = np.asarray(p, float).ravel()
    if t.shape != p.shape:
        raise ValueError(f"times ({t.size}) and values ({p.size}) differ in length")
    keep = np.isfinite(t) & np.isfinite(p)
    t, p = t[keep], p[keep]
    order = np.argsort(t, kind="stable")
    return t[order], p[order]


def value_at(t, p, tq):
    """Linear interpolation of an ordered series at ``tq``; NaN outside [t_0, t_n].

    At a time shared by several points, the value of the last of them.
    """
    tq = np.asarray(tq, float)
    out = np.full(tq.shape, np.nan)
    if t.size == 0:
        return out
    k = np.searchsorted(t, tq, side="right") - 1  # last sample with t_k <= tq
    inside = (tq >= t[0]) & (tq <= t[-1])
    at_end = inside & (k >= t.size - 1)
    out[at_end] = p[-1]
    mid = inside & ~at_end
    k = k[mid]
    a = (tq[mid] - t[k]) / (t[k + 1] - t[k])  # t_k <= tq < t_{k+1}
    out[mid] = p[k] + a * (p[k + 1] - p[k])
    return out


def _integral(t, p, t0, t1):
    """(integral of the polyline over [t0, t1] cut to the series span, length of that cut)."""
    if t.size < 2 or not t1 > t0:
        return 0.0, 0.0
    a = np.clip(t[:-1], t0, t1)
    b = np.clip(t[1:], t0, t1)
    w = t[1:] - t[:-1]
    seg = (w > 0) & (b > a)
    slope = (p[1:][seg] - p[:-1][seg]) / w[seg]
    fa = p[:-1][seg] + slope * (a[seg] - t[:-1][seg])
    fb = p[:-1][seg] + slope * (b[seg] - t[:-1][seg])
    covered = max(min(t1, t[-1]) - max(t0, t[0]), 0.0)
    return float(np.sum(0.5 * (fa + fb) * (b[seg] - a[seg]))), covered


def impact_time(t, p, threshold):
    """First time at which p rises above ``threshold``, linearly interpolated.

    t_i = t_{k-1} + (threshold - p_{k-1}) (t_k - t_{k-1}) / (p_k - p_{k-1}), k the
    first sample with p_k > threshold (t_0 when the series starts above it).

    Parameters
    ----------
    t, p : array_like
        The series (see the module docstring).
    threshold : float
        In the units of ``p``.

    Returns
    -------
    float
        NaN when p never exceeds the threshold.
    """
    t, p = ordered(t, p)
    above = np.nonzero(p > threshold)[0]
    if above.size == 0:
        return math.nan
    k = int(above[0])
    if k == 0 or t[k] == t[k - 1]:
        return float(t[k])
    return float(t[k - 1] + (threshold - p[k - 1]) * (t[k] - t[k - 1]) / (p[k] - p[k - 1]))


def first_peak(t, p, t_impact, window):
    """Largest sample of p in [t_impact, t_impact + window] and its time (the first, on a tie).

    Returns
    -------
    (float, float)
        (peak, its time); NaN, NaN when the window holds no sample or t_impact is NaN.
    """
    t, p = ordered(t, p)
    sel = np.nonzero((t >= t_impact) & (t <= t_impact + window))[0]
    if sel.size == 0:
        return math.nan, math.nan
    k = sel[int(np.argmax(p[sel]))]
    return float(p[k]), float(t[k])


def time_mean(t, p, t0, t1):
    """Time-weighted mean of p over [t0, t1]: (1 / (t1 - t0)) int_t0^t1 p dt, trapezoidal.

    The series is integrated as the polyline through its points, cut at t0 and t1
    by linear interpolation. Where the series does not reach t0 or t1 the mean is
    over the part it covers.

    Returns
    -------
    float
        NaN when the series covers no part of [t0, t1].
    """
    t, p = ordered(t, p)
    area, covered = _integral(t, p, t0, t1)
    return area / covered if covered > 0 else math.nan


def moving_mean(t, p, window):
    """Centred moving time mean of an ordered series at its own samples.

    m_i = (1 / |W_i|) int_{W_i} p dt over W_i = [t_i - window/2, t_i + window/2] cut
    to the series span (so m_i is biased within window/2 of the ends), by
    trapezoidal integration: a window in time, not a count of samples, so uneven
    sampling weighs nothing twice.
    """
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(t))])

    def primitive(x):  # F(x) = int_{t_0}^x p dt for t_0 <= x <= t_n
        k = np.clip(np.searchsorted(t, x, side="right") - 1, 0, t.size - 1)
        return cum[k] + 0.5 * (x - t[k]) * (p[k] + value_at(t, p, x))

    lo = np.maximum(t - 0.5 * window, t[0])
    hi = np.minimum(t + 0.5 * window, t[-1])
    width = hi - lo
    with np.errstate(invalid="ignore", divide="ignore"):
        m = (primitive(hi) - primitive(lo)) / width
    return np.where(width > 0, m, p)


def pressure_noise(t, p, window, t0, t1):
    """RMS of p minus its centred moving mean over ``window``, over [t0, t1].

    noise = ( (1 / (t1 - t0)) int_t0^t1 (p - m)^2 dt )^(1/2), m the moving time
    mean of :func:`moving_mean`; the squared residual is integrated as
    :func:`time_mean` does. Keep [t0, t1] at least window/2 inside the series.

    Returns
    -------
    float
        In the units of p.
    """
    t, p = ordered(t, p)
    if t.size < 2:
        return math.nan
    r = p - moving_mean(t, p, window)
    return math.sqrt(time_mean(t, r * r, t0, t1))


def series_rms_error(t_sim, y_sim, t_exp, y_exp, t0, t1):
    """RMS of y_sim - y_exp at the experiment's times in [t0, t1] (the simulation interpolated linearly).

    ( (1/N) sum_k (y_sim(t_k) - y_exp,k)^2 )^(1/2) over the N experimental
    samples t_k in [t0, t1] within the simulated span.

    Returns
    -------
    float
        NaN when no experimental sample lies in the common span.
    """
    ts, ys = ordered(t_sim, y_sim)
    te, ye = ordered(t_exp, y_exp)
    sel = (te >= t0) & (te <= t1)
    d = value_at(ts, ys, te[sel]) - ye[sel]
    d = d[np.isfinite(d)]
    return float(np.sqrt(np.mean(d * d))) if d.size else math.nan


def sensor_offset(t, p, t0=SPHERIC_OFFSET_WINDOW[0], t1=SPHERIC_OFFSET_WINDOW[1]):
    """A sensor's offset: the time mean of its record over [t0, t1], before the water arrives [units of p].

    The SPHERIC test-2 pressure records read a few tens of Pa below zero before the
    flow reaches the sensor (P1 -28 Pa, P3 -51 Pa over 0-0.3 s).
    """
    return time_mean(t, p, t0, t1)


def remove_offset(t, p, t0=SPHERIC_OFFSET_WINDOW[0], t1=SPHERIC_OFFSET_WINDOW[1]):
    """p minus :func:`sensor_offset` over [t0, t1] (same shape and order as ``p``)."""
    return np.asarray(p, float) - sensor_offset(t, p, t0, t1)


def t_star(t, H, g=G):
    """Lobovsky's dimensionless time t* = t sqrt(g / H) (t [s], H the column height [m])."""
    return np.asarray(t, float) * math.sqrt(g / H)


def p_star(p, H, rho=RHO, g=G):
    """Lobovsky's dimensionless pressure p* = p / (rho g H) (p [Pa], rho [kg m-3], H [m])."""
    return np.asarray(p, float) / (rho * g * H)


# ---------------------------------------------------------------------------
# Output files
# ---------------------------------------------------------------------------
def sensor_series(ds, label, name):
    """(times [s], values) of sensor ``name`` of the probe labelled ``label`` in an output dataset.

    Raises
    ------
    KeyError
        Naming what the dataset has instead.
    """
    names = _point_names(ds, label)
    if name not in names:
        raise KeyError(f"{label} has no sensor {name!r}; it has {', '.join(names)}")
    da = ds[label].isel({f"{label}_point": names.index(name)})
    return np.asarray(ds[f"{label}_time"].values, float), np.asarray(da.values, float)


def _point_names(ds, label):
    """The sensor names of the probe ``label`` (KeyError naming the file's sensor series when it has none)."""
    if label not in ds or f"{label}_point" not in ds.variables:
        have = sorted(str(v) for v in ds.data_vars if f"{v}_point" in ds.variables)
        raise KeyError(f"no sensor series {label!r} in the file; sensor series: {', '.join(have) or 'none'}")
    return [v.decode() if isinstance(v, bytes) else str(v) for v in np.atleast_1d(ds[f"{label}_point"].values)]


def run_config(ds) -> dict:
    """The resolved config stored in an output dataset ({} when absent)."""
    return json.loads(ds.attrs.get("config", "{}") or "{}")


def wall_time_per_simulated_second(ds):
    """Wall time of the run over its simulated span: wall_time_s / (t_last - t_first) [s per s].

    From the file's ``wall_time_s`` attribute and its ``time`` coordinate (the
    frames, or the probe series where they go further: a failed run samples its
    probes up to the failing step). A restarted run's ``wall_time_s`` is that of its
    last invocation, so its span starts at the frame it restarted from
    (``restart_step``). NaN when the run has not finished (``wall_time_s`` still 0)
    or has one frame.
    """
    wall = float(ds.attrs.get("wall_time_s", 0.0) or 0.0)
    t = np.asarray(ds["time"].values, float) if "time" in ds.variables else np.zeros(0)
    ok = np.isfinite(t)
    if ok.sum() < 2:
        return math.nan
    t_first = float(t[ok].min())
    if "restart_step" in ds.attrs and "step" in ds.variables:
        at = np.flatnonzero(ok & (np.asarray(ds["step"].values) == int(ds.attrs["restart_step"])))
        if at.size:
            t_first = float(t[at[-1]])
    # a failed run's probe series go on past its last frame, to the failing step
    t_last = max([float(t[ok].max())] + [float(np.nanmax(ds[name].values)) for name in ds.coords
                                         if str(name).endswith("_time") and ds[name].size])
    span = t_last - t_first
    return wall / span if wall > 0 and span > 0 else math.nan


def _fluid(ds):
    fl = run_config(ds).get("fluid", {})
    return float(fl.get("density", RHO)), float(fl.get("gravity", G))


def _rel(a, b):
    return (a - b) / b if b else math.nan


def _runs(datasets):
    """(label, dataset) pairs from one dataset, a list or a dict label -> dataset."""
    if hasattr(datasets, "data_vars"):
        return [("run", datasets)]
    if isinstance(datasets, dict):
        return list(datasets.items())
    return [(f"run {k + 1}", ds) for k, ds in enumerate(datasets)]


def _lobovsky_row(run, series, end, *, wall=math.nan, steps=None, exp=None):
    """Figures of one run (or the experiment) from {sensor: (t*, p*)}; ``end``: the last t* compared."""
    t1, p1 = series["1"]
    t3, p3 = series["3"]
    m0, m1 = LOBOVSKY_MEAN_WINDOW[0], min(LOBOVSKY_MEAN_WINDOW[1], end)
    n0, n1 = LOBOVSKY_NOISE_INTERVAL[0], min(LOBOVSKY_NOISE_INTERVAL[1], end - 0.5 * LOBOVSKY_NOISE_WINDOW)
    ti = impact_time(t1, p1, LOBOVSKY_IMPACT_THRESHOLD)
    peak, tp = first_peak(t1, p1, ti, LOBOVSKY_PEAK_WINDOW)
    row = {
        "run": run,
        "impact_t_star": ti,
        "peak_p_star": peak,
        "peak_t_star": tp,
        "mean_1": time_mean(t1, p1, m0, m1),
        "mean_3": time_mean(t3, p3, m0, m1),
        "mean_window": (m0, m1),
        "noise_1": pressure_noise(t1, p1, LOBOVSKY_NOISE_WINDOW, n0, n1),
        "noise_3": pressure_noise(t3, p3, LOBOVSKY_NOISE_WINDOW, n0, n1),
        "wall_per_sim_s": wall,
        "steps": steps,
    }
    if exp is not None:
        row["impact_dt_star"] = ti - exp["impact_t_star"]
        row["impact_within_target"] = bool(abs(row["impact_dt_star"]) <= LOBOVSKY_IMPACT_TARGET)
        row["peak_rel_error"] = _rel(peak, exp["peak_p_star"])
        for s in ("1", "3"):
            row[f"mean_{s}_rel_error"] = _rel(row[f"mean_{s}"], exp[f"mean_{s}"])
            row[f"mean_{s}_within_target"] = bool(abs(row[f"mean_{s}_rel_error"]) <= LOBOVSKY_MEAN_TARGET)
    return row


def lobovsky_series(ds, label="wall_pressure", H=None):
    """{sensor: (t*, p*)} of a Lobovsky run: t* = t sqrt(g/H), p* = p/(rho g H), rho and g from its config."""
    from mpsframe.analysis.reference import LOBOVSKY_H300

    H = LOBOVSKY_H300["H"] if H is None else H
    rho, g = _fluid(ds)
    out = {}
    for name in _point_names(ds, label):
        t, p = sensor_series(ds, label, name)
        out[name] = (t_star(t, H, g), p_star(p, H, rho, g))
    return out


def lobovsky_table(datasets, label="wall_pressure", H=None):
    """The Lobovsky et al. (2014) comparison: one row for the experiment, then one per run.

    Per row: the impact at sensor 1 (first p* > 0.5, t*), the first peak at
    sensor 1 within 0.5 t* after it, the time means of p* over 2.4 <= t* <= 7 at
    sensors 1 and 3, the noise figure at sensors 1 and 3 (RMS of p* minus its
    moving mean over 0.2 t*, over 3 <= t* <= 7), and for a run the wall time per
    simulated second and the steps. A run's row adds its differences to the
    experiment: ``impact_dt_star`` (target |dt*| <= 0.1), ``peak_rel_error``,
    ``mean_1_rel_error``, ``mean_3_rel_error`` (target 10 %) and the
    ``*_within_target`` flags. The means and noise figures of all rows end at the
    last t* that every series reaches (the digitised curves end near t* = 6.97):
    ``mean_window`` gives the interval used.

    Parameters
    ----------
    datasets : xarray.Dataset, list of them, or dict label -> Dataset
        Output files with the sensors "1" and "3" (and "4") of the probe ``label``.
    label : str
        The pressure_sensor probe's label.
    H : float, optional
        Column height [m] (default 0.3, the experiment's).

    Returns
    -------
    list of dict
    """
    from mpsframe.analysis.reference import lobovsky_pressure

    ref = {k: (da["t_star"].values, da.values) for k, da in lobovsky_pressure().items()}
    runs = [(name, ds, lobovsky_series(ds, label, H)) for name, ds in _runs(datasets)]
    for _, ds, series in runs:
        for sensor in ("1", "3"):
            if sensor not in series:
                raise KeyError(f"{label} has no sensor {sensor!r}; it has {', '.join(series)}")
    end = min(float(np.nanmax(s[k][0])) for s in [ref] + [r[2] for r in runs] for k in ("1", "3"))
    exp = _lobovsky_row("Lobovsky et al. (2014)", ref, end)
    rows = [exp]
    for name, ds, series in runs:
        steps = ds.attrs.get("steps")
        rows.append(_lobovsky_row(name, series, end, wall=wall_time_per_simulated_second(ds),
                                  steps=int(steps) if steps is not None else None, exp=exp))
    return rows


def spheric_experiment_series():
    """{sensor: (t [s], value)} of the SPHERIC test-2 record, pressures with their offset over 0-0.3 s removed."""
    from mpsframe.analysis.reference import spheric_test2_experiment

    ds = spheric_test2_experiment()
    t = ds["t"].values
    out = {}
    for name in ds.data_vars:
        v = ds[name].values
        out[name] = (t, remove_offset(t, v) if name.startswith("P") else v)
    return out


def spheric_run_end(dataset, pressure_label="box_pressure", height_label="height"):
    """The last time [s] at which a run has both its box pressures and its water heights."""
    ends = []
    for label, name in ((pressure_label, "P1"), (height_label, "H2")):
        t, _ = sensor_series(dataset, label, name)
        ends.append(float(np.nanmax(t)))
    return min(ends)


def spheric_table(dataset, pressure_label="box_pressure", height_label="height", experiment=None, t_end=None):
    """The SPHERIC test-2 comparison of one run: rows (quantity, unit, simulation, experiment, error).

    - H2, H4: RMS of the simulated minus the measured water height at the
      record's times over the simulated span [m];
    - P1, P3: the impact time (first p > 1 kPa; the record with its offset over
      0-0.3 s removed, the simulation as it is) and the difference; the first
      peak within 0.1 s after it and its relative error; the time mean over
      0.5-2 s and its relative error;
    - the wall time per simulated second.

    A run that ends before 2 s is compared over the span it covers: the water
    heights up to its end and both pressure means over 0.5 s to its end (the
    record cut at the same time), each quantity naming its interval.

    Parameters
    ----------
    dataset : xarray.Dataset
        An output file with the sensors P1, P3 of ``pressure_label`` and H2, H4
        of ``height_label``.
    experiment : dict, optional
        :func:`spheric_experiment_series` (read once for several runs).
    t_end : float, optional
        Compare up to this time [s] (several runs over a common span); default
        the run's own end.

    Returns
    -------
    list of dict
        Keys ``quantity``, ``unit``, ``simulation``, ``experiment``, ``error``
        and ``error_kind`` ("rms", "difference" or "relative").
    """
    exp = spheric_experiment_series() if experiment is None else experiment
    end = spheric_run_end(dataset, pressure_label, height_label) if t_end is None else float(t_end)
    rows = []
    for name in ("H2", "H4"):
        t, h = sensor_series(dataset, height_label, name)
        te, he = exp[name]
        t0, t1 = np.nanmin(t), min(np.nanmax(t), end)
        err = series_rms_error(t, h, te, he, t0, t1)
        rows.append(dict(quantity=f"{name} water height, RMS error over {t0:.3g}-{t1:.3g} s", unit="m",
                         simulation=math.nan, experiment=math.nan, error=err, error_kind="rms"))
    m0, m1 = SPHERIC_MEAN_WINDOW[0], min(SPHERIC_MEAN_WINDOW[1], end)
    for name in ("P1", "P3"):
        t, p = sensor_series(dataset, pressure_label, name)
        te, pe = exp[name]
        ti, tie = impact_time(t, p, SPHERIC_IMPACT_THRESHOLD), impact_time(te, pe, SPHERIC_IMPACT_THRESHOLD)
        rows.append(dict(quantity=f"{name} impact (first p > 1 kPa)", unit="s", simulation=ti, experiment=tie,
                         error=ti - tie, error_kind="difference"))
        pk, tpk = first_peak(t, p, ti, SPHERIC_PEAK_WINDOW)
        pke, tpke = first_peak(te, pe, tie, SPHERIC_PEAK_WINDOW)
        rows.append(dict(quantity=f"{name} first peak", unit="Pa", simulation=pk, experiment=pke,
                         error=_rel(pk, pke), error_kind="relative"))
        rows.append(dict(quantity=f"{name} time of the first peak", unit="s", simulation=tpk, experiment=tpke,
                         error=tpk - tpke, error_kind="difference"))
        mean, meane = time_mean(t, p, m0, m1), time_mean(te, pe, m0, m1)
        rows.append(dict(quantity=f"{name} time mean over {m0:g}-{m1:g} s", unit="Pa", simulation=mean,
                         experiment=meane, error=_rel(mean, meane), error_kind="relative"))
    rows.append(dict(quantity="wall time per simulated second", unit="s/s",
                     simulation=wall_time_per_simulated_second(dataset), experiment=math.nan, error=math.nan,
                     error_kind=""))
    return rows
