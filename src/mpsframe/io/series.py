"""Time series in the output file: each on its own unlimited dimension, appended at every frame.

The components declare their series (``series_variables``, scope ``"series"``
of :mod:`mpsframe.variables`) and hand over their buffered samples at every
frame (``drain_series``). For each series ``S`` (e.g. ``wall_pressure_time``)
the file holds:

- the unlimited dimension ``S`` and its coordinate variable ``S(S)``: the
  simulated time of each sample [s];
- the series' variables ``V(S, *dims)``; their trailing dimensions and the
  static coordinates of the declaration (point names, positions) are written
  once, when the file is created;
- the attribute ``valid_samples`` of ``S``: how many samples belong to the run
  (rewritten at every frame and at the close). Samples beyond it are left over
  from a run that a restart continued from an earlier point (netCDF cannot
  shorten a dimension), and :func:`mpsframe.io.reader.open_output` leaves them
  out;
- ``restart_series_samples_S(time)``: the samples in the file at the end of each
  frame, from which a restart that appends to the file continues.

Samples taken after the last frame (a run ended by Ctrl-C or a numerical
failure between two frames) are written when the writer closes the file.
"""

from __future__ import annotations

import numpy as np

from mpsframe.errors import RestartError
from mpsframe.io.reader import VALID_SAMPLES

#: per-frame count of the samples of a series in the file (for restarts)
COUNT_PREFIX = "restart_series_samples_"


def _set_attrs(v, attrs: dict) -> None:
    for a, val in attrs.items():
        v.setncattr(a, val)


def _write_coordinate(ds, name, dims, values, attrs) -> None:
    values = np.asarray(values)
    if values.dtype.kind in "USO":  # names: variable-length strings
        v = ds.createVariable(name, str, dims)
        flat = values.astype(str).ravel()
        for k, text in enumerate(flat):
            v[np.unravel_index(k, values.shape)] = text
    else:
        v = ds.createVariable(name, "f8", dims)
        v[...] = values.astype(float)
    _set_attrs(v, attrs)


class SeriesOutput:
    """Declares and appends the time series of a run's components (module docstring).

    Parameters
    ----------
    ds : netCDF4.Dataset
        The output file, open for writing.
    sim : Simulation
    append_at : int, optional
        None: a new file (the series are declared). Otherwise the frame index a
        restart writes next: the series must exist, and writing continues after
        the samples the file held at the end of the frame before.
    """

    def __init__(self, ds, sim, append_at: int | None = None):
        self.sources = [(label, comp, var) for label, comp in sim.components for var in comp.series_variables(sim)]
        self.components = list(dict.fromkeys((label, comp) for label, comp, _ in self.sources))
        #: series -> names of its variables
        self.names: dict[str, list[str]] = {}
        for _, _, var in self.sources:
            self.names.setdefault(var.series, []).append(var.name)
        self.count = {s: 0 for s in self.names}
        if append_at is None:
            self._declare(ds)
        else:
            self._continue(ds, append_at)

    def __bool__(self) -> bool:
        return bool(self.names)

    def _declare(self, ds) -> None:
        for s in self.names:
            ds.createDimension(s, None)
            tv = ds.createVariable(s, "f8", (s,))
            tv.units = "s"
            tv.long_name = "simulated time of the samples"
            tv.setncattr(VALID_SAMPLES, np.int64(0))
            cv = ds.createVariable(COUNT_PREFIX + s, "i8", ("time",))
            cv.long_name = f"samples of {s} in the file at the end of the frame (for restarts)"
            cv.units = "1"
        for label, _, var in self.sources:
            for dname, size in var.sizes.items():
                if dname not in ds.dimensions:
                    ds.createDimension(dname, size)
            for cname, spec in var.coords.items():
                if cname in ds.variables:
                    continue
                dims, values, attrs = ((cname,), *spec) if len(spec) == 2 else spec
                _write_coordinate(ds, cname, tuple(dims), values, attrs)
            v = ds.createVariable(var.name, var.dtype, (var.series,) + var.dims)
            _set_attrs(v, var.cf_attrs())
            v.mpsframe_source = label  # which component wrote it (for mpsframe plot)

    def _continue(self, ds, frame: int) -> None:
        names = [n for s, vs in self.names.items() for n in [s, COUNT_PREFIX + s, *vs]]
        missing = [n for n in names if n not in ds.variables]
        if missing:
            raise RestartError(f"{ds.filepath()} lacks the series variables {', '.join(missing)} that this config "
                               "writes: write the continuation to a new file (--out)")
        for s in self.names:
            n = int(np.ma.filled(ds[COUNT_PREFIX + s][frame - 1], 0)) if frame > 0 else 0
            self.count[s] = n
            ds[s].setncattr(VALID_SAMPLES, np.int64(n))

    def write(self, ds, sim, frame: int | None = None) -> None:
        """Append the samples every component took since the last call; with ``frame``, record
        the counts at that frame (for restarts). Called at every frame and at the close."""
        for label, comp in self.components:
            for s, (times, values) in (comp.drain_series(sim) or {}).items():
                if s not in self.names:
                    raise ValueError(f"{label}: drain_series returned series {s!r}, which it does not declare")
                declared = [v.name for _, c, v in self.sources if c is comp and v.series == s]
                if sorted(values) != sorted(declared) and len(times):
                    raise ValueError(f"{label}: drain_series returned {sorted(values)} for series {s!r}, "
                                     f"which declares {sorted(declared)}")
                n = len(times)
                if n == 0:
                    continue
                a = self.count[s]
                ds[s][a:a + n] = np.asarray(times, float)
                for name in declared:
                    ds[name][a:a + n, ...] = np.asarray(values[name], float)
                self.count[s] = a + n
        for s, n in self.count.items():
            ds[s].setncattr(VALID_SAMPLES, np.int64(n))
            if frame is not None:
                ds[COUNT_PREFIX + s][frame] = n


__all__ = ["SeriesOutput", "COUNT_PREFIX"]
