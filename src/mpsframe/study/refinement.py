"""Self-convergence of a study's results along its refinement axis (the ``refinement:`` section).

A study that sweeps a resolution key (``scene.spacing``, or a count such as
particles across with ``inverse: true``) at three or more values can declare it::

    refinement:
      axis: scene.spacing            # the swept key that refines; h = its value (1/value with inverse)
      metrics: [front_rms, front_bias]   # scalar metric variables (default: every scored one)
      curves:                        # per-frame series compared on one common grid (needs keep_outputs)
        front:
          variable: front_position   # a per-frame output variable [m]
          dam_break_units: true      # T = t sqrt(2 g / a) on the grid, Z = x / a
          grid: [0.0, 3.0, 0.02]     # start, stop, step of the common grid (T here; seconds otherwise)
          window: [0.5, 3.0]         # range of the global (RMS) result
          points: martin_moyce       # pointwise results at Martin & Moyce's T <= grid stop, or a list

:func:`add_convergence` groups the completed cases by the other swept keys (and
the sweep), runs :mod:`mpsframe.study.convergence` on each group with at least
three distinct spacings and adds the results to the study Dataset (dimension
``case``; curves on their own grid dimension), with units, so that they are
written to the study's netCDF. Every added variable carries the attribute
``convergence_of`` (the metric or curve it belongs to).
"""

from __future__ import annotations

import json
import math
from typing import Literal, Optional, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from mpsframe.study.convergence import curve_convergence, self_convergence

#: metric variables left out of the default ``metrics`` (outcomes, not discretised quantities)
NOT_REFINED = ("time_to_failure", "failed", "survived_fraction", "mass_drift")


class CurveSpec(BaseModel):
    """One curve of a ``refinement:`` section."""

    model_config = ConfigDict(extra="forbid")
    variable: str = Field("front_position", description="output variable: per frame (dims: time) or a sensor's time series "
                                                         "(dims: its own time, then e.g. the sensor points; choose one with select)")
    select: dict[str, Union[str, int]] = Field(
        default_factory=dict, description="dimension -> coordinate value (e.g. {wall_pressure_point: '1'} or {dim: x}) "
                                          "picking one series of a variable with more dimensions than its time")
    min_thickness: Optional[float] = Field(
        None, gt=0, description="with variable front_position: the front where the film is at least this thick [m], "
                                "from the stored positions, instead of the probe's")
    dam_break_units: bool = Field(False, description="grid in T = t sqrt(2 g / a), values divided by a (Z = x / a)")
    grid: tuple[float, float, float] = Field(..., description="start, stop, step of the common grid (T, or t [s])")
    window: Optional[tuple[float, float]] = Field(None, description="grid range of the global (RMS) result; default the whole grid")
    points: Union[Literal["martin_moyce"], list[float], None] = Field(
        None, description="grid values of the pointwise results; martin_moyce = the T of Martin & Moyce (1952) Table 2 within the grid")


class RefinementSpec(BaseModel):
    """The ``refinement:`` section of a study file."""

    model_config = ConfigDict(extra="forbid")
    axis: str = Field("scene.spacing", description="the swept key that refines the resolution")
    inverse: bool = Field(False, description="h = 1 / value (the axis is a count such as particles across), else h = value")
    metrics: Optional[list[str]] = Field(None, description="scalar metric variables; default every scored metric but outcomes")
    group_by: Optional[list[str]] = Field(None, description="coordinates that define one refinement series; default the other swept keys and the sweep")
    curves: dict[str, CurveSpec] = Field(default_factory=dict, description="name -> per-frame series compared on a common grid")
    allow_oscillatory: bool = Field(False, description="report Celik et al.'s formal order for oscillatory convergence instead of NaN")


def _groups(ds, spec: RefinementSpec) -> tuple[list, list]:
    """(group keys, case indices per group) of the completed cases."""
    axes = json.loads(ds.attrs.get("axes", "[]"))
    sweeps = json.loads(ds.attrs.get("sweeps", "{}") or "{}")
    by = spec.group_by
    if by is None:
        by = [a for a in axes if a != spec.axis] + (["sweep"] if sweeps and "sweep" in ds.variables else [])
    missing = [g for g in by if g not in ds.variables]
    if missing:
        raise KeyError(f"refinement.group_by: the results have no coordinate {', '.join(missing)}")
    st = np.asarray(ds["status"].values).astype(str) if "status" in ds.variables else np.full(ds.sizes["case"], "completed")
    keys = [tuple(str(ds[g].values[i]) for g in by) for i in range(ds.sizes["case"])]
    order = sorted(set(keys))
    idx = [np.array([i for i in range(len(keys)) if keys[i] == k and st[i] == "completed"], int) for k in order]
    return order, idx


def spacing_of(ds, spec: RefinementSpec) -> np.ndarray:
    """The representative spacing h of every case (the axis value, or its inverse)."""
    if spec.axis not in ds.variables:
        raise KeyError(f"refinement.axis: the results have no coordinate {spec.axis!r}")
    v = np.asarray(ds[spec.axis].values, float)
    return 1.0 / v if spec.inverse else v


def _metric_vars(ds, spec):
    if spec.metrics is not None:
        missing = [m for m in spec.metrics if m not in ds.variables]
        if missing:
            raise KeyError(f"refinement.metrics: the results have no variable {', '.join(missing)}")
        return list(spec.metrics)
    return [v for v in ds.data_vars if "metric" in ds[v].attrs and v not in NOT_REFINED and ds[v].notnull().any()]


def _curve_grid(cs: CurveSpec):
    start, stop, step = cs.grid
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    return start + step * np.arange(n)


def curve_points(cs: CurveSpec) -> np.ndarray:
    """The grid values of a curve's pointwise results."""
    if cs.points is None:
        return np.zeros(0)
    if cs.points == "martin_moyce":
        from mpsframe.analysis.reference import martin_moyce_front

        T, _ = martin_moyce_front()
        return T[(T >= cs.grid[0]) & (T <= cs.grid[1])]
    return np.asarray(cs.points, float)


def read_curve(path, cs: CurveSpec) -> tuple[np.ndarray, str]:
    """A curve of one case's output file on the common grid (NaN outside the run), and its units."""
    from mpsframe.analysis.metrics import thick_front_series
    from mpsframe.io.reader import open_output

    grid = _curve_grid(cs)
    with open_output(path, dask=False) as ds:
        cfg = json.loads(ds.attrs["config"])
        t = np.asarray(ds["time"].values, float)
        if cs.min_thickness is not None:
            y, units = thick_front_series(ds, cs.min_thickness), "m"
        else:
            if cs.variable not in ds.variables:
                raise KeyError(f"refinement curve: the output {path} has no variable {cs.variable!r}")
            t, y, units = _series(ds, cs, path)
    if cs.dam_break_units:
        a, g = cfg["scene"]["column_width"], cfg["fluid"]["gravity"]
        t, y, units = t * math.sqrt(2 * g / a), y / a, "1"
    ok = np.isfinite(y)
    return np.interp(grid, t[ok], y[ok], left=np.nan, right=np.nan), units


def _series(ds, cs: CurveSpec, path):
    """(time, values, units) of ``cs.variable``: its first dimension is its time (``time``
    for per-frame variables, a sensor's own sample time otherwise); ``cs.select`` picks one
    value along each further dimension."""
    da = ds[cs.variable]
    unknown = [d for d in cs.select if d not in da.dims]
    if unknown:
        raise KeyError(f"refinement curve {cs.variable!r}: select names {', '.join(unknown)}, which are not dimensions "
                       f"of it in {path}; its dimensions: {', '.join(da.dims)}")
    if cs.select:
        da = da.sel(**cs.select)
    if da.ndim != 1:
        raise KeyError(f"refinement curve {cs.variable!r}: {da.ndim} dimensions ({', '.join(da.dims)}) left in {path}; "
                       "choose one value along each but the time with select")
    tdim = da.dims[0]
    t = np.asarray(ds[tdim].values, float) if tdim in ds.variables else np.asarray(ds["time"].values, float)
    return t, np.asarray(da.values, float), da.attrs.get("units", "")


def _attrs(units, of, long_name):
    return {"units": units, "convergence_of": of, "long_name": long_name}


def _store(out: dict, idx, h, est, fitted_order, distance) -> None:
    """Write one group's convergence estimate ``est`` (order, GCI fine and medium) into the
    per-case arrays of ``out``; ``distance`` is ordered from the finest resolution."""
    out["observed_order"][idx] = est.order
    out["gci_fine"][idx] = est.gci_fine_abs
    out["gci_medium"][idx] = est.gci_medium_abs
    out["difference_order"][idx] = fitted_order
    out["distance"][idx[np.argsort(h[idx])]] = distance


def add_convergence(ds, spec: RefinementSpec, curves: Optional[dict] = None):
    """The study Dataset with the self-convergence results added.

    Parameters
    ----------
    ds : xarray.Dataset
        Study results (:func:`mpsframe.study.results.build_dataset`).
    spec : RefinementSpec
    curves : dict, optional
        ``{curve name: (case, grid) array}``; default read from each case's
        output file (``output_path``).

    Returns
    -------
    xarray.Dataset
        Per scalar metric ``m`` (dimension ``case``, the value of the case's
        group): ``m_observed_order``, ``m_extrapolated``, ``m_gci_fine``,
        ``m_gci_medium`` (units of m), ``m_distance`` (m - m_extrapolated),
        ``m_difference_order`` (slope of log|successive differences| against
        log h), ``m_convergence`` (verdict). Per curve ``c``: the curves ``c``
        and ``c_extrapolated`` on ``c_grid``, the global ``c_observed_order``,
        ``c_gci_fine``, ``c_gci_medium``, ``c_distance`` (RMS over the window),
        ``c_convergence``; pointwise on ``c_point``: ``c_point_order``,
        ``c_point_extrapolated``, ``c_point_gci_fine``, ``c_point_convergence``,
        and ``c_reference`` where the points are Martin & Moyce's.
    """
    ds = ds.copy()
    n = ds.sizes["case"]
    h = spacing_of(ds, spec)
    keys, groups = _groups(ds, spec)
    for m in _metric_vars(ds, spec):
        units = ds[m].attrs.get("units", "1")
        vals = np.asarray(ds[m].values, float)
        out = {k: np.full(n, np.nan) for k in ("observed_order", "extrapolated", "gci_fine", "gci_medium", "distance",
                                              "difference_order")}
        verdict = np.full(n, "", dtype=object)
        for idx in groups:
            idx = idx[np.isfinite(vals[idx])]
            if np.unique(h[idx]).size < 3 or np.unique(h[idx]).size != idx.size:
                continue
            c = self_convergence(h[idx], vals[idx], allow_oscillatory=spec.allow_oscillatory)
            f = c.finest
            out["extrapolated"][idx] = f.extrapolated
            _store(out, idx, h, f, c.fitted_order, c.distance)
            verdict[idx] = f.verdict
        names = {
            "observed_order": ("1", f"observed order of {m} from the three finest resolutions (Celik et al. 2008)"),
            "extrapolated": (units, f"Richardson-extrapolated {m} of the case's refinement series"),
            "gci_fine": (units, f"grid convergence index of the finest resolution, F_s = 1.25, in the units of {m}"),
            "gci_medium": (units, f"grid convergence index of the second finest resolution, in the units of {m}"),
            "distance": (units, f"{m} minus its extrapolated value"),
            "difference_order": ("1", f"slope of log|successive differences of {m}| against log h"),
        }
        for k, (u, ln) in names.items():
            ds[f"{m}_{k}"] = ("case", out[k], _attrs(u, m, ln))
        ds[f"{m}_convergence"] = ("case", verdict, {"convergence_of": m, "long_name": f"convergence of {m}: monotonic | "
                                                    "oscillatory | oscillatory_divergent | divergent | converged | undefined"})
    for name, cs in spec.curves.items():
        _add_curve(ds, name, cs, spec, h, groups, None if curves is None else curves.get(name))
    ds.attrs["refinement"] = json.dumps(spec.model_dump(mode="json"))
    return ds


def _add_curve(ds, name, cs, spec, h, groups, given):
    n = ds.sizes["case"]
    grid = _curve_grid(cs)
    pts = curve_points(cs)
    yu = "1" if cs.dam_break_units else ("m" if cs.variable == "front_position" else "")
    if given is None:
        if "output_path" not in ds.variables:
            raise KeyError(f"refinement.curves.{name}: the results have no output_path (keep_outputs: true is needed)")
        paths = np.asarray(ds["output_path"].values).astype(str)
        given = np.full((n, grid.size), np.nan)
        for idx in groups:
            for i in idx:
                if paths[i]:
                    given[i], yu = read_curve(paths[i], cs)
    vals = np.asarray(given, float)
    ext = np.full((n, grid.size), np.nan)
    glob = {k: np.full(n, np.nan) for k in ("observed_order", "gci_fine", "gci_medium", "distance", "difference_order")}
    verdict = np.full(n, "", dtype=object)
    pord, pext, pgci = (np.full((n, pts.size), np.nan) for _ in range(3))
    pver = np.full((n, pts.size), "", dtype=object)
    for idx in groups:
        idx = idx[np.any(np.isfinite(vals[idx]), axis=1)]
        if np.unique(h[idx]).size < 3 or np.unique(h[idx]).size != idx.size:
            continue
        cc = curve_convergence(h[idx], grid, vals[idx], cs.window, pts, allow_oscillatory=spec.allow_oscillatory)
        ext[idx] = cc.extrapolated
        _store(glob, idx, h, cc, cc.fitted_order, cc.distance)
        verdict[idx] = cc.verdict
        for j, g in enumerate(cc.pointwise):
            pord[idx, j], pext[idx, j], pgci[idx, j], pver[idx, j] = g.order, g.extrapolated, g.gci_fine_abs, g.verdict
    gdim, pdim = f"{name}_grid", f"{name}_point"
    xu = "1" if cs.dam_break_units else "s"
    ds.coords[gdim] = (gdim, grid, {"units": xu, "long_name": "T = t sqrt(2 g / a)" if cs.dam_break_units else "time"})
    if len(pts):
        ds.coords[pdim] = (pdim, pts, {"units": xu, "long_name": f"grid values of the pointwise results of {name}"})
    what = f"{cs.variable}" + (f" (film >= {cs.min_thickness} m)" if cs.min_thickness else "") + (" / a" if cs.dam_break_units else "")
    ds[name] = (("case", gdim), vals, _attrs(yu, name, f"{what} on the common grid"))
    ds[f"{name}_extrapolated"] = (("case", gdim), ext, _attrs(yu, name, f"Richardson-extrapolated {what}, global order"))
    win = cs.window or (cs.grid[0], cs.grid[1])
    longs = {"observed_order": ("1", f"global observed order of {name} (RMS of successive differences, {win[0]:g}-{win[1]:g})"),
             "gci_fine": (yu, f"RMS grid convergence index of the finest curve, F_s = 1.25"),
             "gci_medium": (yu, "RMS grid convergence index of the second finest curve"),
             "distance": (yu, f"RMS over {win[0]:g}-{win[1]:g} of the curve minus the extrapolated curve"),
             "difference_order": ("1", "slope of log(RMS successive difference) against log h")}
    for k, (u, ln) in longs.items():
        ds[f"{name}_{k}"] = ("case", glob[k], _attrs(u, name, ln))
    ds[f"{name}_convergence"] = ("case", verdict, {"convergence_of": name, "long_name": f"global convergence of {name}"})
    if not len(pts):  # no pointwise results (and no empty string variable, which netCDF cannot write)
        return
    ds[f"{name}_point_order"] = (("case", pdim), pord, _attrs("1", name, "pointwise observed order"))
    ds[f"{name}_point_extrapolated"] = (("case", pdim), pext, _attrs(yu, name, "pointwise extrapolated value"))
    ds[f"{name}_point_gci_fine"] = (("case", pdim), pgci, _attrs(yu, name, "pointwise GCI of the finest resolution"))
    ds[f"{name}_point_convergence"] = (("case", pdim), pver, {"convergence_of": name, "long_name": "pointwise convergence"})
    if cs.points == "martin_moyce" and cs.dam_break_units:
        from mpsframe.analysis.reference import martin_moyce_front

        T, Z = martin_moyce_front()
        ds[f"{name}_reference"] = (pdim, np.interp(pts, T, Z), _attrs("1", name, "Martin & Moyce (1952) Table 2, Z = x / a"))
