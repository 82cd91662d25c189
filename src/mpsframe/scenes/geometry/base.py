"""The base of the geometry scene's shapes (see :mod:`mpsframe.scenes.geometry.shapes`)."""

from __future__ import annotations

import numpy as np


def _points(points, dim):
    p = np.asarray(points, float)
    return p.reshape(1, dim) if p.ndim == 1 else p


def _clip(phi, cap):
    return phi if cap is None else np.clip(phi, -cap, cap)


class Shape:
    """A region of space in ``dim`` dimensions (the last axis vertical).

    ``signed_distance(points, cap=None)`` gives phi [m] at an (n, dim) array of points,
    negative inside; with ``cap`` the values beyond +-cap come back as +-cap.
    ``outward_normal(points)`` is the unit outward normal grad(phi) / |grad(phi)|.
    ``contains(points)`` is phi < 0 unless a shape has a cheaper test of its own
    (a mesh: ray parity; CSG: its operands' tests), which agrees with phi < 0 off the
    surface. ``bounds(lo, hi)`` is a box holding the part of the shape inside [lo, hi].
    """

    #: what the report calls it (the config key)
    label = "shape"

    def __init__(self, dim: int):
        self.dim = dim

    def signed_distance(self, points, cap=None) -> np.ndarray:
        raise NotImplementedError

    def contains(self, points) -> np.ndarray:
        return self.signed_distance(points) < 0.0

    def outward_normal(self, points, step: float = 1e-6) -> np.ndarray:
        """Unit outward normals n = grad(phi) / |grad(phi)| at an (n, dim) array of points.

        The gradient of the signed distance by central differences of ``step`` [m]
        along each axis; it points out of the shape (into the fluid beside a solid),
        and at a wall particle inside a solid it points to the nearest face. Where the
        gradient vanishes (the medial axis of a box, say) the row is zero.
        """
        p = _points(points, self.dim)
        grad = np.empty_like(p)
        for k in range(self.dim):
            e = np.zeros(self.dim)
            e[k] = step
            grad[:, k] = (self.signed_distance(p + e) - self.signed_distance(p - e)) / (2.0 * step)
        norm = np.linalg.norm(grad, axis=1)
        return np.where(norm[:, None] > 1e-9, grad / np.where(norm > 1e-9, norm, 1.0)[:, None], 0.0)

    def own_bounds(self):
        """(lo, hi) of the whole shape (+-inf where unbounded)."""
        raise NotImplementedError

    def bounds(self, lo=None, hi=None):
        """(lo, hi) of a box holding the part of the shape inside the box [lo, hi] (None: unclipped)."""
        a, b = self.own_bounds()
        if lo is not None:
            a, b = np.maximum(a, lo), np.minimum(b, hi)
        return a, b

    def __repr__(self):
        return f"{type(self).__name__}(dim={self.dim})"
