"""netCDF4 output in the layout of DESIGN.md section 3 (xarray-readable).

Each frame is written and synced to disk before the run goes on, so every
completed frame survives a crash or an interrupt; the global attribute ``status``
says how the run ended.
"""

from __future__ import annotations

import json
import time as _time

import netCDF4
import numpy as np

from mpsframe._version import __version__
from mpsframe.errors import RestartError
from mpsframe.io.restart import RestartVariables

def _set_attrs(v, attrs: dict) -> None:
    for a, val in attrs.items():
        v.setncattr(a, val)


class NetCDFWriter:
    """Writes frames of a :class:`~mpsframe.simulation.Simulation` to a netCDF4 file.

    What it writes comes from the components' declarations
    (:mod:`mpsframe.variables`): the chosen per-particle variables
    (``sim.particle_outputs``), every component's per-step statistics and
    per-frame samples, and the restart variables (:mod:`mpsframe.io.restart`).
    """

    def __init__(self, path, sim, append_at: int | None = None):
        self.path = str(path)
        self.particle_outputs = list(sim.particle_outputs)
        self.variables = [v.name for _, v in self.particle_outputs]
        self.step_sources = [(comp, v) for _, comp in sim.components for v in comp.step_variables(sim)]
        self.frame_sources = [(label, comp, v) for label, comp in sim.components for v in comp.frame_variables(sim)]
        if append_at is not None:  # a restart continuing this file (mpsframe.io.restart)
            self._open_append(sim, append_at)
            return
        self.ds = netCDF4.Dataset(self.path, "w", format="NETCDF4")
        ds = self.ds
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
        for _, var in self.particle_outputs:
            _set_attrs(ds.createVariable(var.name, var.dtype, ("time", "particle") + var.dims, zlib=False), var.cf_attrs())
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
        self.restart = RestartVariables(ds, sim, self.variables)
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
        ds.sync()

    def write_frame(self, sim) -> None:
        """Write the current state as the next frame and sync the file."""
        ds = self.ds
        f = self.frames
        ds["time"][f] = sim.time
        for comp, var in self.particle_outputs:
            ds[var.name][f, ...] = comp.particle_values(sim, var.name)
        values = {}
        for comp in dict.fromkeys(c for c, _ in self.step_sources):
            values.update(comp.step_values(sim))
        for _, var in self.step_sources:
            ds[var.name][f] = values[var.name]
        for comp in dict.fromkeys(c for _, c, _ in self.frame_sources):
            for name, value in comp.sample(sim).items():
                ds[name][f, ...] = value
        self.restart.write(ds, f, sim)
        self.frames += 1
        ds.steps = sim.steps
        ds.sync()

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
        self.restart = RestartVariables(ds, sim, self.variables, create=False)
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

    def close(self, status: str, **attrs) -> None:
        if self.ds is None:
            return
        self.set_attrs(status=status, **attrs)
        self.ds.close()
        self.ds = None
