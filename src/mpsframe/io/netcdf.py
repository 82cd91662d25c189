"""netCDF4 output in the layout of DESIGN.md section 3 (xarray-readable).

Each frame is written and synced to disk before the run goes on, so every
completed frame survives a crash or an interrupt; the global attribute ``status``
says how the run ended, and ``frame_complete`` marks each frame whose every
variable was written.

Small files
-----------
Per-particle variables are stored in chunks of :func:`particle_chunk` particles
along ``particle`` (one frame per chunk) and compressed (``output.compression``,
``output.compression_level``). Frame 0 is written whole. After it, a chunk of a
floating-point per-particle variable whose values equal frame 0's is not
written again: HDF5 allocates no storage for it and it reads as the fill value
NaN (attribute ``unwritten_rows``). Particles are numbered along a Z-order
curve, so the fixed walls and their ghosts fill whole chunks and their
positions and velocities are written once. Rows of kinds not in
``output.kinds`` are not written after frame 0 either, except where their
position or velocity changed (attribute ``written_kinds``). The particle kind
is written whole at every frame. :func:`mpsframe.io.reader.open_output` fills
the rows in.

Time series that components sample on their own clock (sensors) are appended
at every frame, each along its own unlimited dimension (:mod:`mpsframe.io.series`).

``path=None`` writes to an in-memory (diskless) netCDF4 dataset instead of a
file: :meth:`NetCDFWriter.close` then returns it as an ``xarray.Dataset``.
"""

from __future__ import annotations

import json
import os
import time as _time
import uuid

import netCDF4
import numpy as np

from mpsframe._version import __version__
from mpsframe.errors import ConfigError, RestartError
from mpsframe.io.reader import UNWRITTEN, UNWRITTEN_TEXT, WRITTEN_KINDS, dataset_from_netcdf4
from mpsframe.io.restart import FRAME_COMPLETE, RestartVariables
from mpsframe.io.series import SeriesOutput
from mpsframe.state import KIND_NAMES

#: particles per chunk of the per-particle variables, at most (see :func:`particle_chunk`)
PARTICLE_CHUNK = 1024


def particle_chunk(capacity: int) -> int:
    """Particles per chunk: at least 8 chunks, from PARTICLE_CHUNK / 4 to PARTICLE_CHUNK particles.

    Measured on the dam break (zlib 1): 2D, 2,032 particles, 109 frames: 6.2 MB with chunks of
    1,024, 5.3 MB with 256; 3D, 35,776 particles, 11 frames: 3.7 MB with 1,024, 3.9 MB with 256,
    4.3 MB with 4,096.
    """
    return max(1, min(PARTICLE_CHUNK, capacity, max(PARTICLE_CHUNK // 4, capacity // 8)))
#: variables whose values a restart reads back: written exactly whatever output.kinds says
STATE_VARIABLES = ("position", "velocity", "kind")


def check_new_output(path, overwrite: bool) -> None:
    """Refuse to replace an existing file unless ``overwrite`` (one-line :class:`ConfigError`)."""
    if path is None or overwrite or not os.path.exists(str(path)):
        return
    raise ConfigError(f"output.path: given {str(path)!r}, which exists; a run does not replace a file unless asked: "
                      "pass --overwrite or set output.overwrite: true (or choose another output file with --out)")


def _set_attrs(v, attrs: dict) -> None:
    for a, val in attrs.items():
        v.setncattr(a, val)


def _compression(output) -> dict:
    if output.compression == "none":
        return {}
    return {"compression": output.compression, "complevel": output.compression_level, "shuffle": True}


def _runs(flags) -> list[tuple[int, int]]:
    """(start, stop) of the runs of consecutive True values of a boolean array."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], flags.astype(np.int8), [0]))))
    return list(zip(edges[::2], edges[1::2]))


class NetCDFWriter:
    """Writes frames of a :class:`~mpsframe.simulation.Simulation` to a netCDF4 file.

    What it writes comes from the components' declarations
    (:mod:`mpsframe.variables`): the chosen per-particle variables
    (``sim.particle_outputs``), every component's per-step statistics and
    per-frame samples, the time series the components sampled since the
    previous frame (:mod:`mpsframe.io.series`), and the restart variables
    (:mod:`mpsframe.io.restart`).
    """

    def __init__(self, path, sim, append_at: int | None = None):
        self.path = str(path)
        self.sim = sim
        self.particle_outputs = list(sim.particle_outputs)
        self.variables = [v.name for _, v in self.particle_outputs]
        self.step_sources = [(comp, v) for _, comp in sim.components for v in comp.step_variables(sim)]
        self.frame_sources = [(label, comp, v) for label, comp in sim.components for v in comp.frame_variables(sim)]
        if append_at is not None:  # a restart continuing this file (mpsframe.io.restart)
            self._open_append(sim, append_at)
            return
        self.in_memory = path is None
        if self.in_memory:
            self.path = f"mpsframe-{uuid.uuid4().hex}.nc"
            self.ds = netCDF4.Dataset(self.path, "w", format="NETCDF4", diskless=True, persist=False)
        else:
            self.ds = netCDF4.Dataset(self.path, "w", format="NETCDF4")
        ds = self.ds
        out = sim.config.output
        kinds = list(out.kinds)
        self.written_codes = np.array([KIND_NAMES.index(k) for k in kinds], np.int8)
        self.all_kinds = set(kinds) >= set(KIND_NAMES)
        d = sim.dim
        ds.createDimension("time", None)
        ds.createDimension("particle", sim.state.capacity)
        ds.createDimension("dim", d)
        dv = ds.createVariable("dim", str, ("dim",))
        for k, name in enumerate("xyz"[:d] if d == 3 else "xy"):
            dv[k] = name
        tv = ds.createVariable("time", "f8", ("time",))
        tv.units = "s"
        tv.long_name = "simulated time"
        chunk = particle_chunk(sim.state.capacity)
        codec = _compression(out)
        for _, var in self.particle_outputs:
            floating = np.dtype(var.dtype).kind == "f"
            extra = {"fill_value": np.nan} if floating else {}
            trailing = tuple(len(ds.dimensions[d]) for d in var.dims)
            v = ds.createVariable(var.name, var.dtype, ("time", "particle") + var.dims, chunksizes=(1, chunk) + trailing,
                                  **codec, **extra)
            _set_attrs(v, var.cf_attrs())
            if floating:
                v.setncattr(UNWRITTEN, UNWRITTEN_TEXT)
                if not self.all_kinds and var.name not in STATE_VARIABLES and not var.state_array:
                    v.setncattr(WRITTEN_KINDS, " ".join(kinds))
        for _, var in self.step_sources:
            _set_attrs(ds.createVariable(var.name, var.dtype, ("time",)), var.cf_attrs())
        for label, comp, var in self.frame_sources:
            for dname, size in var.sizes.items():
                if dname not in ds.dimensions:
                    ds.createDimension(dname, size)
                    if dname in var.coords:
                        values, cattrs = var.coords[dname]
                        cv = ds.createVariable(dname, "f8", (dname,))
                        cv[:] = np.asarray(values, float)
                        _set_attrs(cv, cattrs)
            v = ds.createVariable(var.name, var.dtype, ("time",) + var.dims)
            _set_attrs(v, var.cf_attrs())
            v.mpsframe_source = label  # which component wrote it (for mpsframe plot)
        self.series = SeriesOutput(ds, sim)
        self.restart = RestartVariables(ds, sim, self.variables, compression=codec, chunk=chunk)
        v = ds.createVariable(FRAME_COMPLETE, "i1", ("time",))
        v.long_name = "1 when every variable of the frame is written"
        v.units = "1"
        ds.Conventions = "CF-1.8"
        ds.title = "mpsframe particle simulation"
        ds.mpsframe_version = __version__
        ds.config = json.dumps(sim.resolved_config, default=float)
        ds.status = "running"
        ds.steps = 0
        ds.wall_time_s = 0.0
        ds.setup_time_s = 0.0
        ds.history = f"created {_time.strftime('%Y-%m-%dT%H:%M:%S')} by mpsframe {__version__}"
        self.frames = 0
        self.chunk = chunk
        self.first = {}  # frame 0's values of the variables whose unchanged chunks are not rewritten
        ds.sync()

    def write_frame(self, sim) -> None:
        """Write the current state as the next frame, mark it complete and sync the file."""
        ds = self.ds
        f = self.frames
        ds["time"][f] = sim.time
        for comp, var in self.particle_outputs:
            self._write_particle_variable(sim, var, f, np.asarray(comp.particle_values(sim, var.name)))
        values = {}
        for comp in dict.fromkeys(c for c, _ in self.step_sources):
            values.update(comp.step_values(sim))
        for _, var in self.step_sources:
            ds[var.name][f] = values[var.name]
        for comp in dict.fromkeys(c for _, c, _ in self.frame_sources):
            for name, value in comp.sample(sim).items():
                ds[name][f, ...] = value
        self.series.write(ds, sim, f)  # before the restart states: the components' buffers are empty then
        self.restart.write(ds, f, sim)
        if FRAME_COMPLETE in ds.variables:  # (absent from files of older versions)
            ds[FRAME_COMPLETE][f] = 1
        self.frames += 1
        ds.steps = sim.steps
        ds.sync()

    def _write_particle_variable(self, sim, var, f: int, values: np.ndarray) -> None:
        """Write one per-particle variable at frame ``f``: whole at frame 0 and for
        non-float variables; otherwise only the chunks that differ from frame 0
        (and, for kinds outside output.kinds, only where the state changed)."""
        target = self.ds[var.name]
        if values.dtype.kind != "f" or UNWRITTEN not in target.ncattrs():  # (a file of an older version: whole)
            target[f, ...] = values
            return
        first = self.first.get(var.name)
        if first is None:
            if f == 0:
                target[f, ...] = values
                self.first[var.name] = values.copy()
                return
            first = self.first[var.name] = np.ma.filled(target[0, ...], np.nan)  # appending: the file's frame 0
        n = values.shape[0]
        same = (values == first) | (np.isnan(values) & np.isnan(first))
        rows = ~same.reshape(n, -1).all(axis=1)
        if not self.all_kinds and var.name not in STATE_VARIABLES and not var.state_array:
            rows &= np.isin(sim.state.kind, self.written_codes)
        c = self.chunk
        nchunks = -(-n // c)
        padded = np.zeros(nchunks * c, bool)
        padded[:n] = rows
        for a, b in _runs(padded.reshape(nchunks, c).any(axis=1)):
            lo, hi = a * c, min(b * c, n)
            target[f, lo:hi, ...] = values[lo:hi]

    def _open_append(self, sim, frame) -> None:
        """Reopen an existing output file to write on from frame index ``frame`` (a restart)."""
        self.ds = ds = netCDF4.Dataset(self.path, "a")
        names = self.variables + [v.name for _, v in self.step_sources] + [v.name for _, _, v in self.frame_sources]
        missing = [n for n in names if n not in ds.variables]
        if missing or len(ds.dimensions["particle"]) != sim.state.capacity:
            ds.close()
            self.ds = None
            what = f"lacks {', '.join(missing)}" if missing else "holds another particle count"
            raise RestartError(f"{self.path} {what}: write the continuation to a new file (--out)")
        try:
            self.series = SeriesOutput(ds, sim, append_at=frame)
        except RestartError:
            ds.close()
            self.ds = None
            raise
        self.restart = RestartVariables(ds, sim, self.variables, create=False)
        kinds = str(ds["pressure"].getncattr(WRITTEN_KINDS)).split() if (
            "pressure" in ds.variables and WRITTEN_KINDS in ds["pressure"].ncattrs()) else list(KIND_NAMES)
        self.written_codes = np.array([KIND_NAMES.index(k) for k in kinds if k in KIND_NAMES], np.int8)
        self.all_kinds = set(kinds) >= set(KIND_NAMES)
        self.in_memory = False
        self.first = {}
        self.chunk = ds["position"].chunking()[1] if "position" in ds.variables and ds["position"].chunking() != "contiguous" \
            else sim.state.capacity
        info = sim.restart_info
        ds.config = json.dumps(sim.resolved_config, default=float)
        ds.status = "running"
        ds.restart_step = int(info.steps)
        ds.history = ((ds.getncattr("history") if "history" in ds.ncattrs() else "") + f"\nrestarted at frame {info.frame} (t = {info.time!r} s, "
                      f"step {info.steps}) {_time.strftime('%Y-%m-%dT%H:%M:%S')} by mpsframe {__version__}")
        self.frames = frame
        ds.sync()

    def set_attrs(self, **attrs) -> None:
        for k, v in attrs.items():
            self.ds.setncattr(k, v)
        self.ds.sync()

    def close(self, status: str, stopped_by: str | None = None, **attrs):
        """Set the final attributes and close; returns the data as an ``xarray.Dataset`` for an
        in-memory run (None for a file). ``stopped_by`` names a limit that ended the run early."""
        if self.ds is None:
            return None
        try:
            self.series.write(self.ds, self.sim)  # the samples taken after the last frame
        finally:
            self.set_attrs(status=status, **attrs)
            if stopped_by:
                self.ds.stopped_by = stopped_by
            elif "stopped_by" in self.ds.ncattrs():  # a restart that ran on to the end
                self.ds.delncattr("stopped_by")
            data = dataset_from_netcdf4(self.ds) if self.in_memory else None
            self.ds.close()
            self.ds = None
        return data
