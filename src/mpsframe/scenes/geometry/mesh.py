"""Closed triangle surfaces from STL or OBJ files (the geometry scene's ``mesh`` shape).

The file is read with meshio (the optional extra ``mpsframe[geometry]``), its
coordinates scaled and shifted (x' = scale x + translate), and checked to be
watertight: every edge shared by exactly two triangles, which run it in opposite
directions (a consistent orientation).

Containment is a ray-parity test, robust on the lattice where rays graze edges and
vertices: rays along +x, +y and +z, each crossing counted once by a consistent
symbolic perturbation of the ray (simulation of simplicity: the ray is moved by
(eps, eps^2) in its plane, so that a ray through a shared edge or vertex enters
exactly one of the triangles around it), and the majority of the three parities.
Points on one lattice line share a ray, so the cost is set by the number of lines.

The signed distance is the exact point-triangle distance (the projection onto the
plane when it falls inside the triangle, else the nearest edge), signed by the
containment; candidate triangles come from a k-d tree of triangle centroids (large
triangles split for that search only), so that points far from the surface cost
one tree query.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from mpsframe.scenes.geometry.base import Shape

#: candidate (ray, triangle) or (point, triangle) pairs per block
PAIR_BLOCK = 1 << 21


def read_triangles(path, key: str):
    """(vertices (V, 3), faces (F, 3)) of an STL or OBJ file; quads are split in two.

    Raises ValueError naming ``key`` (``<shape key>.path``) when meshio is missing or the
    file is missing, unreadable or holds no triangles.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{key}: given {json.dumps(str(path))}; no such file")
    if p.suffix.lower() not in (".stl", ".obj"):
        raise ValueError(f"{key}: given {json.dumps(str(path))}; expected an .stl or .obj file")
    try:
        import meshio
    except ImportError:
        raise ValueError(f"{key}: reading {p.name} needs the package meshio: pip install 'mpsframe[geometry]'") from None
    try:
        with np.errstate(all="ignore"):  # meshio's binary-or-ASCII guess overflows a uint32 on ASCII files
            m = meshio.read(str(p))
    except Exception as exc:  # meshio raises many kinds on a broken file
        what = " ".join(str(exc).split()) or type(exc).__name__
        raise ValueError(f"{key}: given {json.dumps(str(path))}; cannot be read as {p.suffix[1:].upper()}: {what[:200]}") from None
    faces = []
    for block in m.cells:
        if block.type == "triangle":
            faces.append(np.asarray(block.data, np.int64))
        elif block.type == "quad":
            q = np.asarray(block.data, np.int64)
            faces += [q[:, [0, 1, 2]], q[:, [0, 2, 3]]]
    if not faces:
        raise ValueError(f"{key}: given {json.dumps(str(path))}; the file holds no triangles")
    points = np.asarray(m.points, float)[:, :3]
    faces = np.concatenate(faces)
    # merge exactly coincident vertices (STL stores each triangle's own corners)
    points, inverse = np.unique(points, axis=0, return_inverse=True)
    return points, inverse.reshape(-1)[faces]


def watertight_problem(faces: np.ndarray) -> str | None:
    """Why the triangle set is not a closed, consistently oriented surface (None when it is)."""
    if np.any((faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])):
        return "it has degenerate triangles (a repeated vertex)"
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    undirected = np.sort(directed, axis=1)
    _, count = np.unique(undirected, axis=0, return_counts=True)
    if np.any(count == 1):
        return f"it is not watertight: {int(np.sum(count == 1))} edges belong to one triangle only (holes)"
    if np.any(count > 2):
        return f"it is not watertight: {int(np.sum(count > 2))} edges belong to more than two triangles"
    if len(np.unique(directed, axis=0)) != len(directed):
        return "its orientation is inconsistent: some edges run the same way in both their triangles (flipped faces)"
    return None


def _point_triangle_distance(p, a, b, c):
    """Exact distances from points p to triangles (a, b, c), all (m, 3), pairwise."""
    ab, ac, ap = b - a, c - a, p - a
    n = np.cross(ab, ac)
    nn = np.einsum("ij,ij->i", n, n)
    with np.errstate(divide="ignore", invalid="ignore"):
        wc = np.einsum("ij,ij->i", np.cross(ab, ap), n) / nn
        wb = np.einsum("ij,ij->i", np.cross(ap, ac), n) / nn
        plane = np.abs(np.einsum("ij,ij->i", ap, n)) / np.sqrt(nn)
    inside = (nn > 0) & (wb >= 0) & (wc >= 0) & (wb + wc <= 1)

    def segment(q, s0, s1):
        d = s1 - s0
        dd = np.einsum("ij,ij->i", d, d)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(dd > 0, np.einsum("ij,ij->i", q - s0, d) / dd, 0.0)
        t = np.clip(t, 0.0, 1.0)
        return np.linalg.norm(q - s0 - t[:, None] * d, axis=1)

    edges = np.minimum(np.minimum(segment(p, a, b), segment(p, b, c)), segment(p, c, a))
    return np.where(inside, plane, edges)


def _split(tri: np.ndarray, radius: float, max_triangles: int) -> np.ndarray:
    """Triangles (m, 3, 3) split into four at their edge midpoints until each lies within
    ``radius`` of its centroid (or the count would pass ``max_triangles``)."""
    while True:
        r = np.linalg.norm(tri - tri.mean(axis=1, keepdims=True), axis=2).max(axis=1)
        big = r > radius
        if not np.any(big) or len(tri) + 3 * int(big.sum()) > max_triangles:
            return tri
        t = tri[big]
        m01, m12, m20 = 0.5 * (t[:, 0] + t[:, 1]), 0.5 * (t[:, 1] + t[:, 2]), 0.5 * (t[:, 2] + t[:, 0])
        new = np.concatenate([np.stack(x, axis=1) for x in ((t[:, 0], m01, m20), (m01, t[:, 1], m12),
                                                             (m20, m12, t[:, 2]), (m01, m12, m20))])
        tri = np.concatenate([tri[~big], new])


class TriangleMesh(Shape):
    """A closed, consistently oriented triangle surface (3D).

    Parameters
    ----------
    vertices : (V, 3) array [m]
    faces : (F, 3) int array, indices into ``vertices``
    """

    label = "mesh"

    def __init__(self, vertices, faces):
        super().__init__(3)
        self.vertices = np.asarray(vertices, float)
        self.faces = np.asarray(faces, np.int64)
        self.triangles = self.vertices[self.faces]  # (F, 3, 3)
        self._search = None

    def own_bounds(self):
        return self.vertices.min(axis=0), self.vertices.max(axis=0)

    # ------------------------------------------------------------ containment
    def _parity_along(self, points: np.ndarray, axis: int) -> np.ndarray:
        """Parity of the crossings of the ray from each point along +axis (True: odd)."""
        uv_axes = [k for k in range(3) if k != axis]
        out = np.zeros(len(points), bool)
        lo, hi = self.own_bounds()
        near = np.all((points[:, uv_axes] >= lo[uv_axes]) & (points[:, uv_axes] <= hi[uv_axes]), axis=1)
        near &= points[:, axis] <= hi[axis]
        if not np.any(near):
            return out
        sel = np.nonzero(near)[0]
        rays, ray_of = np.unique(points[sel][:, uv_axes], axis=0, return_inverse=True)
        ray_of = ray_of.reshape(-1)
        ray_id, height = self._crossings(rays, axis, uv_axes)
        # crossings above each point: merge crossings and queries sorted by (ray, height),
        # a crossing at the query's own height counted below it
        n_c = len(ray_id)
        keys_ray = np.concatenate([ray_id, ray_of])
        keys_h = np.concatenate([height, points[sel, axis]])
        is_query = np.concatenate([np.zeros(n_c, np.int8), np.ones(len(sel), np.int8)])
        order = np.lexsort((is_query, keys_h, keys_ray))
        crossing = (is_query[order] == 0).astype(np.int64)
        upto = np.cumsum(crossing)
        per_ray = np.bincount(ray_id, minlength=len(rays))
        first = np.concatenate([[0], np.cumsum(per_ray)[:-1]])
        q = order[is_query[order] == 1] - n_c
        below = upto[is_query[order] == 1] - first[ray_of[q]]
        above = per_ray[ray_of[q]] - below
        out[sel[q]] = above % 2 == 1
        return out

    def _crossings(self, rays: np.ndarray, axis: int, uv_axes):
        """(ray index, height) of every crossing of the rays (R, 2) in the (u, v) plane with the surface."""
        F = self.faces
        V2 = self.vertices[:, uv_axes]
        tri_uv = V2[F]  # (F, 3, 2)
        tri_h = self.vertices[F][:, :, axis]
        area2 = ((tri_uv[:, 1, 0] - tri_uv[:, 0, 0]) * (tri_uv[:, 2, 1] - tri_uv[:, 0, 1])
                 - (tri_uv[:, 1, 1] - tri_uv[:, 0, 1]) * (tri_uv[:, 2, 0] - tri_uv[:, 0, 0]))
        live = np.nonzero(area2 != 0.0)[0]  # triangles seen edge-on are never crossed (perturbed ray)
        if not len(live) or not len(rays):
            return np.zeros(0, np.int64), np.zeros(0)
        # 2D bins over the projected bounding box: each triangle listed in the bins its box overlaps
        lo = V2.min(axis=0)
        span = np.maximum(V2.max(axis=0) - lo, 1e-300)
        nb = int(np.clip(np.sqrt(len(live)), 1, 256))
        size = span / nb

        def cell(x):
            return np.clip(np.floor((x - lo) / size).astype(np.int64), 0, nb - 1)

        tlo, thi = cell(tri_uv[live].min(axis=1)), cell(tri_uv[live].max(axis=1))
        cu, cv = thi[:, 0] - tlo[:, 0] + 1, thi[:, 1] - tlo[:, 1] + 1
        n_bins_t = cu * cv
        t_rep = np.repeat(np.arange(len(live)), n_bins_t)
        k = np.arange(len(t_rep)) - np.repeat(np.cumsum(n_bins_t) - n_bins_t, n_bins_t)
        bu = tlo[t_rep, 0] + k % cu[t_rep]
        bv = tlo[t_rep, 1] + k // cu[t_rep]
        b = bu * nb + bv
        order = np.argsort(b, kind="stable")
        bin_tri = live[t_rep[order]]
        bin_count = np.bincount(b, minlength=nb * nb)
        bin_start = np.concatenate([[0], np.cumsum(bin_count)[:-1]])
        inside_box = np.all((rays >= lo) & (rays <= lo + span), axis=1)
        rsel = np.nonzero(inside_box)[0]
        rc = cell(rays[rsel])
        rb = rc[:, 0] * nb + rc[:, 1]
        counts = bin_count[rb]
        ids, heights = [], []
        # pairs in blocks of rays
        csum = np.cumsum(counts)
        start = 0
        while start < len(rsel):
            stop = int(np.searchsorted(csum, (csum[start - 1] if start else 0) + PAIR_BLOCK, side="right"))
            stop = max(stop, start + 1)
            cnt = counts[start:stop]
            r_rep = np.repeat(np.arange(start, stop), cnt)
            off = np.arange(len(r_rep)) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            t = bin_tri[np.repeat(bin_start[rb[start:stop]], cnt) + off]
            hit, h = self._ray_hits(rays[rsel[r_rep]], F[t], V2, tri_h[t])
            ids.append(rsel[r_rep[hit]])
            heights.append(h[hit])
            start = stop
        return np.concatenate(ids), np.concatenate(heights)

    @staticmethod
    def _ray_hits(q, faces, V2, h):
        """Whether the perturbed ray at q (m, 2) passes through each triangle (m, 3 vertex
        indices), and the height of the crossing (barycentric interpolation of h (m, 3)).

        Each edge's orientation function is evaluated with its endpoints in a fixed
        (lexicographic) order, so that two triangles sharing the edge see the same value;
        a zero value takes the sign of the perturbation (eps, eps^2) of q.
        """
        s = []
        e_vals = []
        for i, j in ((1, 2), (2, 0), (0, 1)):  # edge opposite vertex 0, 1, 2
            vi, vj = faces[:, i], faces[:, j]
            a, b = V2[vi], V2[vj]
            swap = (a[:, 0] > b[:, 0]) | ((a[:, 0] == b[:, 0]) & (a[:, 1] > b[:, 1]))
            a2, b2 = np.where(swap[:, None], b, a), np.where(swap[:, None], a, b)
            du, dv = b2[:, 0] - a2[:, 0], b2[:, 1] - a2[:, 1]
            e = du * (q[:, 1] - a2[:, 1]) - dv * (q[:, 0] - a2[:, 0])
            sign = np.sign(e)
            zero = sign == 0
            sign[zero] = np.where(dv[zero] != 0, -np.sign(dv[zero]), np.sign(du[zero]))
            flip = np.where(swap, -1.0, 1.0)
            s.append(sign * flip)
            e_vals.append(e * flip)
        hit = (s[0] == s[1]) & (s[1] == s[2])
        w = np.stack(e_vals, axis=1)
        total = w.sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            height = np.where(total != 0, np.sum(w * h, axis=1) / total, h.mean(axis=1))
        return hit, height

    def contains(self, points) -> np.ndarray:
        """Majority of the ray parities along +x, +y and +z."""
        p = np.asarray(points, float).reshape(-1, 3)
        votes = sum(self._parity_along(p, k).astype(np.int8) for k in range(3))
        return votes >= 2

    # ------------------------------------------------------------ distance
    def _search_tree(self):
        """(k-d tree of centroids, triangles (m, 3, 3), their radii about the centroid), large
        triangles split to about twice the median radius."""
        if self._search is None:
            from scipy.spatial import cKDTree

            r = np.linalg.norm(self.triangles - self.triangles.mean(axis=1, keepdims=True), axis=2).max(axis=1)
            sub = _split(self.triangles, 2.0 * float(np.median(r)), max(8 * len(self.triangles), 200000))
            centroid = sub.mean(axis=1)
            radius = np.linalg.norm(sub - centroid[:, None], axis=2).max(axis=1)
            self._search = (cKDTree(centroid), sub, radius)
        return self._search

    def distance(self, points, cap=None) -> np.ndarray:
        """Unsigned distance to the surface (values beyond ``cap`` returned as ``cap``).

        A triangle of centroid c and radius R lies at least |p - c| - R from p. The
        triangle of the nearest centroid gives an upper bound u; the candidates are the
        triangles whose centroid lies within min(u, cap) + R_max, pruned by that bound,
        found for groups of points of similar search radius at once.
        """
        from scipy.spatial import cKDTree

        p = np.asarray(points, float).reshape(-1, 3)
        tree, sub, rad = self._search_tree()
        rmax = float(rad.max())
        cap = np.inf if cap is None else float(cap)
        out = np.full(len(p), cap)
        lo, hi = self.own_bounds()
        todo = np.nonzero(np.all((p > lo - cap) & (p < hi + cap), axis=1))[0]
        d_c, nearest = tree.query(p[todo], distance_upper_bound=cap + rmax)
        todo, n = todo[d_c - rmax < cap], nearest[d_c - rmax < cap]
        if not len(todo):
            return out
        best = np.minimum(_point_triangle_distance(p[todo], sub[n, 0], sub[n, 1], sub[n, 2]), cap)
        reach = best + rmax
        # groups of points whose search radius agrees within a factor 1.5
        group = np.floor(np.log(np.maximum(reach, 1e-300) / reach.min()) / np.log(1.5)).astype(np.int64)
        for g in np.unique(group):
            mine = np.nonzero(group == g)[0]
            pairs = cKDTree(p[todo[mine]]).sparse_distance_matrix(tree, float(reach[mine].max()), output_type="ndarray")
            i, t, dist = pairs["i"], pairs["j"], pairs["v"]
            keep = dist - rad[t] < best[mine[i]]
            i, t = i[keep], t[keep]
            for s in range(0, len(i), PAIR_BLOCK):
                ii, tt = i[s:s + PAIR_BLOCK], t[s:s + PAIR_BLOCK]
                d = _point_triangle_distance(p[todo[mine[ii]]], sub[tt, 0], sub[tt, 1], sub[tt, 2])
                np.minimum.at(best, mine[ii], d)
        out[todo] = best
        return out

    def signed_distance(self, points, cap=None) -> np.ndarray:
        """+-(exact distance to the surface), negative where :meth:`contains`."""
        p = np.asarray(points, float).reshape(-1, 3)
        inside = self.contains(p)
        return np.where(inside, -1.0, 1.0) * self.distance(p, cap)


def mesh_shape(spec, key: str) -> TriangleMesh:
    """The :class:`TriangleMesh` of a ``mesh`` shape spec (path, scale, translate); ValueError
    naming ``key`` when the file cannot be used."""
    vertices, faces = read_triangles(spec.path, f"{key}.path")
    problem = watertight_problem(faces)
    if problem:
        raise ValueError(f"{key}.path: given {json.dumps(spec.path)}; {problem}; a mesh must be a closed surface")
    vertices = vertices * spec.scale + np.asarray(spec.translate, float)
    return TriangleMesh(vertices, faces)
