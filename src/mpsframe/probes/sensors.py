"""What every sensor shares: its label, its sampling clock, its sensing points.

A sensor is a probe that records a time series on its own interval instead of
one value per output frame (:mod:`mpsframe.series`): it samples in a stage
function of stage ``after_positions`` (probes come last in the step, so it sees
the final state of the step), buffers the samples and hands them to the writer
at every frame. Its variables are ``{label}...`` over the dimension
``{label}_time``, whose coordinate holds the simulated time of each sample [s].
The built-in sensors are ``pressure_sensor``, ``wave_gauge`` and ``force``
(docs/sensors.md).
"""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar, Optional

import numpy as np
from pydantic import Field, model_validator

from mpsframe.components import Params, Probe
from mpsframe.errors import ConfigError
from mpsframe.series import SeriesRecorder
from mpsframe.stages import StageFunction
from mpsframe.variables import series

#: the loops of the sensors (kernel sums at points, pair forces on a body)
LOOPS = Path(__file__).with_name("sensor_loops.py")


class SensorParams(Params):
    label: Optional[str] = Field(
        None, pattern=r"^[A-Za-z][A-Za-z0-9_]*$",
        description="name of the series in the output: variables {label}..., time dimension {label}_time; "
                    "default the probe's name; unique among the probes")
    every: float = Field(0.0, ge=0, description="sampling interval [s]: a sample at the end of the first step that reaches "
                                                "each multiple of it; 0 = every step")


class PointSensorParams(SensorParams):
    points: list[list[float]] = Field(..., min_length=1, description="sensing points [m], one list of coordinates each")
    names: Optional[list[str]] = Field(None, description="names of the points (the {label}_point coordinate); default 1, 2, ...")

    @model_validator(mode="after")
    def _names(self):
        if self.names is not None:
            if len(self.names) != len(self.points):
                raise ValueError(f"names: given {len(self.names)} names for {len(self.points)} points; one name per point")
            if len(set(self.names)) != len(self.names):
                raise ValueError("names: the point names must all differ")
        return self


def config_key(sim, params) -> str:
    """The dotted config key of the probe whose params are ``params`` (``probes.N``)."""
    for i, pc in enumerate(sim.config.probes or []):
        if pc is params:
            return f"probes.{i}"
    return "probes"


def check_labels(config) -> None:
    """Labels (default: the probe's name) must be unique among the probes that take one.

    Raises
    ------
    ConfigError
        ``probes.N.label`` of the second probe of a colliding pair.
    """
    seen = {}
    for j, pc in enumerate(config.probes or []):
        if "label" not in type(pc).model_fields:
            continue
        label = pc.label or pc.name
        if label in seen:
            raise ConfigError(f"probes.{j}.label: given {label!r}, which probes.{seen[label]} has too (a probe's label "
                              "defaults to its name); allowed: a label no other probe has (it names the output variables)")
        seen[label] = j


class Sensor(Probe):
    """Base of the sensors: the label, the clock and the buffer (module docstring).

    A subclass implements :meth:`measure` (one sample of the current state, ``{var: value}``)
    and :meth:`series_variables`, and names what it reads in ``reads``.
    """

    #: what :meth:`measure` reads, for the step plan
    reads: ClassVar[tuple] = ("position",)

    def setup(self, sim) -> None:
        check_labels(sim.config)
        self.key = config_key(sim, self.params)
        self.label = self.params.label or self.name
        self.time_dim = f"{self.label}_time"
        self.recorder = SeriesRecorder(self.params.every)

    def measure(self, sim) -> dict:
        """``{var: value}``: one sample of the current state."""
        raise NotImplementedError

    def stage_functions(self, sim) -> list[StageFunction]:
        every = self.params.every
        clock = "every step" if every == 0 else f"every {every:g} s"
        return [StageFunction("after_positions", f"series {self.label} ({clock})", self._stage, reads=self.reads)]

    def _stage(self, sim) -> None:
        t = sim.time + sim.dt  # the time of the state at the end of this step (Simulation.step adds dt after the plan)
        if self.recorder.due(t):
            self.recorder.record(t, self.measure(sim))

    def drain_series(self, sim) -> dict:
        return {self.time_dim: self.recorder.drain(sim.time, lambda: self.measure(sim))}

    def restart_state(self, sim) -> dict:
        # keyed by the label: two sensors of one kind must not share a restart variable
        return {f"{self.label}_{k}": v for k, v in self.recorder.restart_state().items()}

    def load_restart_state(self, sim, values) -> None:
        prefix = f"{self.label}_"
        self.recorder.load_restart_state({k[len(prefix):]: v for k, v in values.items()})


class PointSensor(Sensor):
    """A sensor at named points: the point coordinates ``{label}_point`` and positions ``{label}_position``."""

    #: coordinates each point takes: "dim" (a point in space) or "horizontal" (dim - 1)
    point_coordinates: ClassVar[str] = "dim"

    def setup(self, sim) -> None:
        super().setup(sim)
        d = sim.dim
        n = d if self.point_coordinates == "dim" else d - 1
        axes = ("x", "y", "z")[:d] if d == 3 else ("x", "y")
        what = f"{n} coordinate{'s' if n > 1 else ''} ({', '.join(axes[:n])})"
        if self.point_coordinates != "dim":
            what = f"the horizontal position, {what}"
        for k, pt in enumerate(self.params.points):
            if len(pt) != n:
                raise ConfigError(f"{self.key}.points.{k}: given {pt}; expected {what} in scene.dim {d}")
        self.points = np.array(self.params.points, float).reshape(len(self.params.points), n)
        self.point_names = list(self.params.names or [str(k + 1) for k in range(len(self.points))])

    @property
    def point_dim(self) -> str:
        return f"{self.label}_point"

    def point_coords(self, positions) -> dict:
        """The coordinates of the point dimension: names and (point, dim) positions [m]."""
        return {self.point_dim: (np.array(self.point_names, dtype=object), {"long_name": "name of the sensing point"}),
                f"{self.label}_position": ((self.point_dim, "dim"), np.asarray(positions, float),
                                           {"units": "m", "long_name": f"position of the points of {self.label}"})}

    def point_series(self, units: str, long_name: str, positions) -> list:
        """The one series of a point sensor: ``{label}`` over (``{label}_time``, ``{label}_point``)."""
        return [series(self.label, units, long_name, self.time_dim, dims=(self.point_dim,),
                       sizes={self.point_dim: len(self.points)}, coords=self.point_coords(positions))]


__all__ = ["Sensor", "PointSensor", "SensorParams", "PointSensorParams", "check_labels", "config_key", "LOOPS"]
