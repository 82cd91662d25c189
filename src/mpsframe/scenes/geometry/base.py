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
