"""The ``pressure_sensor`` probe: the pressure at points on a wall or body surface, as a time series."""

from __future__ import annotations

import math
from typing import Optional, Union

import numpy as np
from pydantic import Field

from mpsframe.errors import ConfigError
from mpsframe.operators.generate import load_loops
from mpsframe.probes.sensors import LOOPS, PointSensor, PointSensorParams


class PressureSensorParams(PointSensorParams):
    radius: Optional[float] = Field(None, gt=0, description="radius of the kernel mean [m]; default the gradient radius "
                                                            "re of the run (kernel.re x scene.spacing)")
    normal: Optional[Union[list[float], list[list[float]]]] = Field(
        None, description="unit normal into the fluid, one for every point or one per point; the sensing point is "
                          "moved offset along it (default: no normal, the point itself is sampled)")
    offset: Optional[float] = Field(None, ge=0, description="distance [m] the sensing point is moved into the fluid "
                                                            "along the normal; default half a spacing (needs normal)")
    diameter: Optional[float] = Field(None, gt=0, description="sensing diameter [m] of the transducer: the mean over a "
                                                              "segment (2D) or disc (3D) across the normal (needs normal)")


def _tangents(n):
    """Unit vectors spanning the plane normal to the unit vector ``n`` (one in 2D, two in 3D)."""
    if n.size == 2:
        return [np.array([-n[1], n[0]])]
    a = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    return [t1, np.cross(n, t1)]


def face_points(centre, normal, diameter, spacing):
    """Sampling points of a sensing face: the centres of a segment (2D) or of the cells of a
    square grid inside a disc (3D) of the given diameter across ``normal``, at most
    ``spacing`` apart (the midpoint rule of the face average)."""
    m = max(1, math.ceil(diameter / spacing - 1e-9))
    s = -0.5 * diameter + (np.arange(m) + 0.5) * diameter / m
    tang = _tangents(normal)
    if len(tang) == 1:
        return centre + s[:, None] * tang[0]
    a, b = np.meshgrid(s, s, indexing="ij")
    inside = a * a + b * b <= (0.5 * diameter) ** 2 * (1 + 1e-12)
    if not inside.any():
        return centre[None, :].copy()
    return centre + a[inside][:, None] * tang[0] + b[inside][:, None] * tang[1]


class PressureSensor(PointSensor):
    """Pressure at points on a wall or body surface [Pa], as a transducer there reads it.

    At each sensing point x_s, the Shepard-normalised kernel mean of the pressure
    of the fluid particles j within the radius R::

        p_s = sum_j W(|x_s - x_j|, R) p_j / sum_j W(|x_s - x_j|, R)

    with the run's kernel W and R = ``radius`` (default the gradient radius re).
    Dividing by the sum of the weights (Shepard normalisation: Monaghan 1992,
    Annu. Rev. Astron. Astrophys. 30:543; Randles & Libersky 1996, Comput.
    Methods Appl. Mech. Eng. 139:375) makes the mean exact for a constant
    pressure however few fluid particles are near (a point on a wall sees fluid
    on one side only); the same Shepard-interpolated probe is the practice of
    the DualSPHysics MeasureTool (Crespo et al. 2015, Comput. Phys. Commun.
    187:204-216). No fluid within R (a dry point): p_s = 0 Pa. No filtering: the
    series holds the pressure noise of the method.

    With a ``normal`` (the unit normal into the fluid, one for every point or one
    per point), the sensing point is moved ``offset`` (default l0/2) into the
    fluid along it: on the surface itself the mean reaches only half a kernel
    into the fluid. With a ``diameter`` (the sensing face of a real transducer),
    the value is the mean of p_s over points at most l0/2 apart across the
    face: a segment perpendicular to the normal in 2D, a disc in 3D (dry points
    count as 0 Pa: a partly wetted face).

    Variables: ``{label}`` [Pa] over (``{label}_time``, ``{label}_point``);
    ``{label}_point`` holds the point names, ``{label}_position`` (point, dim)
    the given points [m].

    Cost: one compiled pass over the fluid particles per sensor (a box test,
    then the kernel sum for the few inside); measured 0.4 ms per sensor and
    sample at 20,000 fluid particles (2D, one thread).
    """

    name = "pressure_sensor"
    Params = PressureSensorParams
    reads = ("position", "pressure")
    #: two points on the bed of the default dam break: under the column and ahead of it
    example_config = {"scene": {"name": "dam_break", "spacing": 0.05715 / 10},
                      "probes": [{"name": "pressure_sensor", "label": "bed_pressure", "every": 0.0,
                                  "points": [[0.02, 0.0], [0.2, 0.0]], "normal": [0.0, 1.0], "diameter": 0.01}]}

    def setup(self, sim) -> None:
        super().setup(sim)
        pr, d, l0 = self.params, sim.dim, sim.l0
        self.radius = pr.radius if pr.radius is not None else sim.re
        normals = self._normals(d)
        for key in ("offset", "diameter"):
            if getattr(pr, key) is not None and normals is None:
                raise ConfigError(f"{self.key}.{key}: given {getattr(pr, key)}; needs {self.key}.normal "
                                  "(the unit normal into the fluid at each point)")
        offset = pr.offset if pr.offset is not None else 0.5 * l0
        self.faces = []  # the sampling points of each sensor
        for k, x in enumerate(self.points):
            if normals is None:
                self.faces.append(x[None, :].copy())
                continue
            centre = x + offset * normals[k]
            self.faces.append(face_points(centre, normals[k], pr.diameter, 0.5 * l0) if pr.diameter else centre[None, :])
        self.rmin = 1e-6 * l0 if sim.kernel.singular else 0.0
        self.loops = load_loops(LOOPS, sim.kernel)

    def _normals(self, d):
        normal = self.params.normal
        if normal is None:
            return None
        n = len(self.points)
        if normal and not isinstance(normal[0], list):
            rows, keys = [normal] * n, [f"{self.key}.normal"] * n
        else:
            if len(normal) != n:
                raise ConfigError(f"{self.key}.normal: given {len(normal)} normals for {n} points; "
                                  "allowed: one normal for every point, or one per point")
            rows, keys = normal, [f"{self.key}.normal.{k}" for k in range(n)]
        out = np.zeros((n, d))
        for k, (row, key) in enumerate(zip(rows, keys)):
            v = np.asarray(row, float)
            if v.shape != (d,) or not np.linalg.norm(v) > 0:
                raise ConfigError(f"{key}: given {row}; expected a non-zero vector of {d} components (scene.dim {d})")
            out[k] = v / np.linalg.norm(v)
        return out

    def series_variables(self, sim):
        return self.point_series("Pa", "pressure at the sensing points (Shepard kernel mean of the fluid pressure)",
                                 self.points)

    def measure(self, sim) -> dict:
        st = sim.state
        out = np.zeros(len(self.faces))
        for k, face in enumerate(self.faces):
            wsum, wvsum = np.zeros(len(face)), np.zeros(len(face))
            self.loops.face_sums(face, face.min(axis=0), face.max(axis=0), st.position, sim.fluid_idx, st.pressure,
                                 self.radius, self.rmin, sim.period, wsum, wvsum)
            wet = wsum > 0.0
            out[k] = np.where(wet, wvsum / np.where(wet, wsum, 1.0), 0.0).mean()
        return {self.label: out}
