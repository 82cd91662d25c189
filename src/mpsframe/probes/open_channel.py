"""Open-channel probes: ``velocity_profile``, ``free_surface``, ``discharge``.

Each is sampled at every output frame; with ``window`` > 0 it also reports the
average over the frames of the last ``window`` seconds (frames at t' with
t - window < t' <= t), which is how the steady profiles of the seed's
Figures 3-7 and 3-10 are compared (instantaneous WC-MPS velocities are noisy).
The window is a ring buffer of fixed size ceil(window / output.every) + 1
frames, so it survives a restart (``restart_state``).

Stations are in channel coordinates: x from the inlet line, heights above the bed.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np
from pydantic import Field

from mpsframe.components import Params, Probe
from mpsframe.probes.basic import body_mask
from mpsframe.state import FLUID

_LABEL = r"^[A-Za-z0-9_]*$"


class _Window:
    """Ring buffer of per-frame (sum, count) arrays for a time-window average."""

    def __init__(self, window, every, shape):
        self.window = float(window)
        self.k = max(1, int(math.ceil(window / every)) + 1) if window > 0 else 1
        self.t = np.full(self.k, -np.inf)
        self.s = np.zeros((self.k,) + shape)
        self.c = np.zeros((self.k,) + shape)
        self.head = 0

    def add(self, t, s, c):
        last = (self.head - 1) % self.k
        if self.t[last] == t:
            # the newest frame sampled again (a restart into a new file writes its restart
            # frame, which the restored window holds already): replace it, do not count it twice
            self.head = last
        self.t[self.head] = t
        self.s[self.head] = s
        self.c[self.head] = c
        self.head = (self.head + 1) % self.k
        use = self.t > t - self.window - 1e-9 * max(1.0, abs(t)) if self.window > 0 else self.t == t
        S = self.s[use].sum(axis=0)
        C = self.c[use].sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(C > 0, S / np.maximum(C, 1e-300), np.nan), C

    def state(self, tag):
        """Restart state; ``tag`` (the output prefix) keeps several instances of a probe apart."""
        return {f"{tag}_t": self.t.copy(), f"{tag}_s": self.s.copy(), f"{tag}_c": self.c.copy(),
                f"{tag}_head": np.array(self.head)}

    def load(self, values, tag):
        self.t[:] = values[f"{tag}_t"]
        self.s[:] = values[f"{tag}_s"]
        self.c[:] = values[f"{tag}_c"]
        self.head = int(values[f"{tag}_head"])


def _geo(sim):
    return sim.layout.info.get("open_channel", {})


class VelocityProfileParams(Params):
    x: Optional[float] = Field(None, description="station x0 [m from the inlet]; default the scene's profile_x (open channel: L/2)")
    label: str = Field("", pattern=_LABEL, description="suffix of the output names (profile_<label>_...), to have several stations")
    half_width: float = Field(1.0, gt=0, description="particles with |x - x0| < half_width spacings are sampled")
    bin_size: float = Field(1.0, gt=0, description="height bins [spacings]")
    height: Optional[float] = Field(None, gt=0, description="top of the binned range [m above the bed]; default 1.5 x water depth")
    window: float = Field(0.0, ge=0, description="time-window average over the frames of the last window seconds [s] (0: this frame only)")


class VelocityProfileProbe(Probe):
    """Streamwise velocity profile u(z) at a station x = x0, binned over height.

    profile[_label]_u(time, profile[_label]_z) = sum u_i / count over fluid particles
    with |x_i - x0| < half_width dl and z_i in the bin, summed over the frames of
    the time window [m s-1]; profile[_label]_count the samples behind each bin;
    profile[_label]_u_now the same for the current frame only. Empty bins are NaN.
    The coordinate profile[_label]_z holds the bin centres [m above the bed].
    """

    name = "velocity_profile"
    Params = VelocityProfileParams
    #: an open-channel scene (channel coordinates); a two-frame window, so that the window survives the restart
    example_config = {"scene": {"name": "open_channel", "spacing": 0.02, "channel_length": 0.4, "water_depth": 0.1,
                                "initial_velocity": "inflow"},
                      "boundaries": {"inflow": {"velocity": 0.3}},
                      "probes": [{"name": "velocity_profile", "window": 0.1}], "time": {"end": 0.1}, "output": {"every": 0.05}}

    def setup(self, sim):
        pr = self.params
        geo = _geo(sim)
        self.x0 = pr.x if pr.x is not None else geo.get("profile_x", 0.5 * (sim.layout.fluid_lo[0] + sim.layout.fluid_hi[0]))
        depth = geo.get("depth", sim.layout.length_scale)
        top = pr.height or 1.5 * depth
        self.dz = pr.bin_size * sim.l0
        nb = max(1, int(math.ceil(top / self.dz - 1e-9)))
        self.centres = (np.arange(nb) + 0.5) * self.dz
        self.prefix = "profile" + (f"_{pr.label}" if pr.label else "")
        self.win = _Window(pr.window, self.config.output.every, (nb,))
        if pr.x is None:
            self.params = pr.model_copy(update={"x": float(self.x0)})

    def variables(self, sim):
        p = self.prefix
        dims = {f"{p}_z": (self.centres, {"units": "m", "long_name": "height above the bed (bin centre)"})}
        tail = (f"{p}_z",)
        where = f" at x = {self.x0:.4g} m"
        return {
            f"{p}_u": (tail, dims, {"units": "m s-1", "long_name": f"streamwise velocity profile{where}, time-window mean",
                                    "window_s": self.params.window, "station_x": self.x0}),
            f"{p}_count": (tail, dims, {"units": "1", "long_name": f"particle samples per bin in the window{where}"}),
            f"{p}_u_now": (tail, dims, {"units": "m s-1", "long_name": f"streamwise velocity profile{where}, this frame"}),
        }

    def _bin(self, sim):
        st = sim.state
        fl = sim.fluid_idx
        pos = st.position[fl]
        sel = np.abs(pos[:, 0] - self.x0) < self.params.half_width * sim.l0
        z = pos[sel, -1]
        u = st.velocity[fl[sel], 0]
        b = np.floor(z / self.dz).astype(np.int64)
        ok = (b >= 0) & (b < self.centres.size)
        s = np.bincount(b[ok], weights=u[ok], minlength=self.centres.size)
        c = np.bincount(b[ok], minlength=self.centres.size).astype(float)
        return s, c

    def sample(self, sim):
        s, c = self._bin(sim)
        mean, cnt = self.win.add(sim.time, s, c)
        with np.errstate(invalid="ignore", divide="ignore"):
            now = np.where(c > 0, s / np.maximum(c, 1), np.nan)
        p = self.prefix
        return {f"{p}_u": mean, f"{p}_count": cnt, f"{p}_u_now": now}

    def restart_state(self, sim):
        return self.win.state(self.prefix)

    def load_restart_state(self, sim, values):
        self.win.load(values, self.prefix)


class FreeSurfaceParams(Params):
    x_start: Optional[float] = Field(None, description="first station [m from the inlet]; default 2 spacings")
    x_end: Optional[float] = Field(None, description="last station [m]; default L - 2 spacings")
    stations: Optional[int] = Field(None, ge=1, description="number of stations; default one every 10 spacings")
    bin_width: float = Field(1.0, gt=0, description="particles with |x - x_k| < bin_width/2 + 1/2 spacings count for station k")
    window: float = Field(0.0, ge=0, description="time-window average [s] (0: this frame only)")


class FreeSurfaceProbe(Probe):
    """Free-surface elevation along the channel.

    surface_elevation(time, surface_x) [m above the bed]: the highest fluid particle
    of the connected body (spray excluded: at least two fluid neighbours within 1.5
    spacings, as the ``front`` probe) near each station, plus half a spacing (the
    particle's own extent); time-window mean when ``window`` > 0; NaN where no
    fluid. surface_elevation_now: this frame only.
    """

    name = "free_surface"
    Params = FreeSurfaceParams
    #: an open-channel scene (channel coordinates); a two-frame window, so that the window survives the restart
    example_config = {"scene": {"name": "open_channel", "spacing": 0.02, "channel_length": 0.4, "water_depth": 0.1,
                                "initial_velocity": "inflow"},
                      "boundaries": {"inflow": {"velocity": 0.3}},
                      "probes": [{"name": "free_surface", "window": 0.1}], "time": {"end": 0.1}, "output": {"every": 0.05}}

    def setup(self, sim):
        pr = self.params
        geo = _geo(sim)
        l0 = sim.l0
        L = geo.get("length", sim.layout.fluid_hi[0])
        x0 = pr.x_start if pr.x_start is not None else 2 * l0
        x1 = pr.x_end if pr.x_end is not None else L - 2 * l0
        n = pr.stations or max(2, int(round((x1 - x0) / (10 * l0))) + 1)
        self.x = np.linspace(x0, x1, n)
        self.half = (0.5 * pr.bin_width + 0.5) * l0
        self.win = _Window(pr.window, self.config.output.every, (n,))

    def variables(self, sim):
        dims = {"surface_x": (self.x, {"units": "m", "long_name": "station along the channel, from the inlet line"})}
        return {
            "surface_elevation": (("surface_x",), dims, {"units": "m", "long_name": "free-surface elevation above the bed, time-window mean",
                                                         "window_s": self.params.window}),
            "surface_elevation_now": (("surface_x",), dims, {"units": "m", "long_name": "free-surface elevation above the bed, this frame"}),
        }

    def sample(self, sim):
        st = sim.state
        pos = st.position[sim.fluid_idx]
        body = pos[body_mask(pos, sim.l0)] if len(pos) else pos
        h = np.full(self.x.size, np.nan)
        if len(body):
            order = np.argsort(body[:, 0])
            xs, ys = body[order, 0], body[order, -1]
            lo = np.searchsorted(xs, self.x - self.half, side="left")
            hi = np.searchsorted(xs, self.x + self.half, side="left")
            for k in range(self.x.size):
                if hi[k] > lo[k]:
                    h[k] = ys[lo[k]:hi[k]].max() + 0.5 * sim.l0
        ok = np.isfinite(h)
        mean, _ = self.win.add(sim.time, np.where(ok, h, 0.0), ok.astype(float))
        return {"surface_elevation": mean, "surface_elevation_now": h}

    def restart_state(self, sim):
        return self.win.state("surface")

    def load_restart_state(self, sim, values):
        self.win.load(values, "surface")


class DischargeParams(Params):
    x: Optional[float] = Field(None, description="section x [m from the inlet]; default the scene's profile_x")
    label: str = Field("", pattern=_LABEL, description="suffix of the output names (discharge_<label>)")
    half_width: float = Field(1.0, gt=0, description="slab |x - x_s| < half_width spacings")
    window: float = Field(0.0, ge=0, description="time-window average [s] (0: this frame only)")


class DischargeProbe(Probe):
    """Discharge through a section x = x_s, from the particles in a slab around it.

    q = sum_{|x_i - x_s| < w} u_i V_i / (2 w),  V_i = dl^d  (per unit width in 2D) [m2 s-1]:
    the slab's momentum per unit length, which is the flux through the section
    for a slab thin against the flow's variation. discharge[_label]: time-window
    mean; discharge[_label]_now: this frame only.
    """

    name = "discharge"
    Params = DischargeParams
    #: an open-channel scene (channel coordinates); a two-frame window, so that the window survives the restart
    example_config = {"scene": {"name": "open_channel", "spacing": 0.02, "channel_length": 0.4, "water_depth": 0.1,
                                "initial_velocity": "inflow"},
                      "boundaries": {"inflow": {"velocity": 0.3}},
                      "probes": [{"name": "discharge", "window": 0.1}], "time": {"end": 0.1}, "output": {"every": 0.05}}

    def setup(self, sim):
        pr = self.params
        self.xs = pr.x if pr.x is not None else _geo(sim).get("profile_x", 0.5 * (sim.layout.fluid_lo[0] + sim.layout.fluid_hi[0]))
        self.name_ = "discharge" + (f"_{pr.label}" if pr.label else "")
        self.win = _Window(pr.window, self.config.output.every, ())
        if pr.x is None:
            self.params = pr.model_copy(update={"x": float(self.xs)})

    def variables(self, sim):
        n = self.name_
        units = "m2 s-1" if sim.dim == 2 else "m3 s-1"
        return {n: ((), {}, {"units": units, "long_name": f"discharge through x = {self.xs:.4g} m, time-window mean",
                             "window_s": self.params.window}),
                f"{n}_now": ((), {}, {"units": units, "long_name": f"discharge through x = {self.xs:.4g} m, this frame"})}

    def sample(self, sim):
        st = sim.state
        fl = sim.fluid_idx
        w = self.params.half_width * sim.l0
        sel = fl[np.abs(st.position[fl, 0] - self.xs) < w]
        q = float(st.velocity[sel, 0].sum() * sim.l0 ** sim.dim / (2.0 * w))
        mean, _ = self.win.add(sim.time, q, 1.0)
        return {self.name_: float(mean), f"{self.name_}_now": q}

    def restart_state(self, sim):
        return self.win.state(self.name_)

    def load_restart_state(self, sim, values):
        self.win.load(values, self.name_)
