"""Shapes of the geometry scene: primitives and CSG, each a region of space.

Every shape answers two questions about an (n, dim) array of points:

- ``contains(points)``: a bool array, True inside;
- ``signed_distance(points, cap=None)``: phi, negative inside. Exact Euclidean for
  the polygon, the disc and the cylinder, the half-space and the mesh; for the box the
  L-infinity form phi = max_k(|p_k - c_k| - h_k) (exact inside, where it is the
  Euclidean distance to the nearest face; the Chebyshev distance outside), the form
  in which the tank scenes count their wall layers. The CSG operations combine their
  operands' phi as union min_i phi_i, intersection max_i phi_i, difference
  max(phi_0, -phi_1, ..., -phi_n) (exact where one operand's surface is nearest).
  With ``cap`` the values beyond +-cap are returned as +-cap (exact within): the
  layout needs phi only within a few spacings of a surface, and a mesh is much
  cheaper to evaluate that way.

``bounds(lo, hi)`` is a box that holds the part of the shape inside the box [lo, hi]
(for the half-space exact; for CSG a box that holds it).
"""

from __future__ import annotations

import itertools

import numpy as np

from mpsframe.scenes.geometry.base import Shape, _clip, _points
from mpsframe.scenes.geometry.spec import AXES

#: points per block of the polygon's (points x edges) arrays
BLOCK = 1 << 20


class Box(Shape):
    """Axis-aligned box [lo, hi]: phi = max_k(|p_k - c_k| - h_k), c the centre, h the half sizes."""

    label = "box"

    def __init__(self, lo, hi):
        self.lo, self.hi = np.asarray(lo, float), np.asarray(hi, float)
        super().__init__(self.lo.size)
        self.center = 0.5 * (self.lo + self.hi)
        self.half = 0.5 * (self.hi - self.lo)

    def signed_distance(self, points, cap=None):
        p = _points(points, self.dim)
        return _clip(np.max(np.abs(p - self.center) - self.half, axis=1), cap)

    def own_bounds(self):
        return self.lo.copy(), self.hi.copy()


class Polygon(Shape):
    """Simple polygon in the (x, z) plane: phi = +-(distance to the nearest edge), the
    sign from the crossing number (even-odd rule) of a ray along +x."""

    label = "polygon"

    def __init__(self, points):
        super().__init__(2)
        self.points = np.asarray(points, float)
        self.a = self.points
        self.b = np.roll(self.points, -1, axis=0)

    def _block(self, p):
        a, b = self.a[None], self.b[None]
        q = p[:, None, :]
        ab = b - a
        t = np.clip(np.sum((q - a) * ab, axis=2) / np.sum(ab * ab, axis=2), 0.0, 1.0)
        d2 = np.sum((q - a - t[..., None] * ab) ** 2, axis=2).min(axis=1)
        ay, by, qy = a[..., 1], b[..., 1], q[..., 1]
        straddles = (ay > qy) != (by > qy)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = a[..., 0] + (qy - ay) * (b[..., 0] - a[..., 0]) / (by - ay)
        inside = np.sum(straddles & (q[..., 0] < x_cross), axis=1) % 2 == 1
        return np.where(inside, -1.0, 1.0) * np.sqrt(d2)

    def signed_distance(self, points, cap=None):
        p = _points(points, 2)
        step = max(1, BLOCK // len(self.a))
        out = np.concatenate([self._block(p[i:i + step]) for i in range(0, len(p), step)]) if len(p) else np.zeros(0)
        return _clip(out, cap)

    def own_bounds(self):
        return self.points.min(axis=0), self.points.max(axis=0)


class Disc(Shape):
    """Disc (a 2D cylinder): phi = |p - c| - r."""

    label = "cylinder"

    def __init__(self, center, radius):
        super().__init__(2)
        self.center, self.radius = np.asarray(center, float), float(radius)

    def signed_distance(self, points, cap=None):
        p = _points(points, 2)
        return _clip(np.linalg.norm(p - self.center, axis=1) - self.radius, cap)

    def own_bounds(self):
        return self.center - self.radius, self.center + self.radius


class Cylinder(Shape):
    """Finite cylinder along axis a (3D), centre c of its axis segment, radius r, length L.

    With rho the distance from the axis and t = |p_a - c_a|: dr = rho - r,
    dt = t - L/2; phi = |(max(dr, 0), max(dt, 0))| + min(max(dr, dt), 0) (exact:
    the distance to the mantle, to a cap or to a rim).
    """

    label = "cylinder"

    def __init__(self, center, radius, axis: str, length):
        super().__init__(3)
        self.center, self.radius, self.length = np.asarray(center, float), float(radius), float(length)
        self.axis = AXES[3].index(axis)
        self.others = [k for k in range(3) if k != self.axis]

    def signed_distance(self, points, cap=None):
        p = _points(points, 3) - self.center
        dr = np.linalg.norm(p[:, self.others], axis=1) - self.radius
        dt = np.abs(p[:, self.axis]) - 0.5 * self.length
        outside = np.hypot(np.maximum(dr, 0.0), np.maximum(dt, 0.0))
        return _clip(outside + np.minimum(np.maximum(dr, dt), 0.0), cap)

    def own_bounds(self):
        half = np.full(3, self.radius)
        half[self.axis] = 0.5 * self.length
        return self.center - half, self.center + half


class HalfSpace(Shape):
    """The points with (p - p0) . n < 0: phi = (p - p0) . n / |n| (n points out of the shape)."""

    label = "half_space"

    def __init__(self, point, normal):
        self.point = np.asarray(point, float)
        super().__init__(self.point.size)
        n = np.asarray(normal, float)
        self.normal = n / np.linalg.norm(n)

    def signed_distance(self, points, cap=None):
        p = _points(points, self.dim)
        return _clip((p - self.point) @ self.normal, cap)

    def own_bounds(self):
        lo, hi = np.full(self.dim, -np.inf), np.full(self.dim, np.inf)
        axis = np.nonzero(self.normal)[0]
        if axis.size == 1:  # a plane normal to an axis bounds that axis
            k = int(axis[0])
            (hi if self.normal[k] > 0 else lo)[k] = self.point[k]
        return lo, hi

    def bounds(self, lo=None, hi=None):
        """Exact: the box of the polytope box ∩ half-space, from its vertices (the box's
        corners inside and the crossings of the box's edges with the plane)."""
        if lo is None:
            return self.own_bounds()
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        corners = np.array(list(itertools.product(*zip(lo, hi))), float)
        phi = (corners - self.point) @ self.normal
        verts = [corners[phi <= 0.0]]
        for i, j in itertools.combinations(range(len(corners)), 2):
            if np.count_nonzero(corners[i] != corners[j]) == 1 and phi[i] * phi[j] < 0.0:
                s = phi[i] / (phi[i] - phi[j])
                verts.append((corners[i] + s * (corners[j] - corners[i]))[None])
        v = np.concatenate(verts)
        if not len(v):
            return hi.copy(), lo.copy()  # empty
        return v.min(axis=0), v.max(axis=0)


class Union(Shape):
    """Points inside any operand: phi = min_i phi_i."""

    label = "union"

    def __init__(self, parts):
        super().__init__(parts[0].dim)
        self.parts = list(parts)

    def signed_distance(self, points, cap=None):
        return np.min([s.signed_distance(points, cap) for s in self.parts], axis=0)

    def contains(self, points):
        return np.any([s.contains(points) for s in self.parts], axis=0)

    def bounds(self, lo=None, hi=None):
        b = [s.bounds(lo, hi) for s in self.parts]
        return np.min([x[0] for x in b], axis=0), np.max([x[1] for x in b], axis=0)

    def own_bounds(self):
        return self.bounds()


class Intersection(Union):
    """Points inside every operand: phi = max_i phi_i."""

    label = "intersection"

    def signed_distance(self, points, cap=None):
        return np.max([s.signed_distance(points, cap) for s in self.parts], axis=0)

    def contains(self, points):
        return np.all([s.contains(points) for s in self.parts], axis=0)

    def bounds(self, lo=None, hi=None):
        b = [s.bounds(lo, hi) for s in self.parts]
        return np.max([x[0] for x in b], axis=0), np.min([x[1] for x in b], axis=0)


class Difference(Union):
    """Points inside the first operand and none of the others: phi = max(phi_0, -phi_1, ..., -phi_n)."""

    label = "difference"

    def signed_distance(self, points, cap=None):
        phi = self.parts[0].signed_distance(points, cap)
        for s in self.parts[1:]:
            phi = np.maximum(phi, -s.signed_distance(points, cap))
        return phi

    def contains(self, points):
        inside = self.parts[0].contains(points)
        for s in self.parts[1:]:
            inside &= ~s.contains(points)
        return inside

    def bounds(self, lo=None, hi=None):
        return self.parts[0].bounds(lo, hi)


class TankSlab(Shape):
    """The tank: the wall slab outside the chosen faces of the domain box.

    A point belongs to it when it lies beyond at least one walled face and beyond no
    open face; there phi = -max_f o_f, with o_f the distance beyond walled face f
    (lo_k - p_k for a face ``*_min``, p_k - hi_k for ``*_max``): the Chebyshev
    distance from the domain, so that the wall layers count as in
    :func:`mpsframe.scenes.layout.tank_walls`. An open face is a cut, not a surface:
    the side walls end there without a wall layer of their own. Elsewhere phi > 0
    (inside the domain: the distance to the nearest walled face). The slab is
    unbounded outward; the lattice ends it at wall_layers spacings.
    """

    label = "tank"

    def __init__(self, lo, hi, walls):
        self.lo, self.hi = np.asarray(lo, float), np.asarray(hi, float)
        super().__init__(self.lo.size)
        names = AXES[self.dim]
        self.faces = [(k, side) for k in range(self.dim) for side in ("min", "max")]
        self.walled = [(k, s) for k, s in self.faces if f"{names[k]}_{s}" in walls]
        self.open = [(k, s) for k, s in self.faces if (k, s) not in self.walled]

    def _beyond(self, p, face):
        k, side = face
        return self.lo[k] - p[:, k] if side == "min" else p[:, k] - self.hi[k]

    def signed_distance(self, points, cap=None):
        p = _points(points, self.dim)
        if not self.walled:
            return _clip(np.full(len(p), np.inf), cap)
        beyond = np.max([self._beyond(p, f) for f in self.walled], axis=0)
        phi = -beyond
        if self.open:
            cut = np.max([self._beyond(p, f) for f in self.open], axis=0)
            past = cut > 0.0
            phi[past] = np.maximum(np.abs(phi[past]), cut[past])
        return _clip(phi, cap)

    def own_bounds(self):
        lo, hi = self.lo.copy(), self.hi.copy()
        for k, side in self.walled:
            (lo if side == "min" else hi)[k] = -np.inf if side == "min" else np.inf
        return lo, hi


def make_shape(spec, dim: int, key: str, read_mesh=None) -> Shape:
    """The :class:`Shape` of a checked :class:`~mpsframe.scenes.geometry.spec.ShapeSpec`.

    ``read_mesh(mesh_spec, key)`` builds a mesh shape (:func:`mpsframe.scenes.geometry.mesh.mesh_shape`).
    """
    name, v = spec.key, spec.value
    at = f"{key}.{name}"
    if name == "box":
        return Box(v.lo, v.hi)
    if name == "polygon":
        return Polygon(v.points)
    if name == "cylinder":
        return Disc(v.center, v.radius) if dim == 2 else Cylinder(v.center, v.radius, v.axis, v.length)
    if name == "half_space":
        return HalfSpace(v.point, v.normal)
    if name == "mesh":
        if read_mesh is None:
            from mpsframe.scenes.geometry.mesh import mesh_shape as read_mesh
        return read_mesh(v, at)
    parts = [make_shape(s, dim, f"{at}.{i}", read_mesh) for i, s in enumerate(v)]
    return {"union": Union, "intersection": Intersection, "difference": Difference}[name](parts)
