"""Metric components (kind ``"metric"``): scalar scores of one run's output file.

A metric is a registered component like a kernel or a pressure solver: a class
with a ``name``, a pydantic ``Params`` model (its keys in a study file's
``metrics:`` entry), a declaration of the variables it produces
(:attr:`Metric.outputs`) and :meth:`Metric.compute`, which reads an
xarray-readable output file (the layout of DESIGN.md section 3) and returns
those variables as numbers. Studies (``mpsframe study``) and validation
(``mpsframe validate``) evaluate metrics on the worker that ran the case.

A metric that cannot be evaluated on a file (a variable or config key it needs
is not there, the run ended too early) raises :class:`MetricUnavailable` with a
one-line reason that names what is missing; the study records NaN and the reason.

This module imports only numpy (it is imported whenever the registry is built).
"""

from __future__ import annotations

import json
import math
import re
from typing import ClassVar, Literal, Optional

import numpy as np
from pydantic import Field

from mpsframe.components import Component, Params
from mpsframe.state import FLUID


class MetricUnavailable(ValueError):
    """The metric cannot be evaluated on this output; the message says why."""


class Metric(Component):
    """Base of the metric components.

    Attributes
    ----------
    name : str
        Registered name, used in a study's ``metrics:`` list.
    Params : type
        Pydantic model of the metric's options (``extra="forbid"``).
    outputs : dict
        ``{variable: {"units": ..., "long_name": ...}}``: the values
        :meth:`compute` returns, declared up front so that a results table has
        the columns even where a case could not be scored.
    requires : tuple of str
        Output-file variables the metric reads (checked by :meth:`require`).
    example_config : dict
        A small run config (merged over the default dam break) whose output the
        metric can score: the contract tests run it once and evaluate the metric on it.
    """

    outputs: ClassVar[dict] = {}
    requires: ClassVar[tuple] = ()

    def __init__(self, params=None, config=None):
        super().__init__(params if params is not None else self.Params(), config)

    def compute(self, ds, outcome: dict) -> dict:
        """Score one run.

        Parameters
        ----------
        ds : xarray.Dataset
            The run's output file, loaded.
        outcome : dict
            What the runner knows beyond the file: ``status`` ("completed",
            "failed", ...), ``failure_time`` [s] (NaN unless failed),
            ``end_time`` [s] (simulated time reached) and ``config`` (the
            resolved config as a dict).

        Returns
        -------
        dict
            ``{variable: float}`` for every key of :attr:`outputs`.
        """
        raise NotImplementedError

    # helpers --------------------------------------------------------------
    def require(self, ds, names=None) -> None:
        """Raise :class:`MetricUnavailable` naming the variables ``ds`` lacks."""
        names = tuple(self.requires if names is None else names)
        missing = [n for n in names if n not in ds.variables]
        if missing:
            have = ", ".join(sorted(str(v) for v in ds.data_vars)) or "(none)"
            raise MetricUnavailable(
                f"metric {self.name!r} needs output variable(s) {', '.join(missing)}; this file has: {have}")

    def config_value(self, config: dict, dotted: str, given=None):
        """``given`` if not None, else the value at ``dotted`` in the resolved config,
        else :class:`MetricUnavailable` naming the key."""
        if given is not None:
            return given
        cur = config
        for k in dotted.split("."):
            if not isinstance(cur, dict) or cur.get(k) is None:
                raise MetricUnavailable(f"metric {self.name!r} needs config key {dotted} (or the metric parameter for it)")
            cur = cur[k]
        return cur


def run_config(ds, outcome: Optional[dict] = None) -> dict:
    """The resolved config of a run: ``outcome["config"]`` or the file's ``config`` attribute."""
    if outcome and outcome.get("config"):
        return outcome["config"]
    if "config" not in ds.attrs:
        raise MetricUnavailable("the output file has no 'config' attribute")
    return json.loads(ds.attrs["config"])


_FAILED = re.compile(r"^failed: (?P<reason>.*) at t=(?P<t>[-+0-9.eEinfa]+)$")


def outcome_from_file(ds) -> dict:
    """An ``outcome`` dict (see :meth:`Metric.compute`) read from a file's attributes alone."""
    status = str(ds.attrs.get("status", "unknown"))
    t = np.asarray(ds["time"].values, float) if "time" in ds.variables else np.zeros(1)
    out = {"status": status, "failure_time": math.nan, "reason": "", "end_time": float(t[-1]) if t.size else math.nan}
    m = _FAILED.match(status)
    if m:
        out.update(status="failed", reason=m.group("reason"), failure_time=float(m.group("t")))
    try:
        out["config"] = json.loads(ds.attrs["config"])
    except (KeyError, ValueError):
        out["config"] = {}
    return out


# --------------------------------------------------------------------------
# front error against Martin & Moyce (1952)
# --------------------------------------------------------------------------
class FrontErrorParams(Params):
    t_max: float = Field(3.0, gt=0, description="last dimensionless time T = t sqrt(2 g / a) of the reference points used")
    min_thickness: Optional[float] = Field(
        None, gt=0,
        description="front definition: null = the connected body of the front probe (spacing-relative); a height [m] = "
                    "the leading column of the body whose film is at least this thick (needs position and kind)")


class FrontError(Metric):
    """Surge-front error of a dam break against Martin & Moyce (1952), n^2 = 2.

    ``front_rms`` = sqrt(mean_k (Z_sim(T_k) - Z_ref(T_k))^2) over the reference
    points with T_k <= ``t_max``, Z = x_front / a, T = t sqrt(2 g / a);
    ``front_bias`` = mean_k (Z_sim(T_k) - Z_ref(T_k)) (positive: ahead of the
    experiment). The simulated front is interpolated linearly to T_k. Two
    definitions: by default that of the connected body (the ``front`` probe:
    particles with at least two fluid neighbours within 1.5 spacings, spray
    excluded); with ``min_thickness`` [m] the leading vertical column of that
    body, one spacing wide, whose film is at least that thick, a threshold that
    does not shrink with the spacing (:func:`mpsframe.analysis.metrics.thick_front`).
    """

    name = "front_error"
    Params = FrontErrorParams
    #: the dam break, 10 across, to T = t sqrt(2 g / a) = 3.1 (past the last reference point of T <= t_max = 3)
    example_config = {"scene": {"name": "dam_break", "spacing": 0.05715 / 10}, "time": {"end": 0.17},
                      "output": {"every": 0.01}}
    requires = ("front_position",)
    outputs = {"front_rms": {"units": "1", "long_name": "RMS of Z_sim - Z_ref against Martin & Moyce (1952), T <= t_max"},
               "front_bias": {"units": "1", "long_name": "mean of Z_sim - Z_ref against Martin & Moyce (1952), T <= t_max"}}

    def compute(self, ds, outcome):
        from mpsframe.analysis.metrics import martin_moyce_errors

        thick = self.params.min_thickness
        self.require(ds, ("front_position",) if thick is None else ("position", "kind"))
        cfg = run_config(ds, outcome)
        if "column_width" not in cfg.get("scene", {}):
            raise MetricUnavailable(f"metric {self.name!r} needs a dam-break scene (config key scene.column_width)")
        try:
            _, err = martin_moyce_errors(ds, self.params.t_max, thick)
        except ValueError as exc:
            raise MetricUnavailable(f"metric {self.name!r}: {exc}") from None
        return {"front_rms": float(np.sqrt(np.mean(err ** 2))), "front_bias": float(np.mean(err))}


# --------------------------------------------------------------------------
# bed pressure of a resting tank
# --------------------------------------------------------------------------
class BedPressureParams(Params):
    window: float = Field(0.2, ge=0, description="average over the last `window` seconds of the run [s]; 0 = the last frame only")
    depth: Optional[float] = Field(None, gt=0, description="water depth H [m]; default scene.water_depth")


class BedPressure(Metric):
    """Bed-pressure error and noise of a resting tank against hydrostatics, rho g H.

    Over the frames with t >= t_end - ``window`` (the ``tank`` probe):
    ``bed_pressure_error`` = |mean_t p_bed / (rho g H) - 1|;
    ``bed_pressure_ratio`` = mean_t p_bed / (rho g H) (signed);
    ``bed_pressure_noise`` = std_t p_bed / (rho g H) (sloshing, acoustic waves);
    ``bed_pressure_spread`` = mean_t of the spread over the bottom row / (rho g H)
    (particle-to-particle noise). H is ``scene.water_depth``.
    """

    name = "bed_pressure"
    Params = BedPressureParams
    #: a resting tank with the tank probe (the scene's default), 10 x 5 particles
    example_config = {"scene": {"name": "hydrostatic", "spacing": 0.02, "tank_length": 0.2, "water_depth": 0.1,
                                "tank_height": 0.2}}
    requires = ("bed_pressure", "bed_pressure_std")
    outputs = {
        "bed_pressure_error": {"units": "1", "long_name": "|time-mean bed pressure / (rho g H) - 1|"},
        "bed_pressure_ratio": {"units": "1", "long_name": "time-mean bed pressure / (rho g H)"},
        "bed_pressure_noise": {"units": "1", "long_name": "std over time of the bed pressure / (rho g H)"},
        "bed_pressure_spread": {"units": "1", "long_name": "mean spread of the bed pressure along the bed / (rho g H)"},
    }

    def compute(self, ds, outcome):
        self.require(ds)
        cfg = run_config(ds, outcome)
        depth = float(self.config_value(cfg, "scene.water_depth", self.params.depth))
        rho = float(self.config_value(cfg, "fluid.density"))
        g = float(self.config_value(cfg, "fluid.gravity"))
        ref = rho * g * depth
        if ref <= 0:
            raise MetricUnavailable(f"metric {self.name!r}: rho g H = {ref} Pa; needs gravity and a water depth")
        t = np.asarray(ds["time"].values, float)
        sel = t >= t[-1] - self.params.window - 1e-12
        pb = np.asarray(ds["bed_pressure"].values, float)[sel]
        sd = np.asarray(ds["bed_pressure_std"].values, float)[sel]
        mean = float(np.nanmean(pb))
        return {
            "bed_pressure_error": abs(mean / ref - 1.0),
            "bed_pressure_ratio": mean / ref,
            "bed_pressure_noise": float(np.nanstd(pb)) / ref,
            "bed_pressure_spread": float(np.nanmean(sd)) / ref,
        }


# --------------------------------------------------------------------------
# velocity profile of a channel against an analytic solution
# --------------------------------------------------------------------------
def poiseuille_startup(y, t, height, body_force, nu, terms=200):
    """Plane Poiseuille flow started from rest, u(y, t) [m s-1].

    Plates at y = 0 and y = L = ``height``, body force F = ``body_force``
    [m s-2] along x from t = 0, kinematic viscosity nu [m2 s-1] (Morris, Fox &
    Zhu 1997, J. Comput. Phys. 136, eq. 21)::

        u = F y (L - y) / (2 nu)
            - sum_n 4 F L^2 / (nu pi^3 (2n+1)^3) sin(pi y (2n+1) / L) exp(-(2n+1)^2 pi^2 nu t / L^2)

    At t = inf (pass ``math.inf``) this is the steady parabola with u_max = F L^2 / (8 nu).
    """
    y = np.asarray(y, float)
    u = body_force * y * (height - y) / (2.0 * nu)
    if math.isfinite(t):
        k = 2 * np.arange(terms) + 1
        decay = np.exp(-(k ** 2) * math.pi ** 2 * nu * t / height ** 2)
        coef = 4.0 * body_force * height ** 2 / (nu * math.pi ** 3 * k ** 3) * decay
        u = u - (coef[None, :] * np.sin(math.pi * np.outer(y, k) / height)).sum(axis=1)
    return u


def open_channel_steady(y, depth, body_force, nu):
    """Steady uniform open-channel flow, u(y) = F (h y - y^2 / 2) / nu [m s-1]:
    no slip at the bed y = 0, no shear at the free surface y = h = ``depth``."""
    y = np.asarray(y, float)
    return body_force * (depth * y - 0.5 * y * y) / nu


def bingham_poiseuille_steady(y, height, body_force, rho, tau_B, mu_B):
    """Steady plane Poiseuille flow of a Bingham fluid, u(y) [m s-1].

    Plates at y = 0 and y = L = ``height``, half-width h = L/2, s = |y - h|,
    driving G = rho F [Pa m-1], plug half-width y0 = tau_B / G::

        u = (G / mu_B) [ (h^2 - s^2) / 2 - y0 (h - s) ]   for y0 <= s <= h
        u = (G / mu_B) (h - y0)^2 / 2                      for s < y0 (plug)

    and u = 0 everywhere when y0 >= h (the shipped table
    ``data/analytic_bingham_plane_poiseuille.csv`` gives the same in units of G h^2 / mu_B).
    """
    y = np.asarray(y, float)
    h = 0.5 * height
    G = rho * body_force
    y0 = tau_B / G if G > 0 else math.inf
    if y0 >= h:
        return np.zeros_like(y)
    s = np.minimum(np.abs(y - h), h)
    u = (G / mu_B) * (0.5 * (h * h - s * s) - y0 * (h - s))
    plug = (G / mu_B) * 0.5 * (h - y0) ** 2
    return np.where(s < y0, plug, u)


class VelocityProfileParams(Params):
    profile: Literal["poiseuille", "open_channel", "bingham"] = Field(
        "poiseuille",
        description="analytic profile: poiseuille (plane channel from rest, Morris et al. 1997), open_channel (steady, free surface), bingham (steady Bingham plane Poiseuille)")
    time: Optional[float] = Field(None, ge=0, description="compare at the frame nearest this time [s]; default the last frame")
    height: Optional[float] = Field(None, gt=0, description="channel height L or open-channel depth h [m]; default scene.channel_height, else scene.water_depth, else the extent of the fluid at frame 0")
    bottom: Optional[float] = Field(None, description="height of the lower wall [m]; default the lowest fluid particle at frame 0 minus spacing/2")
    body_force: Optional[float] = Field(None, description="driving acceleration F [m s-2]; default scene.body_force")
    steady: bool = Field(False, description="poiseuille: compare with the steady parabola instead of the start-up solution")


class VelocityProfile(Metric):
    """Streamwise velocity profile of a channel against an analytic profile.

    The simulated profile of one frame (default the last) is, in this order of
    preference: the ``channel_profile`` probe's band-averaged velocity
    (``profile_velocity`` at ``profile_height`` above the lower plate); the
    open-channel ``velocity_profile`` probe's time-window mean (``profile_u`` at
    ``profile_z`` above the bed, bins above the depth ignored); else the fluid
    particles binned by height in bins one spacing high (needs ``position``,
    ``velocity`` and ``kind``). Each bin's mean u_x is compared with the analytic
    u(y) at the bin height: ``velocity_profile_error`` =
    sqrt(mean_bins (u_sim - u_ref)^2) / max|u_ref|.
    Channel height (or open-channel depth): ``height``, else
    ``scene.channel_height``, else ``scene.water_depth``, else the fluid extent
    at frame 0; driving force ``scene.body_force``; viscosity
    ``viscosity.mu`` (Newtonian) or ``viscosity.mu_B`` / ``viscosity.tau_B``
    (Bingham); density ``fluid.density``. A file that lacks what is needed gives
    :class:`MetricUnavailable` naming the missing variables or keys.
    """

    name = "velocity_profile"
    Params = VelocityProfileParams
    #: start-up plane Poiseuille flow in the channel scene (the channel_profile probe), 10 particles across
    example_config = {"scene": {"name": "channel", "spacing": 0.001, "channel_length": 0.012, "channel_height": 0.01,
                                "body_force": 0.08},
                      "fluid": {"gravity": 0.0}, "viscosity": {"model": "newtonian", "mu": 0.1},
                      "time": {"end": 0.02}, "output": {"every": 0.01}}
    requires = ("position", "velocity", "kind")
    outputs = {
        "velocity_profile_error": {"units": "1", "long_name": "RMS of u_sim - u_ref over height bins / max |u_ref|"},
        "velocity_max_ratio": {"units": "1", "long_name": "max binned u_sim / max u_ref"},
    }

    def compute(self, ds, outcome):
        pr = self.params
        cfg = run_config(ds, outcome)
        rho = float(self.config_value(cfg, "fluid.density"))
        force = float(self.config_value(cfg, "scene.body_force", pr.body_force))
        t = np.asarray(ds["time"].values, float)
        f = len(t) - 1 if pr.time is None else int(np.argmin(np.abs(t - pr.time)))
        sc = cfg.get("scene") or {}
        probe = None
        if "profile_velocity" in ds.variables and "profile_height" in ds.variables:
            probe = ("profile_velocity", "profile_height")  # channel_profile probe (channel scene)
        elif "profile_u" in ds.variables and "profile_z" in ds.variables:
            probe = ("profile_u", "profile_z")  # velocity_profile probe (open channel), time-window mean
        if probe is not None:
            ub = np.asarray(ds[probe[0]].values[f], float)
            z = ds[probe[1]]
            yb = np.asarray(z.values[f] if "time" in z.dims else z.values, float)
            height = pr.height or sc.get("channel_height") or sc.get("water_depth")
            if height is None:
                l0 = float(self.config_value(cfg, "scene.spacing"))
                height = float(np.nanmax(yb) + 0.5 * l0)
            height = float(height)
            ok = np.isfinite(yb) & np.isfinite(ub) & (yb >= 0) & (yb <= height)
            yb, ub = yb[ok], ub[ok]
        else:
            try:
                self.require(ds)
            except MetricUnavailable:
                have = ", ".join(sorted(str(v) for v in ds.data_vars)) or "(none)"
                raise MetricUnavailable(
                    f"metric {self.name!r} needs output variables profile_velocity and profile_height (the channel_profile "
                    f"probe) or position, velocity and kind; this file has: {have}") from None
            yb, ub, height = self._binned(ds, cfg, f, t)
        if yb.size == 0:
            raise MetricUnavailable(f"metric {self.name!r}: no fluid inside the channel at t = {t[f]:.4g} s")
        if pr.profile == "bingham":
            mu_B = float(self.config_value(cfg, "viscosity.mu_B"))
            tau_B = float(self.config_value(cfg, "viscosity.tau_B"))
            ref = bingham_poiseuille_steady(yb, height, force, rho, tau_B, mu_B)
        else:
            nu = float(self.config_value(cfg, "viscosity.mu")) / rho
            if pr.profile == "open_channel":
                ref = open_channel_steady(yb, height, force, nu)
            else:
                ref = poiseuille_startup(yb, math.inf if pr.steady else float(t[f]), height, force, nu)
        scale = float(np.abs(ref).max())
        if scale <= 0:
            raise MetricUnavailable(f"metric {self.name!r}: the analytic profile is zero (no driving force, or the yield stress holds the fluid)")
        return {"velocity_profile_error": float(np.sqrt(np.mean((ub - ref) ** 2)) / scale),
                "velocity_max_ratio": float(ub.max() / scale)}

    def _binned(self, ds, cfg, f, t):
        """(bin heights, bin-mean u_x, channel height) from the particles of frame ``f``."""
        pr = self.params
        l0 = float(self.config_value(cfg, "scene.spacing"))
        kind0 = np.asarray(ds["kind"].values[0])
        y0 = np.asarray(ds["position"].values[0, :, -1], float)[kind0 == FLUID]
        if y0.size == 0:
            raise MetricUnavailable(f"metric {self.name!r}: no fluid particles at frame 0")
        bottom = pr.bottom if pr.bottom is not None else float(y0.min()) - 0.5 * l0
        sc = cfg.get("scene") or {}
        height = pr.height or sc.get("channel_height") or sc.get("water_depth") or float(y0.max()) + 0.5 * l0 - bottom
        height = float(height)
        kind = np.asarray(ds["kind"].values[f])
        fl = kind == FLUID
        y = np.asarray(ds["position"].values[f, :, -1], float)[fl] - bottom
        u = np.asarray(ds["velocity"].values[f, :, 0], float)[fl]
        ok = np.isfinite(y) & np.isfinite(u) & (y >= 0) & (y <= height)
        y, u = y[ok], u[ok]
        nb = max(1, int(round(height / l0)))
        b = np.clip((y / height * nb).astype(int), 0, nb - 1)
        cnt = np.bincount(b, minlength=nb)
        has = cnt > 0
        yb = np.bincount(b, weights=y, minlength=nb)[has] / cnt[has]
        ub = np.bincount(b, weights=u, minlength=nb)[has] / cnt[has]
        return yb, ub, height


# --------------------------------------------------------------------------
# conservation: particle count (mass) and number density
# --------------------------------------------------------------------------
class Conservation(Metric):
    """Drift of mass and number density between the first and the last frame.

    ``mass_drift`` = N_fluid(end) / N_fluid(0) - 1 (each particle carries the
    same mass; nonzero with open boundaries or lost particles);
    ``number_density_drift`` = mean_fluid n(end) / mean_fluid n(0) - 1 (the
    compression a weakly-compressible run accumulates; ~0 for an incompressible
    solver); ``number_density_max`` = max_fluid n / n0 at the last frame.
    """

    name = "conservation"
    example_config = {"scene": {"name": "dam_break", "spacing": 0.05715 / 10}}
    requires = ("kind", "number_density")
    outputs = {
        "mass_drift": {"units": "1", "long_name": "relative change of the fluid particle count (mass)"},
        "number_density_drift": {"units": "1", "long_name": "relative change of the mean fluid number density"},
        "number_density_max": {"units": "1", "long_name": "max fluid n / n0 at the last frame"},
    }

    def compute(self, ds, outcome):
        self.require(ds)
        cfg = run_config(ds, outcome)
        kind = np.asarray(ds["kind"].values)
        n = np.asarray(ds["number_density"].values, float)
        first, last = kind[0] == FLUID, kind[-1] == FLUID
        if not first.any():
            raise MetricUnavailable(f"metric {self.name!r}: no fluid particles at frame 0")
        n0 = (cfg.get("derived") or {}).get("n0")
        return {
            "mass_drift": float(last.sum() / first.sum() - 1.0),
            "number_density_drift": float(np.nanmean(n[-1][last]) / np.nanmean(n[0][first]) - 1.0) if last.any() else math.nan,
            "number_density_max": float(np.nanmax(n[-1][last]) / n0) if (n0 and last.any()) else math.nan,
        }


# --------------------------------------------------------------------------
# time to failure
# --------------------------------------------------------------------------
class TimeToFailure(Metric):
    """When a run broke down.

    ``time_to_failure`` [s]: the simulated time of the numerical failure, or the
    time reached (``time.end``) when the run completed, i.e. "survived at least";
    ``failed``: 1 for a numerical failure, 0 otherwise; ``survived_fraction`` =
    time reached / ``time.end``.
    """

    name = "time_to_failure"
    example_config = {"scene": {"name": "dam_break", "spacing": 0.05715 / 10}}
    outputs = {
        "time_to_failure": {"units": "s", "long_name": "simulated time of the failure (time reached when the run completed)"},
        "failed": {"units": "1", "long_name": "1 where the run failed numerically"},
        "survived_fraction": {"units": "1", "long_name": "simulated time reached / time.end"},
    }

    def compute(self, ds, outcome):
        oc = outcome or outcome_from_file(ds)
        cfg = run_config(ds, oc) if ds is not None else oc.get("config") or {}
        end = float((cfg.get("time") or {}).get("end", math.nan))
        failed = oc.get("status") == "failed"
        reached = float(oc["failure_time"]) if failed else float(oc.get("end_time", math.nan))
        return {
            "time_to_failure": reached,
            "failed": 1.0 if failed else 0.0,
            "survived_fraction": reached / end if end > 0 else (0.0 if failed else 1.0),
        }


# --------------------------------------------------------------------------
# incompressibility error (the number_density_error probe)
# --------------------------------------------------------------------------
class NumberDensityErrorMetricParams(Params):
    t_min: float = Field(0.0, ge=0, description="score the frames with t >= t_min [s] (0: every frame after the first)")


class NumberDensityErrorMetric(Metric):
    """Time statistics of the interior number-density error (probe ``number_density_error``).

    Over the frames after the first with t >= ``t_min``: ``number_density_error_rms``
    = mean_t of the frame's RMS of n/n0 - 1 over the interior fluid,
    ``number_density_error_bias`` = mean_t of its mean (positive: compressed), and
    ``number_density_error_peak`` = max_t of the frame's largest |n/n0 - 1|.
    """

    name = "number_density_error"
    Params = NumberDensityErrorMetricParams
    #: a resting tank with the probe, 10 x 5 particles
    example_config = {"scene": {"name": "hydrostatic", "spacing": 0.02, "tank_length": 0.2, "water_depth": 0.1,
                                "tank_height": 0.2},
                      "probes": [{"name": "number_density_error"}, {"name": "tank"}]}
    requires = ("number_density_error_rms", "number_density_error_mean", "number_density_error_max")
    outputs = {
        "number_density_error_rms": {"units": "1", "long_name": "time-mean RMS of n/n0 - 1 over the interior fluid"},
        "number_density_error_bias": {"units": "1", "long_name": "time-mean of the mean n/n0 - 1 over the interior fluid"},
        "number_density_error_peak": {"units": "1", "long_name": "largest |n/n0 - 1| of the interior fluid over the frames"},
    }

    def compute(self, ds, outcome):
        self.require(ds)
        t = np.asarray(ds["time"].values, float)
        sel = (np.arange(t.size) > 0) & (t >= self.params.t_min - 1e-12)
        if not sel.any():
            raise MetricUnavailable(f"metric {self.name!r}: no frame after the first with t >= t_min = {self.params.t_min} s")
        return {
            "number_density_error_rms": float(np.nanmean(np.asarray(ds["number_density_error_rms"].values, float)[sel])),
            "number_density_error_bias": float(np.nanmean(np.asarray(ds["number_density_error_mean"].values, float)[sel])),
            "number_density_error_peak": float(np.nanmax(np.asarray(ds["number_density_error_max"].values, float)[sel])),
        }


BUILTIN_METRICS = (FrontError, BedPressure, VelocityProfile, Conservation, TimeToFailure, NumberDensityErrorMetric)


def evaluate_metrics(metrics, ds, outcome) -> tuple[dict, list[str]]:
    """Run ``metrics`` (instances) on one output; NaN and a note where one is unavailable.

    Returns
    -------
    values : dict
        ``{variable: float}`` over the ``outputs`` of all metrics.
    notes : list of str
        One line per metric that could not be evaluated.
    """
    values, notes = {}, []
    for m in metrics:
        try:
            if ds is None and m.requires:
                raise MetricUnavailable(f"metric {m.name!r}: the run wrote no output file")
            got = m.compute(ds, outcome)
        except MetricUnavailable as exc:
            got, note = {}, str(exc)
            notes.append(note)
        except Exception as exc:  # a broken metric must not lose the case
            got = {}
            notes.append(f"metric {m.name!r} raised {type(exc).__name__}: {exc}")
        for var in m.outputs:
            v = got.get(var, math.nan)
            values[var] = float(v) if v is not None else math.nan
    return values, notes
