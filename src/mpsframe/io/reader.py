"""Reading mpsframe output files, also while a run is still writing them.

Every mpsframe command that reads an output file (plot, animate, export,
validate, restart, study results) opens it here:

- HDF5 file locking is switched off (``HDF5_USE_FILE_LOCKING=FALSE``):
  netCDF4 cannot do HDF5's single-writer-multiple-reader mode, and with
  locking on, a file that a run holds open for writing cannot be opened at all.
  HDF5 reads the setting once, when the library starts (the first
  ``import netCDF4`` of the process), so :func:`unlock_hdf5` must run before
  that: the reading commands (plot, animate, export, ...) call it first thing,
  and the functions here call it before they import netCDF4. A process that
  imported netCDF4 before keeps its locking (set the variable in the
  environment instead);
- only complete frames are shown (the writer marks each in ``frame_complete``);
- a read that fails because it caught the writer in the middle of a frame is
  retried a few times (the writer syncs the file after every frame);
- rows of per-particle variables that the writer left unwritten are filled in
  (see below).

Rows left unwritten
-------------------
The writer (:mod:`mpsframe.io.netcdf`) stores per-particle variables in chunks
of particles. After frame 0, a chunk whose values equal those of frame 0 (the
positions and velocities of fixed walls and their ghosts, a constant number
density) is not written again; HDF5 allocates no storage for it and it reads as
the fill value NaN. Such variables carry the attribute ``unwritten_rows`` and
:func:`open_output` fills those rows from frame 0. Where ``output.kinds``
leaves out particle kinds, a variable's attribute ``written_kinds`` lists the
kinds written at every frame; :func:`open_output` shows NaN for the rows of the
other kinds (their values are not in the file).

With plain xarray, the same is one line per variable::

    ds["position"] = ds["position"].fillna(ds["position"].isel(time=0))

Time series
-----------
A series sampled on a component's own clock (a sensor) has its own unlimited
time dimension (:mod:`mpsframe.io.series`), whose coordinate variable carries
``valid_samples``: the samples that belong to the run. :func:`open_output` and
:func:`dataset_from_netcdf4` cut each series there (a restart from an earlier
point may leave samples of the first run behind it). Frames and series are
independent: a series is not cut at the last complete frame, so a run ended
between two frames keeps the samples it took after the last one.
"""

from __future__ import annotations

import os
import time as _time

import numpy as np

from mpsframe.state import KIND_NAMES

#: attribute of a per-particle variable whose unwritten rows equal frame 0's
UNWRITTEN = "unwritten_rows"
UNWRITTEN_TEXT = "not rewritten while equal to frame 0: NaN after frame 0 means the value at time index 0"
#: attribute naming the particle kinds whose rows are written at every frame (when not all are)
WRITTEN_KINDS = "written_kinds"
#: attribute of a series' time coordinate: how many of its samples belong to the run (mpsframe.io.series)
VALID_SAMPLES = "valid_samples"
#: attempts and pause [s] for a read that fails while the file is being written
RETRIES, PAUSE = 5, 0.2


def unlock_hdf5() -> None:
    """Switch HDF5 file locking off for this process, unless the user chose a setting in
    ``HDF5_USE_FILE_LOCKING``; effective only before the process's first ``import netCDF4``."""
    os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")


def _retry(fn, path, retries=RETRIES, pause=PAUSE):
    for attempt in range(retries):
        try:
            return fn()
        except (OSError, RuntimeError, KeyError, IndexError):
            if attempt == retries - 1:
                raise
            _time.sleep(pause * (attempt + 1))


def open_netcdf(path, retries: int = RETRIES):
    """Open ``path`` read-only as a ``netCDF4.Dataset``, with file locking off and retries.

    Raises
    ------
    FileNotFoundError
        ``path`` does not exist.
    OSError
        It cannot be read (after ``retries`` attempts).
    """
    import netCDF4

    path = str(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"output file {path!r} does not exist")
    unlock_hdf5()
    return _retry(lambda: netCDF4.Dataset(path, "r"), path, retries)


def _written_codes(var) -> list[int] | None:
    names = str(var.attrs.get(WRITTEN_KINDS, "")).split()
    if not names:
        return None
    return [KIND_NAMES.index(n) for n in names if n in KIND_NAMES]


def fill_unwritten(ds):
    """Fill the unwritten rows of an mpsframe output ``xarray.Dataset`` (module docstring).

    Rows equal to frame 0 get frame 0's values; rows of kinds outside a variable's
    ``written_kinds`` become NaN. Lazy where the dataset is (dask), eager otherwise.
    """
    import xarray as xr

    kind = ds["kind"] if "kind" in ds.variables else None
    for name in list(ds.data_vars):
        var = ds[name]
        if "time" not in var.dims or "particle" not in var.dims:
            continue
        codes = _written_codes(var)
        if UNWRITTEN not in var.attrs and codes is None:
            continue
        attrs, encoding = dict(var.attrs), dict(var.encoding)
        if UNWRITTEN in var.attrs and var.sizes["time"] > 1:
            var = var.fillna(var.isel(time=0, drop=True))
        if codes is not None and kind is not None:
            first = xr.DataArray(np.arange(var.sizes["time"]) == 0, dims="time")  # frame 0 holds every row
            var = var.where(kind.isin(codes) | first)
        var.attrs, var.encoding = attrs, encoding
        ds[name] = var
    return ds


def frame_values(var, frame: int, kind=None) -> np.ndarray:
    """One frame of a variable of an open ``netCDF4.Dataset``, its unwritten rows filled in.

    Masked values become NaN (floats) or 0; rows equal to frame 0 get frame 0's
    values; with ``kind`` (that frame's kinds), rows of kinds outside the
    variable's ``written_kinds`` become NaN.
    """
    def filled(v):
        if np.ma.isMaskedArray(v):
            return v.filled(np.nan if v.dtype.kind == "f" else 0)
        return np.asarray(v)

    values = filled(var[frame])
    attrs = var.ncattrs()
    if frame and values.dtype.kind == "f":
        if UNWRITTEN in attrs:
            missing = np.isnan(values)
            if missing.any():
                values = np.where(missing, filled(var[0]), values)
        if kind is not None and WRITTEN_KINDS in attrs:
            codes = [KIND_NAMES.index(n) for n in str(var.getncattr(WRITTEN_KINDS)).split() if n in KIND_NAMES]
            out = ~np.isin(np.asarray(kind), codes)
            values = np.array(values, copy=True)
            values[out] = np.nan
    return values


def trim_series(ds):
    """``ds`` with every time series cut at its ``valid_samples`` (module docstring)."""
    cut = {}
    for name in ds.dims:
        if name in ds.variables and VALID_SAMPLES in ds[name].attrs:
            n = int(ds[name].attrs[VALID_SAMPLES])
            if n < ds.sizes[name]:
                cut[name] = slice(0, n)
    return ds.isel(cut) if cut else ds


def _complete(ds):
    """``ds`` without a last frame that the writer has not finished (``frame_complete``)."""
    if "frame_complete" not in ds.variables:
        return ds
    done = np.asarray(ds["frame_complete"].values) == 1
    n = int(np.argmin(done)) if not done.all() else done.size
    return ds.isel(time=slice(0, n)) if n < ds.sizes["time"] else ds


def open_output(path, *, fill: bool = True, retries: int = RETRIES, dask: bool = True, **kwargs):
    """Open an mpsframe output file as an ``xarray.Dataset`` (lazily).

    Parameters
    ----------
    path : str or Path
        The netCDF file of ``mpsframe run``; it may still be written by a run.
    fill : bool
        Fill the rows the writer left unwritten (module docstring); False shows
        them as plain ``xarray.open_dataset`` does (NaN).
    retries : int
        Attempts for a read that fails while a run writes the file.
    dask : bool
        Fill lazily with dask arrays (when dask is installed); False reads the
        variables that need filling at once, with numpy (inside a Dask task, where a
        nested dask computation would go to the cluster).
    **kwargs
        Passed to ``xarray.open_dataset``.

    Returns
    -------
    xarray.Dataset
        Lazy, with dask arrays when dask is installed and a variable needs filling,
        so that nothing is read before it is used; read into memory at once (and the
        file closed) when a run is still writing it (status "running").
    """
    import xarray as xr

    path = str(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"output file {path!r} does not exist")
    unlock_hdf5()

    def attempt():
        ds = xr.open_dataset(path, engine="netcdf4", **kwargs)
        try:
            if ds.attrs.get("status") == "running":
                # a run writes the file: take a snapshot (its complete frames) now; a later
                # lazy read could meet the writer in the middle of a frame
                ds = _complete(ds).load()
                ds.close()
            return trim_series(_complete(ds))
        except BaseException:
            ds.close()
            raise

    ds = _retry(attempt, path, retries)
    if not fill:
        return ds
    opened = ds
    needs = [n for n, v in ds.data_vars.items() if UNWRITTEN in v.attrs or WRITTEN_KINDS in v.attrs]
    if needs and dask and "chunks" not in kwargs and ds.attrs.get("status") != "running":
        try:
            import dask.array  # noqa: F401
        except ImportError:
            pass
        else:
            ds = ds.assign({n: ds[n].chunk() for n in needs})
    ds = fill_unwritten(ds)
    if ds is not opened:
        ds.set_close(opened.close)  # closing the result closes the file
    return ds


def load_output(path, **kwargs):
    """:func:`open_output`, read into memory (numpy, no dask) and the file closed."""
    ds = open_output(path, dask=False, **kwargs)
    try:
        return _retry(ds.load, path)
    finally:
        ds.close()


def dataset_from_netcdf4(nc, fill: bool = True):
    """An open ``netCDF4.Dataset`` (e.g. an in-memory one) as an ``xarray.Dataset`` in memory."""
    import xarray as xr

    ds = trim_series(xr.open_dataset(xr.backends.NetCDF4DataStore(nc)).load())
    return fill_unwritten(ds) if fill else ds


__all__ = ["open_output", "load_output", "open_netcdf", "fill_unwritten", "frame_values", "dataset_from_netcdf4", "unlock_hdf5",
           "trim_series", "UNWRITTEN", "WRITTEN_KINDS", "VALID_SAMPLES"]
