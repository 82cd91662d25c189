"""Pictures of mpsframe output: particle snapshots, probe time series against
reference data, and animations (used by ``mpsframe plot`` and ``mpsframe animate``).

Particles are drawn as discs of diameter ``scene.spacing`` in data units (so the
picture shows the resolution), fluid coloured by a chosen variable, wall-layer
particles dark grey, ghost particles light grey, storage slots not at all; the
axes have equal aspect and the colour bar names the variable and its units. In
3D the picture is the x-z slab of particles within half a spacing of the tank's
middle plane.

Reference data are attached by name in :data:`REFERENCES`: a reference says to
which (scene, probe variable) it applies and how to draw itself; the dam-break
front against Martin & Moyce (1952) is the built-in one.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

#: particle kinds drawn in grey (the rest, except storage, are coloured)
GREY = {"wall": "0.35", "ghost": "0.72"}
HIDDEN = ("storage",)
#: per-frame variables that are step bookkeeping, not probes
STEP_BOOKKEEPING = ("dt", "dt_limit", "step")


# ---------------------------------------------------------------------------
# Reading
# ---------------------------------------------------------------------------
class Output:
    """An mpsframe output file opened for plotting (lazy: frames are read when drawn).

    Parameters
    ----------
    path : str or Path
        The netCDF file of ``mpsframe run``.

    Attributes
    ----------
    ds : xarray.Dataset
    config : dict
        The resolved config stored in the file.
    nframes : int
        Number of complete frames.
    times : ndarray
        Simulated time of each complete frame [s].
    spacing : float
        Initial particle spacing l0 [m].
    kind_names : dict
        Kind value -> name (from ``flag_values`` / ``flag_meanings``).
    """

    def __init__(self, path):
        from mpsframe.io.reader import open_netcdf, open_output
        from mpsframe.io.restart import complete_frames

        self.path = Path(path)
        if not self.path.exists():
            raise FileNotFoundError(f"output file {str(self.path)!r} does not exist")
        try:
            with open_netcdf(self.path) as nc:
                self.nframes = complete_frames(nc)
        except OSError as exc:
            raise OSError(f"{self.path}: cannot be read ({exc})") from None
        if self.nframes == 0:
            raise ValueError(f"{self.path}: no complete frame")
        self.ds = open_output(self.path)
        self.config = json.loads(self.ds.attrs.get("config", "{}"))
        self.times = np.asarray(self.ds["time"].values[: self.nframes], float)
        self.spacing = float(self.config.get("scene", {}).get("spacing", np.nan))
        self.dim = int(self.ds.sizes.get("dim", 2))
        names = {0: "fluid", 1: "wall", 2: "ghost", 3: "storage"}
        if "kind" in self.ds:
            vals = np.atleast_1d(self.ds["kind"].attrs.get("flag_values", list(names)))
            means = str(self.ds["kind"].attrs.get("flag_meanings", " ".join(names.values()))).split()
            names = {int(v): m for v, m in zip(vals, means)}
        self.kind_names = names

    def close(self):
        self.ds.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def scene(self) -> str:
        return self.config.get("scene", {}).get("name", "")

    def positions(self, frame: int) -> np.ndarray:
        return np.asarray(self.ds["position"].isel(time=frame).values, float)

    def kinds(self, frame: int) -> np.ndarray:
        if "kind" not in self.ds:
            return np.zeros(self.ds.sizes["particle"], np.int8)
        return np.asarray(self.ds["kind"].isel(time=frame).values)

    def field(self, var: str, frame: int):
        """Values of a per-particle variable at ``frame`` and its colour-bar label.

        ``var`` is an output variable (``pressure``, ``number_density``, ...); a
        vector variable gives its magnitude (``velocity`` or ``speed``: |u|), and
        ``velocity_x`` / ``velocity_y`` / ``velocity_z`` one component.
        """
        comp = None
        name = var
        if var == "speed":
            name = "velocity"
        for axis, c in zip("xyz", range(3)):
            if var.endswith(f"_{axis}") and var[:-2] in self.ds:
                name, comp = var[:-2], c
        if name not in self.ds and f"restart_state_{name}" in self.ds:  # a component's array, saved for restarts
            name = f"restart_state_{name}"
        if name not in self.ds or self.ds[name].dims[:2] != ("time", "particle"):
            avail = [v.removeprefix("restart_state_") for v in self.ds.data_vars
                     if self.ds[v].dims[:2] == ("time", "particle") and v != "position"]
            raise KeyError(f"no per-particle variable {var!r} in {self.path.name}; available: "
                           f"{', '.join(avail + ['speed'] + [f'velocity_{a}' for a in 'xyz'[:self.dim]])}")
        da = self.ds[name]
        vals = np.asarray(da.isel(time=frame).values, float)
        units = da.attrs.get("units", "")
        long = da.attrs.get("long_name", name) if not name.startswith("restart_state_") else var
        if vals.ndim == 2:
            if comp is not None:
                vals = vals[:, comp]
                long = f"{long}, {'xyz'[comp]} component"
            else:
                vals = np.sqrt((vals * vals).sum(axis=1))
                long = f"|{name}|" if name != "velocity" else "speed |u|"
        label = f"{long} [{units}]" if units and units != "1" else long
        return vals, label


# ---------------------------------------------------------------------------
# Dimensionless time of the dam break (Martin & Moyce 1952)
# ---------------------------------------------------------------------------
def dam_break_time_factor(config: dict) -> float | None:
    """sqrt(2 g / a) of a dam break (T = t sqrt(2 g / a)), None for other scenes."""
    sc = config.get("scene", {})
    if sc.get("name") != "dam_break" or not sc.get("column_width"):
        return None
    g = config.get("fluid", {}).get("gravity", 9.81)
    return math.sqrt(2.0 * g / sc["column_width"]) if g > 0 else None


def frame_title(t: float, config: dict) -> str:
    """The label of a frame: simulated time, plus T for the dam break."""
    k = dam_break_time_factor(config)
    text = f"t = {t:.4f} s"
    if k:
        text += f"   (T = t\u221a(2g/a) = {t * k:.2f})"
    return text


def select_frames(out: Output, times=None, T=None, count: int = 4) -> list[int]:
    """Frames nearest to the requested simulated times ``times`` [s] or dam-break
    times ``T`` (dimensionless); default ``count`` frames evenly spread from the
    first to the last. A time beyond the last frame by more than one output
    interval is an error."""
    if T:
        k = dam_break_time_factor(out.config)
        if not k:
            raise ValueError("--T (T = t sqrt(2g/a)) applies to the dam_break scene only; use --time")
        times = [float(x) / k for x in T]
    if not times:
        n = out.nframes
        return sorted(set(int(round(i)) for i in np.linspace(0, n - 1, min(count, n))))
    every = float(out.config.get("output", {}).get("every", 0.0)) or (
        float(np.diff(out.times).max()) if out.nframes > 1 else 0.0)
    frames = []
    for t in times:
        if t > out.times[-1] + every + 1e-12 or t < -1e-12:
            raise ValueError(f"time {t:.6g} s is outside the file's frames (0 to {out.times[-1]:.6g} s)")
        frames.append(int(np.argmin(np.abs(out.times - t))))
    return frames


# ---------------------------------------------------------------------------
# Snapshots
# ---------------------------------------------------------------------------
def _plane(out: Output, pos: np.ndarray, kind: np.ndarray):
    """(x, vertical) coordinates and the mask of drawn particles (3D: middle slab)."""
    shown = np.ones(len(pos), bool)
    for v, name in out.kind_names.items():
        if name in HIDDEN:
            shown &= kind != v
    if pos.shape[1] == 3:
        mid = 0.5 * (pos[shown, 1].min() + pos[shown, 1].max())
        shown &= np.abs(pos[:, 1] - mid) <= 0.5 * out.spacing * 1.0001
    return pos[:, [0, -1]], shown


def _color_limits(out: Output, var: str, frames, clim):
    """(lo, hi, extend): the given limits, else the 0.5 - 99.5 percentile range of the
    coloured particles over ``frames`` (from 0 for a non-negative pressure), so that a
    few impact peaks do not wash out the picture; ``extend`` marks the colour bar
    where values lie beyond the limits."""
    values = []
    for f in frames:
        vals, _ = out.field(var, f)
        kind = out.kinds(f)
        col = np.ones(len(vals), bool)
        for v, name in out.kind_names.items():
            if name in GREY or name in HIDDEN:
                col &= kind != v
        values.append(vals[col & np.isfinite(vals)])
    v = np.concatenate(values) if values else np.zeros(0)
    if clim is not None:
        lo, hi = float(clim[0]), float(clim[1])
    elif v.size:
        lo, hi = (float(x) for x in np.percentile(v, [0.5, 99.5]))
        if var == "pressure" and v.min() >= 0:
            lo = 0.0
    else:
        lo, hi = 0.0, 1.0
    if hi <= lo:
        hi = lo + (abs(lo) or 1.0) * 1e-6
    below, above = bool(v.size and v.min() < lo), bool(v.size and v.max() > hi)
    extend = {(False, False): "neither", (True, False): "min", (False, True): "max", (True, True): "both"}[(below, above)]
    return lo, hi, extend


class ParticleArtist:
    """The particles of one axes: grey boundary discs and coloured fluid discs.

    Parameters
    ----------
    ax : matplotlib Axes
    out : Output
    var : str
        Colour variable (see :meth:`Output.field`).
    norm : matplotlib.colors.Normalize
    cmap : str or Colormap
    """

    def __init__(self, ax, out: Output, var: str, norm, cmap):
        from matplotlib.collections import EllipseCollection

        self.ax, self.out, self.var = ax, out, var
        d = out.spacing if np.isfinite(out.spacing) else 1.0
        self.grey = EllipseCollection(d, d, 0.0, units="xy", offsets=np.zeros((0, 2)), offset_transform=ax.transData,
                                      linewidths=0, zorder=1)
        self.colored = EllipseCollection(d, d, 0.0, units="xy", offsets=np.zeros((0, 2)),
                                         offset_transform=ax.transData, cmap=cmap, norm=norm, linewidths=0, zorder=2)
        self.colored.set_array(np.zeros(0))
        ax.add_collection(self.grey)
        ax.add_collection(self.colored)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel(f"{'yz'[out.dim - 2]} [m]")

    def update(self, frame: int):
        """Draw ``frame``; return the (x, vertical) positions drawn."""
        out = self.out
        pos = out.positions(frame)
        kind = out.kinds(frame)
        xy, shown = _plane(out, pos, kind)
        vals, self.label = out.field(self.var, frame)
        grey = np.zeros(len(pos), bool)
        colors = np.empty(len(pos), dtype=object)
        for v, name in out.kind_names.items():
            if name in GREY:
                m = kind == v
                grey |= m
                colors[m] = GREY[name]
        g = shown & grey
        c = shown & ~grey & np.isfinite(xy).all(axis=1)
        self.grey.set_offsets(xy[g])
        self.grey.set_facecolors(list(colors[g]) or "0.5")
        self.colored.set_offsets(xy[c])
        self.colored.set_array(vals[c])
        return xy[shown]


def _limits(ax, xy_list, pad):
    xy = np.vstack([a for a in xy_list if len(a)]) if any(len(a) for a in xy_list) else np.zeros((1, 2))
    xy = xy[np.isfinite(xy).all(axis=1)]
    lo, hi = xy.min(axis=0) - pad, xy.max(axis=0) + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])


def snapshot_figure(out: Output, frames, var: str = "pressure", clim=None, cmap: str = "viridis", width: float = 7.5):
    """One panel per frame (stacked), particles coloured by ``var``, one shared colour bar.

    Parameters
    ----------
    out : Output
    frames : list of int
    var : str
        Colour variable (see :meth:`Output.field`).
    clim : (float, float), optional
        Colour limits; default the 0.5 - 99.5 percentile range of the coloured
        particles over ``frames`` (from 0 for pressure), the colour bar extended
        where values lie beyond.
    cmap : str
        Matplotlib colour map.
    width : float
        Figure width [in].

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    lo, hi, extend = _color_limits(out, var, frames, clim)
    norm = Normalize(lo, hi)
    xy0 = _plane(out, out.positions(frames[0]), out.kinds(frames[0]))
    span = np.ptp(xy0[0][xy0[1]], axis=0) + 2 * out.spacing
    aspect = span[1] / span[0] if span[0] > 0 else 1.0
    panel_h = max(1.2, (width - 1.4) * aspect)
    fig, axes = plt.subplots(len(frames), 1, figsize=(width, panel_h * len(frames) + 0.6), squeeze=False,
                             constrained_layout=True)
    drawn = []
    artists = []
    for ax, f in zip(axes[:, 0], frames):
        art = ParticleArtist(ax, out, var, norm, cmap)
        drawn.append(art.update(f))
        artists.append(art)
        ax.set_title(frame_title(float(out.times[f]), out.config), fontsize=10)
    for ax in axes[:, 0]:
        _limits(ax, drawn, out.spacing)
    cb = fig.colorbar(artists[0].colored, ax=list(axes[:, 0]), shrink=0.9 if len(frames) > 1 else 1.0, extend=extend)
    cb.set_label(artists[0].label)
    return fig


# ---------------------------------------------------------------------------
# Time series and reference data
# ---------------------------------------------------------------------------
@dataclass
class Reference:
    """Reference data for a probe time series.

    Attributes
    ----------
    name : str
        Registry key (``REFERENCES``).
    applies : callable(config: dict, variable: str) -> bool
        Whether the reference belongs to this run's variable.
    draw : callable(ax, ds) -> str
        Draws simulation and reference in the reference's own (usually
        dimensionless) coordinates; returns a one-line summary of the error.
    """

    name: str
    applies: Callable
    draw: Callable


def _mm_applies(config, var):
    sc = config.get("scene", {})
    if sc.get("name") != "dam_break" or var != "front_position":
        return False
    # Martin & Moyce's Table 2 is the n^2 = 2 column (height = 2 x width)
    return abs(sc.get("column_height", 0) / sc.get("column_width", 1) - 2.0) < 1e-6


def _mm_draw(ax, ds):
    from mpsframe.analysis.metrics import front_series
    from mpsframe.analysis.reference import martin_moyce_front

    T, Z = front_series(ds)
    Tr, Zr = martin_moyce_front()
    ax.plot(T, Z, "-", color="C0", lw=1.6, label="mpsframe (connected-body front)")
    shown = Tr <= 1.05 * float(np.nanmax(T))  # the reference over the simulated span
    ax.plot(Tr[shown], Zr[shown], "o", mfc="none", color="k", ms=5, label="Martin & Moyce (1952), $n^2$ = 2")
    t_max = min(3.0, float(np.nanmax(T)))
    sel = Tr <= t_max
    ok = np.isfinite(Z)
    rms = float(np.sqrt(np.mean((np.interp(Tr[sel], T[ok], Z[ok]) - Zr[sel]) ** 2))) if sel.any() and ok.any() else np.nan
    ax.set_xlabel("T = t $\\sqrt{2g/a}$")
    ax.set_ylabel("Z = x$_{front}$ / a")
    ax.set_xlim(0, max(float(np.nanmax(T)), 0.1))
    summary = f"RMS(Z - Z_ref) = {rms:.3f} over T <= {t_max:.2f} ({int(sel.sum())} reference points)"
    ax.set_title(f"Surge front vs Martin & Moyce: RMS(Z) = {rms:.3f} (T $\\leq$ {t_max:.2g})", fontsize=10)
    return summary


#: named reference data; plugins may add entries
REFERENCES: dict[str, Reference] = {
    "martin_moyce_front": Reference("martin_moyce_front", _mm_applies, _mm_draw),
}


def reference_for(config: dict, var: str, attrs: dict | None = None) -> Reference | None:
    """The reference that applies to ``var``: named by the variable's ``reference``
    attribute if it has one, else the first of :data:`REFERENCES` that applies."""
    named = (attrs or {}).get("reference")
    if named in REFERENCES:
        return REFERENCES[named]
    for ref in REFERENCES.values():
        if ref.applies(config, var):
            return ref
    return None


def series_variables(out: Output) -> list[str]:
    """Probe variables of the file: those the writer marked with ``mpsframe_source``
    (written by a probe or a boundary handler; older files: every per-frame variable
    except the step bookkeeping)."""
    ds = out.ds
    marked = [v for v in ds.data_vars if "mpsframe_source" in ds[v].attrs]
    if marked:
        return marked
    return [v for v in ds.data_vars if ds[v].dims and ds[v].dims[0] == "time" and "particle" not in ds[v].dims
            and v not in STEP_BOOKKEEPING and not v.startswith("restart_")]


def series_figure(out: Output, var: str):
    """A chart of one probe variable against time, with its reference data where one applies.

    A variable with one more dimension is drawn as one line per index when
    that dimension is short (gauges), else as profiles at up to five times. A
    time series of a sensor is drawn against its own sample times.

    Returns
    -------
    (matplotlib.figure.Figure, str)
        The figure and a one-line summary (the error against the reference, or
        the range of the series).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    ds = out.ds.isel(time=slice(0, out.nframes))
    da = ds[var]
    tdim = da.dims[0]
    times = out.times if tdim == "time" else np.asarray(ds[tdim].values, float)  # a series: its own times
    units = da.attrs.get("units", "")
    long = da.attrs.get("long_name", var)
    fig, ax = plt.subplots(figsize=(6.4, 4.0), constrained_layout=True)
    ref = reference_for(out.config, var, da.attrs) if da.ndim == 1 and tdim == "time" else None
    if ref is not None:
        summary = ref.draw(ax, ds)
    elif da.ndim == 1:
        ax.plot(times, da.values, "-", color="C0")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{long} [{units}]" if units else long)
        ax.set_title(long, fontsize=10)
        v = np.asarray(da.values, float)
        summary = f"{var}: {np.nanmin(v):.4g} to {np.nanmax(v):.4g} {units}".rstrip()
    else:
        other = da.dims[1]
        coord = ds[other].values if other in ds.variables else np.arange(da.sizes[other])
        cunits = ds[other].attrs.get("units", "") if other in ds.variables else ""
        if da.sizes[other] <= 12:
            for i in range(da.sizes[other]):
                ax.plot(times, da.isel({other: i}).values, "-", label=f"{other} = {coord[i]}")
            ax.set_xlabel("t [s]")
            ax.set_ylabel(f"{long} [{units}]" if units else long)
        else:
            for f in sorted(set(np.linspace(0, len(times) - 1, min(5, len(times))).astype(int))):
                ax.plot(da.isel({tdim: f}).values, coord, "-", label=f"t = {times[f]:.3g} s")
            ax.set_xlabel(f"{long} [{units}]" if units else long)
            ax.set_ylabel(f"{other} [{cunits}]" if cunits else other)
        ax.set_title(long, fontsize=10)
        summary = f"{var}: {da.sizes[other]} series"
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig, summary


def save(fig, stem, formats=("png", "svg"), dpi: int = 150) -> list[Path]:
    """Save ``fig`` as ``stem.<fmt>`` for each format; close it; return the paths.

    SVG keeps its text as text (``svg.fonttype: none``), so labels stay editable.
    """
    import matplotlib
    import matplotlib.pyplot as plt

    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in formats:
        p = stem.with_name(f"{stem.name}.{fmt}")
        with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "mpsframe"}):
            fig.savefig(p, dpi=dpi, metadata={"Date": None} if fmt == "svg" else None)
        paths.append(p)
    plt.close(fig)
    return paths


# ---------------------------------------------------------------------------
# Animation
# ---------------------------------------------------------------------------
def _ffmpeg_available() -> bool:
    from matplotlib import animation, rcParams

    if animation.writers.is_available("ffmpeg"):
        return True
    try:  # a pip-installed ffmpeg binary (imageio-ffmpeg), if present
        import imageio_ffmpeg

        rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
        return animation.writers.is_available("ffmpeg")
    except Exception:
        return False


def animate(out: Output, target, var: str = "pressure", fps: int = 20, frames=None, clim=None, cmap: str = "viridis",
            dpi: int = 100, log=None) -> Path:
    """Write an animation of the particles coloured by ``var``, the simulated time in each frame.

    Parameters
    ----------
    out : Output
    target : str or Path
        ``.mp4`` (needs ffmpeg: on the PATH or from the ``imageio-ffmpeg``
        package; without it a GIF is written next to it instead) or ``.gif``
        (pillow).
    var : str
        Colour variable (see :meth:`Output.field`).
    fps : int
        Frames per second of the video.
    frames : list of int, optional
        Frames to show; default all complete frames.
    clim : (float, float), optional
        Colour limits, fixed for the whole animation; default the 0.5 - 99.5 percentile
        range over (a sample of) the shown frames.
    cmap : str
    dpi : int
    log : file, optional
        Where to say that a GIF replaced the MP4 (default stderr).

    Returns
    -------
    Path
        The file written.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib import animation
    from matplotlib.colors import Normalize

    target = Path(target)
    frames = list(range(out.nframes)) if frames is None else list(frames)
    if not frames:
        raise ValueError("no frames to animate")
    suffix = target.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"{target}: expected a .mp4 or .gif file name")
    if suffix == ".mp4" and not _ffmpeg_available():
        target = target.with_suffix(".gif")
        print(f"mpsframe: no ffmpeg found (install ffmpeg or `pip install imageio-ffmpeg` for MP4); writing {target}",
              file=log or sys.stderr)
        suffix = ".gif"
    # colour limits over a sample of the frames (all of them for short animations)
    sample = frames if len(frames) <= 50 else [frames[int(i)] for i in np.linspace(0, len(frames) - 1, 50)]
    lo, hi, extend = _color_limits(out, var, sample, clim)
    norm = Normalize(lo, hi)
    width_px, height_px = 960, 540
    fig = plt.figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi)
    ax = fig.add_axes([0.08, 0.1, 0.78, 0.8])
    cax = fig.add_axes([0.88, 0.1, 0.025, 0.8])
    art = ParticleArtist(ax, out, var, norm, cmap)
    xy = [art.update(f) for f in (frames[0], frames[-1])]
    _limits(ax, xy, out.spacing)
    cb = fig.colorbar(art.colored, cax=cax, extend=extend)
    cb.set_label(art.label)
    title = ax.set_title("", fontsize=11)

    def draw(f):
        art.update(f)
        title.set_text(frame_title(float(out.times[f]), out.config))
        return art.grey, art.colored, title

    anim = animation.FuncAnimation(fig, draw, frames=frames, blit=False, repeat=False)
    if suffix == ".gif":
        writer = animation.PillowWriter(fps=fps)
    else:
        writer = animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    target.parent.mkdir(parents=True, exist_ok=True)
    anim.save(str(target), writer=writer, dpi=dpi)
    plt.close(fig)
    return target
