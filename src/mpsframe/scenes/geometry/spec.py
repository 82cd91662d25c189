"""Config models of the geometry scene's shapes, and their checks against ``scene.dim``.

A shape is a mapping with exactly one key (``box``, ``polygon``, ``cylinder``,
``half_space``, ``mesh``, ``union``, ``intersection``, ``difference``); the CSG keys
hold lists of shapes. The models give the types (pydantic reports a wrong type with
its dotted key); :func:`check_shape` checks what needs the dimension (the number of
coordinates, 2D-only and 3D-only shapes) and the geometry (lo < hi, a simple polygon).
Every message is one line that starts with the dotted key.
"""

from __future__ import annotations

import json
from typing import ClassVar, Literal, Optional

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_serializer, model_validator

#: the keys of a shape mapping, in the order the messages list them
SHAPE_KEYS = ("box", "polygon", "cylinder", "half_space", "mesh", "union", "intersection", "difference")
#: coordinate names by dimension (the last axis is vertical)
AXES = {2: ("x", "z"), 3: ("x", "y", "z")}


def _given(value) -> str:
    return json.dumps(value, default=str)


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class BoxSpec(_Spec):
    lo: list[float] = Field(..., description="lower corner [m]")
    hi: list[float] = Field(..., description="upper corner [m]")


class PolygonSpec(_Spec):
    points: list[list[float]] = Field(..., description="vertices [[x, z], ...] [m] of a simple polygon, either orientation (2D only)")


class CylinderSpec(_Spec):
    center: list[float] = Field(..., description="centre [m]: of the disc (2D), of the axis segment (3D)")
    radius: float = Field(..., gt=0, description="radius [m]")
    axis: Optional[Literal["x", "y", "z"]] = Field(None, description="axis direction (3D only)")
    length: Optional[float] = Field(None, gt=0, description="length along the axis [m] (3D only)")


class HalfSpaceSpec(_Spec):
    point: list[float] = Field(..., description="a point of the bounding plane [m]")
    normal: list[float] = Field(..., description="normal of the plane, pointing out of the shape (its length does not matter)")


class MeshSpec(_Spec):
    path: str = Field(..., min_length=1, json_schema_extra={"file": True},
                      description="STL or OBJ file (3D only); a relative path in a config file is read from that file's "
                                  "folder (a config that is not a file: the working directory)")
    scale: float = Field(1.0, gt=0, description="factor on the file's coordinates (0.001 for a file in mm)")
    translate: list[float] = Field(default_factory=lambda: [0.0, 0.0, 0.0], description="shift after scaling [m]")


class ShapeSpec(_Spec):
    """A shape: exactly one of the keys below."""

    box: Optional[BoxSpec] = Field(None, description="axis-aligned box")
    polygon: Optional[PolygonSpec] = Field(None, description="simple polygon (2D)")
    cylinder: Optional[CylinderSpec] = Field(None, description="disc (2D) or finite cylinder along x, y or z (3D)")
    half_space: Optional[HalfSpaceSpec] = Field(None, description="the side of a plane opposite its normal")
    mesh: Optional[MeshSpec] = Field(None, description="closed triangle surface from an STL or OBJ file (3D)")
    union: Optional[list["ShapeSpec"]] = Field(None, description="points inside any of the shapes")
    intersection: Optional[list["ShapeSpec"]] = Field(None, description="points inside all of the shapes")
    difference: Optional[list["ShapeSpec"]] = Field(None, description="points inside the first shape and none of the others")

    #: keys of the mapping that are not the shape (a fluid region's velocity)
    other_keys: ClassVar[tuple] = ()

    @model_validator(mode="before")
    @classmethod
    def _one_shape(cls, data):
        if not isinstance(data, dict):
            return data
        keys = [k for k, v in data.items() if v is not None and k not in cls.other_keys]
        unknown = [k for k in keys if k not in SHAPE_KEYS]
        allowed = ", ".join(SHAPE_KEYS + cls.other_keys)
        if unknown:
            raise ValueError(f"{unknown[0]}: unknown shape key; allowed: {allowed}")
        if not keys:
            raise ValueError(f"a shape needs exactly one key, one of {', '.join(SHAPE_KEYS)}")
        if len(keys) > 1:
            raise ValueError(f"{keys[1]}: a shape takes exactly one key of {', '.join(SHAPE_KEYS)}; this one also has {keys[0]}")
        return data

    @model_serializer(mode="wrap")
    def _without_nulls(self, handler):
        return {k: v for k, v in handler(self).items() if v is not None}

    @property
    def key(self) -> str:
        """The shape key that is set."""
        return next(k for k in SHAPE_KEYS if getattr(self, k) is not None)

    @property
    def value(self):
        return getattr(self, self.key)


ShapeSpec.model_rebuild()


class FluidRegion(ShapeSpec):
    """A fluid region: a shape and, optionally, its initial velocity."""

    velocity: Optional[list[float]] = Field(None, description="uniform initial velocity of the region [m/s]; default at rest")

    other_keys: ClassVar[tuple] = ("velocity",)


def _coords(value, dim: int, key: str, what: str = "coordinates") -> np.ndarray:
    if len(value) != dim:
        raise ValueError(f"{key}: given {_given(value)}; expected {dim} {what} ({', '.join(AXES[dim])}) with scene.dim = {dim}")
    return np.asarray(value, float)


def check_box(lo, hi, dim: int, key: str) -> None:
    """lo and hi of ``dim`` coordinates with lo < hi on every axis."""
    a, b = _coords(lo, dim, f"{key}.lo"), _coords(hi, dim, f"{key}.hi")
    for k in range(dim):
        if not a[k] < b[k]:
            raise ValueError(f"{key}.hi: given {_given(hi)}; each coordinate must exceed lo = {_given(lo)} "
                             f"({AXES[dim][k]}: {b[k]:g} <= {a[k]:g})")


def polygon_problem(points: np.ndarray) -> str | None:
    """Why ``points`` (n, 2) is not a simple polygon of non-zero area (None when it is)."""
    n = len(points)
    a = points
    b = np.roll(points, -1, axis=0)
    if np.any(np.all(a == b, axis=1)):
        k = int(np.nonzero(np.all(a == b, axis=1))[0][0])
        return f"vertices {k} and {(k + 1) % n} coincide"

    def orient(p, q, r):
        return np.sign((q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0]))

    def on_segment(p, q, r):  # r on the segment p-q, given collinear
        return ((np.minimum(p[..., 0], q[..., 0]) <= r[..., 0]) & (r[..., 0] <= np.maximum(p[..., 0], q[..., 0]))
                & (np.minimum(p[..., 1], q[..., 1]) <= r[..., 1]) & (r[..., 1] <= np.maximum(p[..., 1], q[..., 1])))

    i, j = np.triu_indices(n, 1)
    adjacent = (j == i + 1) | ((i == 0) & (j == n - 1))
    p1, q1, p2, q2 = a[i], b[i], a[j], b[j]
    o1, o2, o3, o4 = orient(p1, q1, p2), orient(p1, q1, q2), orient(p2, q2, p1), orient(p2, q2, q1)
    proper = (o1 * o2 < 0) & (o3 * o4 < 0)
    touch = (((o1 == 0) & on_segment(p1, q1, p2)) | ((o2 == 0) & on_segment(p1, q1, q2))
             | ((o3 == 0) & on_segment(p2, q2, p1)) | ((o4 == 0) & on_segment(p2, q2, q1)))
    # adjacent edges share a vertex; they cross only by folding back onto each other (collinear overlap)
    shared = np.where((j == i + 1)[:, None], q1, p1)  # the common vertex
    far1 = np.where((j == i + 1)[:, None], p1, q1)
    far2 = np.where((j == i + 1)[:, None], q2, p2)
    fold = (orient(shared, far1, far2) == 0) & (np.sum((far1 - shared) * (far2 - shared), axis=1) > 0)
    bad = np.where(adjacent, fold if n > 3 else False, proper | touch)
    if np.any(bad):
        k = int(np.nonzero(bad)[0][0])
        return f"edges {i[k]}-{(i[k] + 1) % n} and {j[k]}-{(j[k] + 1) % n} intersect (a polygon must not cross itself)"
    if np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]) == 0.0:
        return "its area is zero"
    return None


def check_shape(spec: ShapeSpec, dim: int, key: str) -> None:
    """Raise ValueError ``"<key>.<field>: given ...; ..."`` when ``spec`` does not fit ``scene.dim``
    or is geometrically invalid (recursively through the CSG lists)."""
    name, v = spec.key, spec.value
    at = f"{key}.{name}"
    if name == "box":
        check_box(v.lo, v.hi, dim, at)
    elif name == "polygon":
        if dim != 2:
            raise ValueError(f"{at}: a polygon is a 2D shape; with scene.dim = 3 use a mesh (STL/OBJ) or a box")
        if len(v.points) < 3:
            raise ValueError(f"{at}.points: given {len(v.points)} points; a polygon needs at least 3")
        for i, p in enumerate(v.points):
            _coords(p, 2, f"{at}.points.{i}")
        problem = polygon_problem(np.asarray(v.points, float))
        if problem:
            raise ValueError(f"{at}.points: not a simple polygon: {problem}")
    elif name == "cylinder":
        _coords(v.center, dim, f"{at}.center")
        if dim == 2:
            for extra in ("axis", "length"):
                if getattr(v, extra) is not None:
                    raise ValueError(f"{at}.{extra}: given {_given(getattr(v, extra))}; allowed only with scene.dim = 3 "
                                     "(in 2D a cylinder is a disc: center and radius)")
        else:
            for need in ("axis", "length"):
                if getattr(v, need) is None:
                    raise ValueError(f"{at}.{need}: required with scene.dim = 3 (axis: x, y or z; length [m])")
    elif name == "half_space":
        _coords(v.point, dim, f"{at}.point")
        n = _coords(v.normal, dim, f"{at}.normal")
        if not np.any(n != 0.0):
            raise ValueError(f"{at}.normal: given {_given(v.normal)}; must not be zero")
    elif name == "mesh":
        if dim != 3:
            raise ValueError(f"{at}: a mesh (STL/OBJ) is a 3D shape; with scene.dim = 2 use a polygon")
        _coords(v.translate, 3, f"{at}.translate")
    else:  # CSG
        least = 2 if name == "difference" else 1
        if len(v) < least:
            what = "a shape and at least one shape to subtract" if name == "difference" else "at least one shape"
            raise ValueError(f"{at}: given {len(v)} shapes; {name} needs {what}")
        for i, child in enumerate(v):
            check_shape(child, dim, f"{at}.{i}")


class DomainSpec(_Spec):
    lo: list[float] = Field(..., description="lower corner of the inner box [m]; the lattice is anchored here: "
                                             "cell centres lo + (i + 1/2) scene.spacing")
    hi: list[float] = Field(..., description="upper corner of the inner box [m]")


class TankSpec(_Spec):
    walls: Optional[list[str]] = Field(
        None, description="faces of the domain with wall + ghost layers outside: x_min, x_max, (y_min, y_max,) z_min, "
                          "z_max; default every face but z_max; [] = no tank")


def wall_names(dim: int) -> list[str]:
    """The face names allowed in ``scene.tank.walls`` for ``dim``."""
    return [f"{a}_{s}" for a in AXES[dim] for s in ("min", "max")]


def check_walls(walls, dim: int) -> list[str]:
    """The tank's walled faces (the default when ``walls`` is None); ValueError on a bad name."""
    allowed = wall_names(dim)
    if walls is None:
        return allowed[:-1]
    for i, w in enumerate(walls):
        if w not in allowed:
            raise ValueError(f"scene.tank.walls.{i}: given {_given(w)}; allowed with scene.dim = {dim}: {', '.join(allowed)}")
        if w in walls[:i]:
            raise ValueError(f"scene.tank.walls.{i}: given {_given(w)} twice; name each face once")
    return list(walls)
