"""The ``geometry`` scene: shapes (contains, signed distance) against hand values, the
particles each shape builds, equality with the shipped tank scenes and of an STL box
with the box primitive, the hydrostatic preparation, the published solids, and every
bad input as exit 2 with one line naming the key."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml

from mpsframe.cli import main
from mpsframe.config import validate_config
from mpsframe.scenes.geometry.build import Region, build_particles
from mpsframe.scenes.geometry.mesh import TriangleMesh, read_triangles, watertight_problem
from mpsframe.scenes.geometry.shapes import (Box, Cylinder, Difference, Disc, HalfSpace, Intersection, Polygon,
                                             TankSlab, Union)
from mpsframe.state import FLUID, GHOST, WALL
from tests.conftest import assert_one_line_exit_2

A = 0.05715  # Martin & Moyce column width [m]
SPHERIC_BOX = ([0.6635, 0.295, 0.0], [0.8245, 0.698, 0.161])


# ---------------------------------------------------------------------------- helpers
def write_box_stl(path, lo, hi, drop=0, flip=None):
    """A box as 12 outward triangles in ASCII STL (``drop`` leaves out that many, ``flip``
    reverses one triangle)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    c = [np.where([(i >> k) & 1 for k in range(3)], hi, lo) for i in range(8)]
    quads = [(0, 4, 6, 2), (1, 3, 7, 5), (0, 1, 5, 4), (2, 6, 7, 3), (0, 2, 3, 1), (4, 5, 7, 6)]
    tris = [t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))][drop:]
    if flip is not None:
        tris[flip] = tris[flip][::-1]
    lines = ["solid box"]
    for t in tris:
        lines += ["facet normal 0 0 0", " outer loop"]
        lines += [f"  vertex {float(c[i][0])!r} {float(c[i][1])!r} {float(c[i][2])!r}" for i in t]
        lines += [" endloop", "endfacet"]
    path.write_text("\n".join(lines + ["endsolid box"]) + "\n")
    return path


def box_mesh(tmp_path, lo, hi):
    v, f = read_triangles(write_box_stl(tmp_path / "box.stl", lo, hi), "k")
    return TriangleMesh(v, f)


def euclid_box(p, lo, hi):
    c, h = (np.add(lo, hi)) / 2, (np.subtract(hi, lo)) / 2
    q = np.abs(p - c) - h
    return np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)


def raw_geometry(scene, **sections):
    return {"scene": {"name": "geometry", **scene}, "output": {"path": None, "progress": False}, **sections}


def simulation(raw):
    from mpsframe.simulation import Simulation

    return Simulation(validate_config(raw))


def canonical(state):
    """(positions, kinds, pressures, ghost parents) sorted by position; parents as sorted indices."""
    pos = state.position
    order = np.lexsort(pos.T[::-1])
    inverse = np.empty_like(order)
    inverse[order] = np.arange(len(order))
    parent = state.ghost_parent[order]
    return pos[order], state.kind[order], state.pressure[order], np.where(parent >= 0, inverse[np.maximum(parent, 0)], -1)


def assert_same_particles(a, b):
    pa, ka, pra, par_a = canonical(a)
    pb, kb, prb, par_b = canonical(b)
    assert pa.shape == pb.shape
    assert np.abs(pa - pb).max() <= 1e-12
    assert np.array_equal(ka, kb)
    assert np.abs(pra - prb).max() <= 1e-9 * max(1.0, np.abs(pra).max())
    assert np.array_equal(par_a, par_b)


one_line_exit_2 = assert_one_line_exit_2


# ---------------------------------------------------------------------------- shapes
def test_box_signed_distance_is_the_l_infinity_form():
    b = Box([0, 0], [2, 1])
    p = np.array([[1, 0.5], [0.2, 0.5], [1.9, 0.3], [3, 0.5], [3, 2], [-1, -1]], float)
    assert b.signed_distance(p) == pytest.approx([-0.5, -0.2, -0.1, 1.0, 1.0, 1.0])
    assert b.contains(p).tolist() == [True, True, True, False, False, False]
    assert b.signed_distance(p, cap=0.15) == pytest.approx([-0.15, -0.15, -0.1, 0.15, 0.15, 0.15])


@pytest.mark.parametrize("reverse", [False, True])
def test_polygon_exact_distance_either_orientation(reverse):
    pts = [[0, 0], [2, 0], [0, 2]]
    poly = Polygon(pts[::-1] if reverse else pts)
    p = np.array([[0.5, 0.5], [2, 2], [-1, -1], [1, -1], [0.1, 1.0]], float)
    assert poly.signed_distance(p) == pytest.approx([-0.5, math.sqrt(2), math.sqrt(2), 1.0, -0.1])
    # a non-convex L: the notch is outside
    ell = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]])
    q = np.array([[2, 2], [0.5, 2], [2, 0.5], [1.5, 1.5]], float)
    assert ell.contains(q).tolist() == [False, True, True, False]
    assert ell.signed_distance(q) == pytest.approx([1.0, -0.5, -0.5, 0.5])


def test_disc_and_cylinder():
    d = Disc([1, 1], 0.5)
    assert d.signed_distance([[1, 1], [2, 1], [1, 1.25]]) == pytest.approx([-0.5, 0.5, -0.25])
    c = Cylinder([0, 0, 0], 1.0, "y", 2.0)
    p = np.array([[0, 0, 0], [0, 0.5, 0], [2, 0, 0], [0, 3, 0], [2, 3, 0], [0.5, 0.9, 0], [0, 0, 0.5]], float)
    assert c.signed_distance(p) == pytest.approx([-1, -0.5, 1, 2, math.sqrt(5), -0.1, -0.5])
    assert c.contains(p).tolist() == [True, True, False, False, False, True, True]
    lo, hi = c.bounds()
    assert lo.tolist() == [-1, -1, -1] and hi.tolist() == [1, 1, 1]


def test_outward_normals_against_hand_values(tmp_path):
    np.testing.assert_allclose(Disc([10, 10], 6.0).outward_normal([[16.0, 10.0], [10.0, 5.0]]), [[1, 0], [0, -1]], atol=1e-6)
    np.testing.assert_allclose(HalfSpace([0, 0, 0], [0, 0, 2.0]).outward_normal([[1.0, 2.0, -0.5]]), [[0, 0, 1]], atol=1e-6)
    box = Box([0, 0, 0], [2, 4, 6])
    np.testing.assert_allclose(box.outward_normal([[1.0, 2.0, 5.9], [0.1, 2.0, 3.0]]), [[0, 0, 1], [-1, 0, 0]], atol=1e-6)
    np.testing.assert_allclose(box_mesh(tmp_path, [0, 0, 0], [2, 4, 6]).outward_normal([[1.0, 3.9, 3.0]]), [[0, 1, 0]], atol=1e-5)
    square = Polygon([[0, 0], [4, 0], [4, 4], [0, 4]])
    np.testing.assert_allclose(square.outward_normal([[2.0, 0.2], [3.8, 2.0]]), [[0, -1], [1, 0]], atol=1e-6)


def test_half_space_and_its_clipped_bounds():
    h = HalfSpace([0, 1], [0, 2])  # z < 1
    assert h.signed_distance([[5, 0], [0, 3], [-7, 1]]) == pytest.approx([-1, 2, 0])
    lo, hi = h.bounds([-1, -1], [4, 4])
    assert lo.tolist() == [-1, -1] and hi.tolist() == [4, 1]
    tilted = HalfSpace([0, 0, 0], [1, 1, 0])  # x + y < 0
    assert tilted.signed_distance([[1, 1, 5], [-1, 0, 0]]) == pytest.approx([math.sqrt(2), -1 / math.sqrt(2)])
    lo, hi = tilted.bounds([-1, -1, -1], [1, 1, 1])
    assert lo.tolist() == [-1, -1, -1] and hi.tolist() == [1, 1, 1]
    lo, hi = tilted.bounds([0, 0, 0], [1, 1, 1])  # only the corner on the plane
    assert lo.tolist() == [0, 0, 0] and hi.tolist() == [0, 0, 1]


def test_csg_combines_by_min_and_max():
    a, b = Disc([0, 0], 1.0), Disc([1.5, 0], 1.0)
    p = np.array([[0, 0], [0.75, 0], [1.5, 0], [3, 0], [-0.5, 0]], float)
    u, i, d = Union([a, b]), Intersection([a, b]), Difference([a, b])
    assert u.signed_distance(p) == pytest.approx([-1, -0.25, -1, 0.5, -0.5])
    assert i.signed_distance(p) == pytest.approx([0.5, -0.25, 0.5, 2.0, 1.0])
    assert d.signed_distance(p) == pytest.approx([-0.5, 0.25, 1.0, 2.0, -0.5])
    assert u.contains(p).tolist() == [True, True, True, False, True]
    assert i.contains(p).tolist() == [False, True, False, False, False]
    assert d.contains(p).tolist() == [True, False, False, False, True]
    assert [x.tolist() for x in u.bounds()] == [[-1, -1], [2.5, 1]]
    assert [x.tolist() for x in i.bounds()] == [[0.5, -1], [1, 1]]


def test_tank_slab_counts_beyond_the_walled_faces_only():
    t = TankSlab([0, 0], [4, 2], ["x_min", "x_max", "z_min"])
    p = np.array([[-0.5, 1], [2, -1.5], [-1, -0.5], [2, 1], [-0.5, 2.5], [4.2, 1.9]], float)
    phi = t.signed_distance(p)
    assert phi[:3] == pytest.approx([-0.5, -1.5, -1.0])  # Chebyshev beyond the domain
    assert phi[3] == pytest.approx(1.0)  # inside the domain: distance to the nearest wall
    assert phi[4] > 0  # above the open top: not the tank
    assert phi[5] == pytest.approx(-0.2)  # the open face is a cut, not a surface
    assert t.contains(p).tolist() == [True, True, True, False, False, True]


def test_mesh_box_distance_and_containment_are_exact(tmp_path):
    lo, hi = SPHERIC_BOX
    m = box_mesh(tmp_path, lo, hi)
    p = np.random.default_rng(1).uniform([0.5, 0.2, -0.1], [1.0, 0.8, 0.3], (3000, 3))
    assert np.array_equal(m.contains(p), Box(lo, hi).contains(p))
    assert np.abs(m.signed_distance(p) - euclid_box(p, lo, hi)).max() < 1e-12
    assert np.abs(m.signed_distance(p, cap=0.05) - np.clip(euclid_box(p, lo, hi), -0.05, 0.05)).max() < 1e-12


def test_mesh_tetrahedron_hand_values():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    assert watertight_problem(f) is None
    m = TriangleMesh(v, f)
    p = np.array([[0.1, 0.1, 0.1], [1, 1, 1], [-1, -1, -1], [0.5, 0.5, -1], [0.2, 0.2, 0.5]], float)
    assert m.signed_distance(p) == pytest.approx([-0.1, 2 / math.sqrt(3), math.sqrt(3), 1.0, -0.1 / math.sqrt(3)])


def test_mesh_rays_through_edges_and_vertices_count_once(tmp_path):
    """Lattice lines through the mesh's vertices and along its faces' diagonals."""
    lo, hi = np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0])
    m = box_mesh(tmp_path, lo, hi)
    ax = np.linspace(-0.5, 1.5, 17)  # hits 0 and 1 exactly, and the diagonals x = y of each face
    g = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), -1).reshape(-1, 3)
    on_surface = np.any(np.isin(g, [0.0, 1.0]), axis=1) & np.all((g >= 0) & (g <= 1), axis=1)
    truth = np.all((g > lo) & (g < hi), axis=1)
    assert np.array_equal(m.contains(g)[~on_surface], truth[~on_surface])


def test_obj_with_quads_reads_as_the_box(tmp_path):
    corners = [(x, y, z) for z in (0, 1) for y in (0, 2) for x in (0, 3)]  # x fastest: index = x + 2 y + 4 z
    quads = [(1, 3, 4, 2), (5, 6, 8, 7), (1, 5, 7, 3), (2, 4, 8, 6), (1, 2, 6, 5), (3, 7, 8, 4)]  # 1-based, outward
    obj = tmp_path / "box.obj"
    obj.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in corners) + "".join("f " + " ".join(map(str, q)) + "\n" for q in quads))
    v, f = read_triangles(obj, "k")
    assert len(f) == 12 and watertight_problem(f) is None
    p = np.random.default_rng(2).uniform(-0.5, 3.5, (2000, 3))
    assert np.array_equal(TriangleMesh(v, f).contains(p), Box([0, 0, 0], [3, 2, 1]).contains(p))


@pytest.mark.parametrize("drop, flip, words", [(1, None, "not watertight"), (0, 3, "orientation is inconsistent")])
def test_watertightness(tmp_path, drop, flip, words):
    v, f = read_triangles(write_box_stl(tmp_path / "b.stl", [0, 0, 0], [1, 1, 1], drop, flip), "k")
    assert words in watertight_problem(f)


# ---------------------------------------------------------------------------- particles of each shape
def lattice_points(lo, hi):
    axes = [np.arange(a, b) + 0.5 for a, b in zip(lo, hi)]
    return np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)


def build(solid, dim, domain=20, layers=3, fluid=None, walls=()):
    fluid = fluid or Box([0.0] * dim, [domain] * dim)
    return build_particles([0.0] * dim, [domain] * dim, 1.0, layers, [Region("scene.fluid.0", fluid, "fluid.0")],
                           [Region("scene.solids.s", solid, "s")], set(walls), 3.1)


def check_build(geo, solid, dim, n_boundary, n_wall, n_fluid, layers=3, convex=True):
    nf = geo.n_fluid
    assert nf == n_fluid
    assert len(geo.kind) - nf == n_boundary and np.sum(geo.kind == WALL) == n_wall
    assert not np.any(solid.contains(geo.position[:nf]))  # no fluid inside the solid
    depth = -solid.signed_distance(geo.position[nf:])
    assert np.all(depth > 0) and np.all(depth < layers)
    layer = np.maximum(np.rint(depth - 0.5), 0)
    assert layer.max() == layers - 1  # the wall is wall_layers deep
    assert np.array_equal(geo.kind[nf:] == WALL, layer == 0)
    ghosts = np.nonzero(geo.kind == GHOST)[0]
    assert np.all(geo.kind[geo.parent[ghosts]] == WALL) and np.all(geo.parent[geo.kind != GHOST] == -1)
    # the solid's outward normal at each wall particle leads out of the solid through its nearest face
    walls = geo.position[nf:][geo.kind[nf:] == WALL]
    n = solid.outward_normal(walls)
    length = np.linalg.norm(n, axis=1)
    assert np.allclose(length[length > 0], 1.0) and (np.all(length > 0) if convex else np.mean(length > 0) > 0.9)
    walls, n = walls[length > 0], n[length > 0]  # (CSG: zero where the gradient vanishes, on a medial axis)
    d = -solid.signed_distance(walls)
    assert np.all(solid.signed_distance(walls + 0.1 * n) > -d)  # phi grows along n
    if convex:  # (concave corners of CSG shapes: a step along one face's normal may enter another part)
        assert np.all(solid.signed_distance(walls + (math.sqrt(dim) * (d + 0.25))[:, None] * n) > 0)  # (a corner: diagonal)


@pytest.mark.parametrize("dim", [2, 3])
def test_box_solid_particles(dim):
    box = Box([5.0] * dim, [15.0] * dim)  # 10 cells a side
    check_build(build(box, dim), box, dim, 10 ** dim - 4 ** dim, 10 ** dim - 8 ** dim, 20 ** dim - 10 ** dim)


@pytest.mark.parametrize("dim", [2, 3])
def test_mesh_and_polygon_give_the_box_particles(tmp_path, dim):
    shape = Polygon([[5, 5], [15, 5], [15, 15], [5, 15]]) if dim == 2 else box_mesh(tmp_path, [5] * 3, [15] * 3)
    check_build(build(shape, dim), shape, dim, 10 ** dim - 4 ** dim, 10 ** dim - 8 ** dim, 20 ** dim - 10 ** dim)


@pytest.mark.parametrize("dim", [2, 3])
def test_cylinder_particles(dim):
    c = Disc([10, 10], 6.0) if dim == 2 else Cylinder([10, 10, 10], 6.0, "x", 12.0)
    pts = lattice_points([0] * dim, [20] * dim)
    if dim == 2:
        depth = 6.0 - np.linalg.norm(pts - 10, axis=1)
    else:
        depth = np.minimum(6.0 - np.linalg.norm(pts[:, 1:] - 10, axis=1), 6.0 - np.abs(pts[:, 0] - 10))
    inside = depth > 0
    check_build(build(c, dim), c, dim, int(np.sum(inside & (depth < 3))), int(np.sum(inside & (depth < 1))),
                20 ** dim - int(inside.sum()))


@pytest.mark.parametrize("dim", [2, 3])
def test_half_space_bed_particles(dim):
    bed = HalfSpace([0.0] * dim, [0.0] * (dim - 1) + [1.0])  # z < 0: reaches beyond every side but the top
    geo = build(bed, dim)
    across = 26 ** (dim - 1)  # the bed runs under the grown sides: 20 + 2 x 3 cells
    check_build(geo, bed, dim, 3 * across, across, 20 ** dim)
    assert geo.lattice.i_lo.tolist() == [-3] * dim and geo.lattice.i_hi.tolist() == [23] * (dim - 1) + [20]


@pytest.mark.parametrize("dim", [2, 3])
def test_csg_particles(dim):
    ring = Difference([Box([3.0] * dim, [17.0] * dim), Box([8.0] * dim, [12.0] * dim)])  # walls 5 thick
    check_build(build(ring, dim), ring, dim, 14 ** dim - 4 ** dim, 14 ** dim - 12 ** dim + 6 ** dim - 4 ** dim,
                20 ** dim - 14 ** dim + 4 ** dim, convex=False)
    arms = [Box([0.0] * dim, [20.0] * dim)] + [Box([7.0 if j != k else 2.0 for j in range(dim)],
                                                   [13.0 if j != k else 18.0 for j in range(dim)]) for k in range(dim)]
    cross = Intersection([arms[0], Union(arms[1:])])
    pts = lattice_points([0] * dim, [20] * dim)
    depth = np.max([-a.signed_distance(pts) for a in arms[1:]], axis=0)
    inside = depth > 0
    check_build(build(cross, dim), cross, dim, int(np.sum(inside & (depth < 3))), int(np.sum(inside & (depth < 1))),
                20 ** dim - int(inside.sum()), convex=False)


def test_velocity_of_each_region_and_overlap_goes_to_the_first():
    left, right = Box([0, 0], [12, 10]), Box([8, 0], [20, 10])
    geo = build_particles([0, 0], [20, 20], 1.0, 3, [Region("scene.fluid.0", left, "a", np.array([1.0, 0.0])),
                                                     Region("scene.fluid.1", right, "b", np.array([0.0, -2.0]))],
                          [], set(), 3.1)
    x = geo.position[: geo.n_fluid, 0]
    u = geo.velocity[: geo.n_fluid]
    assert geo.n_fluid == 200 and len(geo.kind) == 200
    assert np.all(u[x < 12] == [1.0, 0.0]) and np.all(u[x > 12] == [0.0, -2.0])
    assert geo.report["scene.fluid.1"]["particles"]["fluid"] == 120 and geo.report["scene.fluid.1"]["owned"] == 80


# ---------------------------------------------------------------------------- the tank scenes, rebuilt
def tank_cases():
    out = []
    for dim in (2, 3):
        l0 = A / 20 if dim == 2 else A / 8
        for prep in ("hydrostatic", "none"):
            out.append(("dam_break", dim, l0, prep))
        out.append(("hydrostatic", dim, 0.01 if dim == 2 else 0.02, "hydrostatic"))
    out.append(("hydrostatic", 2, 0.01, "none"))
    return out


@pytest.mark.parametrize("scene, dim, l0, prep", tank_cases())
def test_tank_scenes_built_as_geometry_give_the_same_particles(scene, dim, l0, prep):
    width = [A if scene == "dam_break" else 0.1] if dim == 3 else []
    if scene == "dam_break":
        tank = {"name": "dam_break", "dim": dim, "spacing": l0, "prepare": prep}
        inner, water = [7 * A] + width + [4 * A], [A] + width + [2 * A]
    else:
        tank = {"name": "hydrostatic", "dim": dim, "spacing": l0, "prepare": prep}
        inner, water = [0.4] + width + [0.4], [0.4] + width + [0.3]
    if dim == 3:
        tank["tank_width"] = width[0]
    ref = simulation({"scene": tank, "output": {"path": None, "progress": False}})
    geo = simulation(raw_geometry({"dim": dim, "spacing": l0, "initial_pressure": prep,
                                   "domain": {"lo": [0.0] * dim, "hi": inner}, "fluid": [{"box": {"lo": [0.0] * dim, "hi": water}}]}))
    assert_same_particles(ref.state, geo.state)
    assert geo.velocity_scale == pytest.approx(ref.velocity_scale, rel=1e-12)
    assert geo.layout.length_scale == pytest.approx(ref.layout.length_scale, rel=1e-12)
    for k in ("grid_lo", "grid_hi", "fluid_lo", "fluid_hi"):
        assert np.allclose(getattr(geo.layout, k), getattr(ref.layout, k), rtol=0, atol=1e-12), k


def test_stl_box_gives_the_box_primitive_particles(tmp_path):
    """The SPHERIC dam break's box (0.161 x 0.403 x 0.161 on the bed) from an STL file and as a box."""
    stl = write_box_stl(tmp_path / "spheric_box.stl", *SPHERIC_BOX)
    scene = {"dim": 3, "spacing": 0.04, "domain": {"lo": [0, 0, 0], "hi": [3.22, 1.0, 1.0]},
             "fluid": [{"box": {"lo": [1.992, 0, 0], "hi": [3.22, 1.0, 0.55]}}]}
    as_box = simulation(raw_geometry({**scene, "solids": {"box": {"box": dict(zip(("lo", "hi"), SPHERIC_BOX))}}}))
    as_stl = simulation(raw_geometry({**scene, "solids": {"box": {"mesh": {"path": str(stl)}}}}))
    assert_same_particles(as_box.state, as_stl.state)
    rb, rs = (s.layout.info["geometry_report"]["regions"]["scene.solids.box"] for s in (as_box, as_stl))
    assert rb["particles"] == rs["particles"] and rb["particles"]["wall"] > 0 and rb["particles"]["ghost"] > 0


# ---------------------------------------------------------------------------- pressure, solids, report
def test_several_surface_heights_use_the_column_top():
    """Two columns of different heights: p = rho g (s - z), s the column's top, lattice uncompressed."""
    l0 = 0.01
    sim = simulation(raw_geometry({"spacing": l0, "domain": {"lo": [0, 0], "hi": [0.4, 0.3]},
                                   "fluid": [{"box": {"lo": [0, 0], "hi": [0.1, 0.2]}}, {"box": {"lo": [0.3, 0], "hi": [0.4, 0.1]}}]}))
    st = sim.state
    fluid = st.kind == FLUID
    x, z = st.position[:, 0], st.position[:, 1]
    s = np.where(x < 0.2, 0.2, 0.1)
    assert np.allclose(st.pressure[fluid], 1000 * 9.81 * (s - z)[fluid], rtol=1e-12)
    rows = z[fluid] / l0 - 0.5
    assert np.abs(rows - np.rint(rows)).max() < 1e-9  # on the uncompressed lattice rows
    walls = (st.kind == WALL) & (x < 0) & (z > 0)
    assert np.allclose(st.pressure[walls], np.maximum(0, 1000 * 9.81 * (0.2 - z[walls])))
    assert "several surface heights" in sim.layout.info["geometry_report"]["initial_pressure"]
    assert sim.velocity_scale == pytest.approx(math.sqrt(2 * 9.81 * 0.2))


def test_published_solids_select_their_particles_and_the_report_counts_them():
    from mpsframe.scenes.geometry.scene import GeometryScene

    sim = simulation({**GeometryScene.example_config, "output": {"path": None, "progress": False}})
    lay = sim.layout
    assert lay.sortable and set(lay.info["solids"]) == {"obstacle", "tank"}
    st = sim.state
    boundary = (st.kind == WALL) | (st.kind == GHOST)
    report = lay.info["geometry_report"]["regions"]
    for name, shape in lay.info["solids"].items():
        mine = boundary & (shape.signed_distance(st.position) < 0)
        key = "scene.tank" if name == "tank" else f"scene.solids.{name}"
        assert report[key]["particles"] == {"wall": int(np.sum(mine & (st.kind == WALL))), "ghost": int(np.sum(mine & (st.kind == GHOST)))}
        assert not np.any(shape.signed_distance(st.position[st.kind == FLUID]) < 0)
    assert report["scene.solids.obstacle"]["particles"]["wall"] > 0
    assert sum(r["particles"].get("fluid", 0) for r in report.values()) == np.sum(st.kind == FLUID)
    assert "scene.solids.obstacle" in lay.report and "initial pressure: hydrostatic" in lay.report
    json.dumps(lay.info["geometry_report"])  # plain data


def test_a_force_sensor_takes_the_published_obstacle():
    from mpsframe.scenes.geometry.scene import GeometryScene

    raw = {**GeometryScene.example_config, "output": {"path": None, "progress": False},
           "probes": [{"name": "force", "label": "obstacle", "solid": "obstacle", "every": 0.0}]}
    sim = simulation(raw)
    probe = next(p for p in sim.probes if p.name == "force")
    counts = sim.layout.info["geometry_report"]["regions"]["scene.solids.obstacle"]["particles"]
    assert len(probe.body) == counts["wall"] + counts["ghost"]


def test_explain_prints_the_report(capsys, tmp_path):
    assert main(["run", "configs/dam_break_obstacle.yaml", "--explain"]) == 0
    out = capsys.readouterr().out
    assert "geometry: lattice 148 x 84 cells" in out and "scene.solids.obstacle  box" in out


def test_dam_break_obstacle_config_runs(tmp_path, capsys):
    out = tmp_path / "obstacle.nc"
    assert main(["run", "configs/dam_break_obstacle.yaml", "--out", str(out), "--set", "time.end=0.002", "-q"]) == 0
    assert "completed" in capsys.readouterr().out


@pytest.mark.parametrize("name", ["polygon", "cylinder", "half_space", "csg", "mesh"])
def test_example_configs_build(name, capsys):
    assert main(["run", f"configs/geometry/{name}.yaml", "--explain"]) == 0
    assert "geometry: lattice" in capsys.readouterr().out


def test_mesh_path_is_read_against_the_config_folder(tmp_path, monkeypatch):
    sub = tmp_path / "case"
    sub.mkdir()
    write_box_stl(sub / "body.stl", [0.1, 0.1, 0.0], [0.3, 0.3, 0.2])
    cfg = {"scene": {"name": "geometry", "dim": 3, "spacing": 0.05, "domain": {"lo": [0, 0, 0], "hi": [1, 1, 1]},
                     "fluid": [{"box": {"lo": [0.5, 0, 0], "hi": [1, 1, 0.5]}}], "solids": {"body": {"mesh": {"path": "body.stl"}}}},
           "output": {"path": str(tmp_path / "o.nc")}}
    (sub / "c.yaml").write_text(yaml.safe_dump(cfg))
    monkeypatch.chdir(tmp_path)
    from mpsframe.config import load_config

    loaded = load_config(str(sub / "c.yaml"))
    assert loaded.scene.solids["body"].mesh.path == str(sub / "body.stl")
    again = validate_config(loaded.model_dump(mode="json"))  # the resolved config (a restart) keeps the file
    assert again.scene.solids["body"].mesh.path == str(sub / "body.stl")
    assert "polygon" not in json.dumps(loaded.model_dump(mode="json")["scene"])  # unset shape keys are not written


# ---------------------------------------------------------------------------- errors
D2 = {"spacing": 0.01, "domain": {"lo": [0, 0], "hi": [0.4, 0.3]}, "fluid": [{"box": {"lo": [0, 0], "hi": [0.1, 0.1]}}]}
D3 = {"dim": 3, "spacing": 0.02, "domain": {"lo": [0, 0, 0], "hi": [0.4, 0.1, 0.3]},
      "fluid": [{"box": {"lo": [0, 0, 0], "hi": [0.1, 0.1, 0.1]}}]}


def with_(base, **changes):
    out = json.loads(json.dumps(base))
    out.update(changes)
    return out


ERRORS = [
    ("box coordinates", with_(D2, fluid=[{"box": {"lo": [0, 0, 0], "hi": [0.1, 0.1]}}]), ["scene.fluid.0.box.lo", "expected 2 coordinates"]),
    ("domain lo >= hi", with_(D2, domain={"lo": [0, 0.3], "hi": [0.4, 0.3]}), ["scene.domain.hi", "must exceed lo"]),
    ("box lo >= hi", with_(D2, solids={"s": {"box": {"lo": [0.2, 0], "hi": [0.1, 0.1]}}}), ["scene.solids.s.box.hi"]),
    ("polygon 2 points", with_(D2, solids={"s": {"polygon": {"points": [[0, 0], [1, 1]]}}}), ["scene.solids.s.polygon.points", "at least 3"]),
    ("polygon crossing", with_(D2, solids={"s": {"polygon": {"points": [[0.1, 0], [0.3, 0.2], [0.3, 0], [0.1, 0.2]]}}}),
     ["scene.solids.s.polygon.points", "intersect"]),
    ("polygon in 3D", with_(D3, solids={"s": {"polygon": {"points": [[0, 0], [1, 0], [0, 1]]}}}), ["scene.solids.s.polygon", "2D"]),
    ("mesh in 2D", with_(D2, solids={"s": {"mesh": {"path": "x.stl"}}}), ["scene.solids.s.mesh", "3D"]),
    ("radius <= 0", with_(D2, solids={"s": {"cylinder": {"center": [0.2, 0.1], "radius": 0}}}), ["scene.solids.s.cylinder.radius"]),
    ("3D cylinder without axis", with_(D3, solids={"s": {"cylinder": {"center": [0.2, 0.05, 0.1], "radius": 0.05, "length": 0.1}}}),
     ["scene.solids.s.cylinder.axis", "required"]),
    ("zero keys", with_(D2, solids={"s": {}}), ["scene.solids.s:", "exactly one key"]),
    ("two keys", with_(D2, fluid=[{"box": {"lo": [0, 0], "hi": [0.1, 0.1]}, "cylinder": {"center": [0, 0], "radius": 1}}]),
     ["scene.fluid.0.cylinder", "exactly one key", "also has box"]),
    ("unknown shape", with_(D2, solids={"s": {"sphere": {"radius": 1}}}), ["scene.solids.s.sphere", "unknown shape key", "box, polygon, cylinder"]),
    ("CSG item", with_(D2, solids={"s": {"union": [{"box": {"lo": [0.2, 0], "hi": [0.3, 0.1]}}, {"disc": {}}]}}), ["scene.solids.s.union.1.disc"]),
    ("difference of one", with_(D2, solids={"s": {"difference": [{"box": {"lo": [0.2, 0], "hi": [0.3, 0.1]}}]}}), ["scene.solids.s.difference", "subtract"]),
    ("velocity components", with_(D2, fluid=[{"box": {"lo": [0, 0], "hi": [0.1, 0.1]}, "velocity": [1, 0, 0]}]), ["scene.fluid.0.velocity"]),
    ("wall name", with_(D2, tank={"walls": ["x_min", "y_min"]}), ["scene.tank.walls.1", "x_min, x_max, z_min, z_max"]),
    ("no fluid", with_(D2, fluid=[]), ["scene.fluid"]),
    ("solid named tank", with_(D2, solids={"tank": {"box": {"lo": [0.2, 0], "hi": [0.3, 0.1]}}}), ["scene.solids.tank", "tank's own"]),
    # at build
    ("fluid beyond the domain", with_(D2, fluid=[{"box": {"lo": [0, 0], "hi": [0.1, 0.35]}}]), ["scene.fluid.0", "0.05 m beyond the domain along z"]),
    ("fluid outside the domain", with_(D2, fluid=[{"box": {"lo": [0, 0], "hi": [0.1, 0.1]}}, {"box": {"lo": [0.5, 0], "hi": [0.6, 0.1]}}]),
     ["scene.fluid.1", "beyond the domain along x"]),
    ("fluid region without a lattice point", with_(D2, fluid=[{"box": {"lo": [0.101, 0.1], "hi": [0.109, 0.104]}}]),
     ["scene.fluid.0", "holds no lattice point"]),
    ("fluid inside solids", with_(D2, solids={"block": {"box": {"lo": [0, 0], "hi": [0.2, 0.2]}}}), ["scene.fluid.0", "inside the solids scene.solids.block"]),
    ("thin solid", with_(D2, solids={"plate": {"box": {"lo": [0.2, 0], "hi": [0.22, 0.2]}}}), ["scene.solids.plate", "too thin", "at most 0.02 m thick"]),
    ("solid outside", with_(D2, solids={"far": {"box": {"lo": [2, 0], "hi": [3, 0.2]}}}), ["scene.solids.far", "outside the lattice box"]),
]


@pytest.mark.parametrize("what, scene, words", ERRORS, ids=[e[0] for e in ERRORS])
def test_bad_geometry_is_exit_2_naming_the_key(tmp_path, capsys, what, scene, words):
    cfg = tmp_path / "g.yaml"
    cfg.write_text(yaml.safe_dump({"scene": {"name": "geometry", **scene}}))
    one_line_exit_2(capsys, ["run", str(cfg), "--explain"], *words)


@pytest.mark.parametrize("what", ["missing", "unreadable", "holes", "flipped", "no meshio"])
def test_bad_mesh_is_exit_2_naming_the_key(tmp_path, capsys, monkeypatch, what):
    stl = tmp_path / "body.stl"
    if what == "unreadable":
        stl.write_text("solid x\nfacet normal 0 0 0\n outer loop\n  vertex a b c\n")
    elif what in ("holes", "flipped", "no meshio"):
        write_box_stl(stl, [0.1, 0.0, 0.0], [0.2, 0.1, 0.1], drop=2 if what == "holes" else 0, flip=5 if what == "flipped" else None)
    if what == "no meshio":
        import sys

        monkeypatch.setitem(sys.modules, "meshio", None)
    words = {"missing": "no such file", "unreadable": "cannot be read", "holes": "not watertight",
             "flipped": "orientation", "no meshio": "mpsframe[geometry]"}[what]
    cfg = tmp_path / "g.yaml"
    cfg.write_text(yaml.safe_dump({"scene": {"name": "geometry", **with_(D3, solids={"body": {"mesh": {"path": "body.stl"}}})}}))
    one_line_exit_2(capsys, ["run", str(cfg), "--explain"], "scene.solids.body.mesh.path", words)


@pytest.mark.parametrize("cells, ok", [(2, False), (3, True)])
def test_thinnest_solid_is_one_laplacian_radius(cells, ok):
    """re_laplacian = 3.1: a plate 3 spacings thick holds, 2 spacings (2 d + l0 = 2 l0 < 3.1 l0) is refused."""
    plate = Box([8.0, 0.0], [8.0 + cells, 20.0])
    if ok:
        assert build(plate, 2).n_fluid == 400 - 20 * cells
    else:
        with pytest.raises(ValueError, match=r"scene.solids.s: too thin.*at most 2 m thick"):
            build(plate, 2)
