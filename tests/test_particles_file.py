"""The ``particles`` scene: initial particles read from a CSV, netCDF or VTK file.

Round trips: a dam break's output frame read back as a scene (netCDF, CSV written
by :func:`write_particles_csv`, VTU of ``mpsframe export --vtk``) gives the very
particles of that frame; its initial frame gives the particle set of the
``dam_break`` scene. Every bad file is exit 2 with one line naming the key.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from mpsframe.cli import main
from mpsframe.config import load_config, validate_config
from mpsframe.io.particle_files import ParticleFileError, read_particles, write_particles_csv
from mpsframe.io.particles_scene import EXAMPLE_FILE
from mpsframe.io.reader import load_output
from mpsframe.scenes.layout import fluid_block, tank_walls
from mpsframe.simulation import Simulation
from mpsframe.state import FLUID, GHOST, STORAGE, WALL, ParticleState
from tests.conftest import assert_one_line_exit_2

ROOT = Path(__file__).resolve().parents[1]
L0 = 0.05715 / 10
#: the tiny dam break: 10 particles across the column, two frames of 0.002 s
DAM = {"scene": {"name": "dam_break", "spacing": L0}, "time": {"end": 0.004},
       "output": {"every": 0.002, "progress": False, "path": None}}


def particles_raw(path, spacing=L0, **scene):
    return {"scene": {"name": "particles", "spacing": spacing, "path": str(path), **scene},
            "time": {"end": 0.002}, "output": {"every": 0.001, "progress": False, "path": None}}


@pytest.fixture(scope="module")
def dam_file(tmp_path_factory):
    """The tiny dam break's output file (frames at 0, 0.002, 0.004 s)."""
    path = tmp_path_factory.mktemp("dam") / "dam.nc"
    res = Simulation(validate_config(DAM)).run(path=path, progress=False)
    assert res.status == "completed"
    return path


def frame_of(path, f):
    ds = load_output(path)
    fr = ds.isel(time=f)
    return {k: fr[k].values for k in ("position", "velocity", "pressure", "kind")}


def by_position(position, *arrays):
    """The arrays in the order of the positions sorted by (x, y[, z])."""
    order = np.lexsort(position.T[::-1])
    return [position[order]] + [a[order] for a in arrays]


def assert_same_particles(state, frame):
    """``state`` holds the particles of ``frame``, bit for bit (in any order)."""
    a = by_position(state.position, state.velocity, state.pressure, state.kind)
    b = by_position(frame["position"], frame["velocity"], frame["pressure"], frame["kind"])
    for name, x, y in zip(("position", "velocity", "pressure", "kind"), a, b):
        np.testing.assert_array_equal(x, y, err_msg=name)


# ---------------------------------------------------------------------------- round trips
def test_netcdf_frame_round_trip_and_a_run_from_it(dam_file, tmp_path):
    """(a) the last frame of the dam break as the scene: the same particles; a run continues from it."""
    last = frame_of(dam_file, -1)
    cfg = validate_config(particles_raw(dam_file))
    sim = Simulation(cfg)
    assert_same_particles(sim.state, last)
    assert sim.layout.info["source"].startswith("frame 2 (t = 0.004 s)")
    earlier = Simulation(validate_config(particles_raw(dam_file, frame=1)))
    assert_same_particles(earlier.state, frame_of(dam_file, 1))
    res = sim.run(path=tmp_path / "cont.nc", progress=False)
    assert res.status == "completed" and res.steps > 5
    ds = load_output(tmp_path / "cont.nc")
    assert_same_particles(ParticleState.from_arrays(ds.position[0].values, ds.kind[0].values, ds.velocity[0].values,
                                                    ds.pressure[0].values), last)
    assert ds.position[-1].values[ds.kind[-1].values == FLUID, 0].max() > last["position"][last["kind"] == FLUID, 0].max()


def test_csv_round_trip(dam_file, tmp_path):
    """(b) the frame written by write_particles_csv and read back: bit for bit."""
    last = frame_of(dam_file, -1)
    csv = tmp_path / "frame.csv"
    write_particles_csv(csv, read_particles(dam_file, 2))
    assert csv.read_text().splitlines()[1] == "x,y,kind,u,v,p"
    sim = Simulation(validate_config(particles_raw(csv)))
    assert_same_particles(sim.state, last)


def test_vtk_round_trip(dam_file, tmp_path, capsys):
    """(c) the frame exported by ``mpsframe export --vtk`` (and as legacy VTK by meshio): the same particles."""
    meshio = pytest.importorskip("meshio")
    assert main(["export", str(dam_file), "--vtk", str(tmp_path), "--frames", "-1"]) == 0
    vtu = tmp_path / "dam_0002.vtu"
    last = frame_of(dam_file, -1)
    assert_same_particles(Simulation(validate_config(particles_raw(vtu))).state, last)
    legacy = tmp_path / "dam_2.vtk"
    mesh = meshio.read(vtu)
    meshio.write(legacy, meshio.Mesh(mesh.points, mesh.cells, point_data=mesh.point_data), binary=True)
    assert_same_particles(Simulation(validate_config(particles_raw(legacy))).state, last)


def test_initial_frame_is_the_dam_break_scene(dam_file):
    """(d) frame 0 as the scene: the dam_break scene's particles, pressures and ghost parents."""
    dam = Simulation(validate_config(DAM)).state
    sim = Simulation(validate_config(particles_raw(dam_file, frame=0)))
    st = sim.state
    assert_same_particles(st, {"position": dam.position, "velocity": dam.velocity, "pressure": dam.pressure,
                               "kind": dam.kind})

    def parents(s):
        ghosts = np.nonzero(s.kind == GHOST)[0]
        assert (s.kind[s.ghost_parent[ghosts]] == WALL).all()
        return by_position(s.position[ghosts], s.position[s.ghost_parent[ghosts]])

    (ga, pa), (gb, pb) = parents(dam), parents(st)
    np.testing.assert_array_equal(ga, gb)
    np.testing.assert_array_equal(pa, pb)
    assert (dam.ghost_parent[dam.kind != GHOST] == -1).all() and (st.ghost_parent[st.kind != GHOST] == -1).all()


def test_layout_boxes_and_scales(dam_file):
    """Fluid box: the boundary particles' box, its top raised; grid: all particles grown by the margin."""
    sim = Simulation(validate_config(particles_raw(dam_file, frame=0)))
    lay, st = sim.layout, sim.state
    pos, bnd = st.position, st.kind != FLUID
    margin = max(4, int(np.ceil(3.1)) + 1) * L0
    np.testing.assert_allclose(lay.fluid_lo, pos[bnd].min(axis=0))
    np.testing.assert_allclose(lay.fluid_hi[0], pos[bnd, 0].max())
    height = pos[:, 1].max() - pos[:, 1].min()
    np.testing.assert_allclose(lay.fluid_hi[1], pos[:, 1].min() + 2 * height + margin)
    np.testing.assert_allclose(lay.grid_lo, pos.min(axis=0) - margin)
    np.testing.assert_allclose(lay.grid_hi, [pos[:, 0].max() + margin, lay.fluid_hi[1]])
    y = pos[st.kind == FLUID, 1]
    H = y.max() - y.min() + L0
    assert lay.length_scale == pytest.approx(H)
    assert sim.velocity_scale == pytest.approx(np.sqrt(2 * 9.81 * H))
    assert lay.boundaries == ["wall"] and lay.probes == [] and lay.sortable
    given = Simulation(validate_config(particles_raw(dam_file, frame=0, velocity_scale=2.5)))
    assert given.velocity_scale == 2.5


def test_fluid_alone_gets_a_generous_box(tmp_path):
    block = fluid_block([4, 3], 0.01)
    path = tmp_path / "drop.csv"
    write_particles_csv(path, ParticleState.from_arrays(block, np.zeros(len(block), np.int8)))
    lay = Simulation(validate_config(particles_raw(path, spacing=0.01))).layout
    grow = 0.03 + 0.1  # the largest extent plus ten spacings
    np.testing.assert_allclose(lay.fluid_lo, block.min(axis=0) - grow)
    np.testing.assert_allclose(lay.fluid_hi, block.max(axis=0) + grow)


def test_3d_csv_is_the_hydrostatic_scene(tmp_path):
    raw = {"scene": {"name": "hydrostatic", "dim": 3, "spacing": 0.02, "tank_length": 0.1, "tank_width": 0.06,
                     "water_depth": 0.06, "tank_height": 0.1}, "time": {"end": 0.001},
           "output": {"every": 0.001, "path": None}}
    tank = Simulation(validate_config(raw)).state
    path = tmp_path / "tank3d.csv"
    write_particles_csv(path, tank)
    assert path.read_text().splitlines()[1] == "x,y,z,kind,u,v,w,p"
    st = Simulation(validate_config(particles_raw(path, spacing=0.02, dim=3))).state
    assert_same_particles(st, {"position": tank.position, "velocity": tank.velocity, "pressure": tank.pressure,
                               "kind": tank.kind})


def test_csv_with_x_z_columns_comments_velocity_and_kind_codes(tmp_path):
    path = tmp_path / "xz.csv"
    path.write_text("# made by hand\nX, Z, Kind, u, w, p, note\n0.005,0.005,0,1.5,-0.5,10,a\n"
                    "# a comment between rows\n0.015,0.005,fluid,0,0,0,b\n0.005,-0.005,1,0,0,0,c\n"
                    "0.005,-0.015,ghost,0,0,0,d\n")
    t = read_particles(path, 2)
    np.testing.assert_array_equal(t.position, [[0.005, 0.005], [0.015, 0.005], [0.005, -0.005], [0.005, -0.015]])
    np.testing.assert_array_equal(t.velocity[0], [1.5, -0.5])
    np.testing.assert_array_equal(t.kind, [FLUID, FLUID, WALL, GHOST])
    assert t.pressure[0] == 10 and t.label(3) == "line 7"


def test_csv_from_a_spreadsheet_with_a_byte_order_mark(tmp_path):
    path = tmp_path / "bom.csv"
    path.write_bytes(b"\xef\xbb\xbfx,y,kind\r\n0.005,0.005,Fluid\r\n0.005,-0.005,WALL\r\n")
    t = read_particles(path, 2)
    np.testing.assert_array_equal(t.kind, [FLUID, WALL])


def test_write_particles_csv_refuses_storage(tmp_path):
    st = ParticleState.from_arrays(np.zeros((2, 2)), np.array([FLUID, STORAGE], np.int8))
    with pytest.raises(ValueError, match="particle 1 has kind 3"):
        write_particles_csv(tmp_path / "x.csv", st)


# ---------------------------------------------------------------------------- the example and config paths
def step_tank() -> ParticleState:
    """The shipped example: a column 6 x 10 spacings against the left wall of a tank 30 x 15
    spacings (4 wall layers), a step 4 x 3 spacings on the floor from x = 18 spacings; l0 = 0.01 m."""
    l0 = 0.01
    fluid = fluid_block([6, 10], l0)
    wpos, wkind, _ = tank_walls([0.3, 0.15], l0, 4)
    ii, kk = (a.ravel() for a in np.meshgrid(np.arange(18, 22), np.arange(3), indexing="ij"))
    depth = np.minimum.reduce([ii - 18, 21 - ii, kk, 2 - kk])
    step = np.column_stack([(ii + 0.5) * l0, (kk + 0.5) * l0])
    kind = np.concatenate([np.full(len(fluid), FLUID), wkind, np.where(depth == 0, WALL, GHOST)]).astype(np.int8)
    return ParticleState.from_arrays(np.concatenate([fluid, wpos, step]), kind)


def test_the_example_file_is_the_step_tank():
    t = read_particles(EXAMPLE_FILE, 2)
    ref = step_tank()
    np.testing.assert_allclose(t.position, ref.position, atol=1e-12)
    np.testing.assert_array_equal(t.kind, ref.kind)
    assert (ROOT / "configs" / "particles" / "step_tank.csv").read_bytes() == EXAMPLE_FILE.read_bytes()


def test_relative_path_is_read_from_the_config_files_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    config = ROOT / "configs" / "particles" / "step_tank.yaml"
    cfg = load_config(config)
    assert cfg.scene.path == str(ROOT / "configs" / "particles" / "step_tank.csv")
    assert main(["run", str(config), "--explain", "-q"]) == 0
    # on the command line and in a mapping: relative to the working directory
    (tmp_path / "here.csv").write_bytes(EXAMPLE_FILE.read_bytes())
    assert load_config(config, [("scene.path", "here.csv")]).scene.path == "here.csv"
    assert Simulation(validate_config(particles_raw("here.csv", spacing=0.01))).state.count(FLUID) == 60


# ---------------------------------------------------------------------------- errors
def one_line(capsys, tmp_path, raw, *must):
    """``mpsframe run`` of ``raw``: exit 2, one line holding every word of ``must``."""
    raw = copy.deepcopy(raw)
    raw["output"]["path"] = str(tmp_path / "out.nc")
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump(raw))
    return assert_one_line_exit_2(capsys, ["run", str(cfg), "--explain", "-q"], *must)


def lattice_csv(path, spacing=0.01, extra=""):
    """A column 3 x 4 over a wall row and a ghost row, at ``spacing``."""
    rows = ["x,y,kind"]
    rows += [f"{(i + 0.5) * spacing!r},{(k + 0.5) * spacing!r},fluid" for i in range(3) for k in range(4)]
    rows += [f"{(i + 0.5) * spacing!r},{-0.5 * spacing!r},wall" for i in range(3)]
    rows += [f"{(i + 0.5) * spacing!r},{-1.5 * spacing!r},ghost" for i in range(3)]
    path.write_text("\n".join(rows) + "\n" + extra)
    return path


@pytest.mark.parametrize("name, content, words", [
    ("nope.csv", None, ["scene.path", "nope.csv", "does not exist"]),
    ("layout.txt", "x,y,kind\n", ["scene.path", "unknown extension '.txt'", "allowed: .csv, .nc, .vtu, .vtk"]),
    ("layout.vtp", "<VTKFile/>", ["scene.path", "'.vtp'", "as .vtu"]),
    ("blob.csv", bytes(range(256)), ["scene.path", "cannot be read", "not a text file"]),
    ("fake.nc", "not netCDF", ["scene.path", "cannot be read as netCDF"]),
    ("fake.vtu", "<VTKFile", ["scene.path", "cannot be read as VTK"]),
    ("cols.csv", "x,kind,p\n0,fluid,0\n", ["scene.path", "columns y missing", "columns found: x, kind, p",
                                           "required: x, y (or x, z), kind"]),
    ("vel.csv", "x,y,kind,u\n0,0,fluid,0\n", ["scene.path", "columns v missing"]),
    ("dim.csv", "x,y,z,kind\n0,0,0,fluid\n", ["scene.dim", "x, y and z", "scene.dim is 2"]),
    ("kind.csv", "x,y,kind\n0,0,fluid\n0.01,0,solid\n", ["scene.path", "line 3", "kind 'solid' unknown",
                                                          "allowed: fluid, wall, ghost (or their codes 0, 1, 2)"]),
    ("code.csv", "x,y,kind\n0,0,7\n", ["scene.path", "line 2", "kind '7' unknown"]),
    ("store.csv", "x,y,kind\n0,0,fluid\n0.01,0,storage\n", ["scene.path", "kind 'storage' unknown", "open-boundary"]),
    ("nan.csv", "# c\nx,y,kind\n0,0,fluid\n0.01,nan,fluid\n", ["scene.path", "line 4", "position (0.01, nan) is not finite"]),
    ("inf.csv", "x,y,kind,u,v\n0,0,fluid,0,inf\n0.01,0,fluid,0,0\n", ["scene.path", "line 2", "velocity", "not finite"]),
    ("word.csv", "x,y,kind\n0,abc,fluid\n", ["scene.path", "line 2, column y", "'abc' is not a number"]),
    ("short.csv", "x,y,kind\n0,0\n", ["scene.path", "line 2 has 2 values", "3 columns"]),
    ("empty.csv", "# nothing\n", ["scene.path", "no header line"]),
    ("header.csv", "x,y,kind\n", ["scene.path", "no particles"]),
    ("walls.csv", "x,y,kind\n0,0,wall\n0.01,0,ghost\n", ["scene.path", "no fluid particle"]),
    ("ghosts.csv", "x,y,kind\n0,0,fluid\n0.01,0,ghost\n", ["scene.path", "ghost particles but no wall"]),
])
def test_bad_file_is_exit_2_one_line(tmp_path, capsys, name, content, words):
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif content is not None:
        path.write_text(content)
    one_line(capsys, tmp_path, particles_raw(path, spacing=0.01), *words)


def test_a_layout_at_another_spacing_names_scene_spacing(tmp_path, capsys):
    fine = lattice_csv(tmp_path / "fine.csv", spacing=0.004)
    err = one_line(capsys, tmp_path, particles_raw(fine, spacing=0.01), "scene.spacing", "given 0.01",
                   "apart, closer than 0.5 spacing", "measured", "0.004 m")
    assert "line " in err
    coarse = lattice_csv(tmp_path / "coarse.csv", spacing=0.02)
    one_line(capsys, tmp_path, particles_raw(coarse, spacing=0.01), "scene.spacing", "2 spacings apart", "0.02 m")
    half = lattice_csv(tmp_path / "half.csv", spacing=0.005)  # half the spacing: 0.5 l0 apart (to round-off)
    one_line(capsys, tmp_path, particles_raw(half, spacing=0.01), "scene.spacing", "0.005 m")


def test_particles_on_top_of_each_other_name_their_lines(tmp_path, capsys):
    path = lattice_csv(tmp_path / "dup.csv", extra="0.005,0.015,fluid\n")
    one_line(capsys, tmp_path, particles_raw(path, spacing=0.01), "scene.path", "line 3 and line 20", "0 m apart",
             "on top of each other")


def test_bad_netcdf_frame_and_dimension(dam_file, tmp_path, capsys):
    one_line(capsys, tmp_path, particles_raw(dam_file, frame=3), "scene.frame", "given 3", "3 complete frame(s): 0 to 2")
    one_line(capsys, tmp_path, particles_raw(dam_file, frame=-4), "scene.frame", "given -4")
    one_line(capsys, tmp_path, particles_raw(dam_file, dim=3), "scene.dim", "2 components")
    csv = lattice_csv(tmp_path / "l.csv")
    one_line(capsys, tmp_path, particles_raw(csv, spacing=0.01, frame=1), "scene.frame", "netCDF (.nc) file only")


def test_netcdf_without_the_variables(tmp_path, capsys):
    import netCDF4

    path = tmp_path / "other.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("time", None)
        ds.createVariable("temperature", "f8", ("time",))
    one_line(capsys, tmp_path, particles_raw(path), "scene.path", "variables position, kind missing",
             "variables found: temperature", "required: position(time, particle, dim)")


def test_vtk_without_kind_and_of_the_wrong_dimension(tmp_path, capsys):
    meshio = pytest.importorskip("meshio")
    pts = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]])
    cells = [("vertex", np.arange(2).reshape(-1, 1))]
    meshio.write(tmp_path / "nokind.vtu", meshio.Mesh(pts, cells, point_data={"pressure": np.zeros(2)}))
    one_line(capsys, tmp_path, particles_raw(tmp_path / "nokind.vtu"), "scene.path", "point data kind missing",
             "point data found: pressure")
    meshio.write(tmp_path / "flat.vtu", meshio.Mesh(pts, cells, point_data={"kind": np.zeros(2, np.int32)}))
    one_line(capsys, tmp_path, particles_raw(tmp_path / "flat.vtu", dim=3), "scene.dim", "z = 0", "scene.dim is 3")
    pts[1, 2] = 0.01
    meshio.write(tmp_path / "deep.vtu", meshio.Mesh(pts, cells, point_data={"kind": np.zeros(2, np.int32)}))
    one_line(capsys, tmp_path, particles_raw(tmp_path / "deep.vtu"), "scene.dim", "particle 1 has z = 0.01")


def test_reader_errors_name_their_key(tmp_path):
    path = lattice_csv(tmp_path / "l.csv")
    with pytest.raises(ParticleFileError) as exc:
        read_particles(path, 3)
    assert exc.value.key == "dim"


def test_a_frame_without_the_pressures_of_some_kinds(tmp_path, capsys):
    """``output.kinds: [fluid]`` leaves wall and ghost pressures out after frame 0: only frame 0 can be read."""
    raw = {"scene": {"name": "particles", "spacing": 0.01, "path": str(EXAMPLE_FILE)}, "time": {"end": 0.002},
           "output": {"every": 0.001, "kinds": ["fluid"], "path": None, "progress": False}}
    path = tmp_path / "fluid_only.nc"
    assert Simulation(validate_config(raw)).run(path=path, progress=False).status == "completed"
    one_line(capsys, tmp_path, particles_raw(path, spacing=0.01), "scene.frame", "given -1",
             "for the kinds fluid only (output.kinds)", "frame 0 holds every particle")
    assert Simulation(validate_config(particles_raw(path, spacing=0.01, frame=0))).state.count(FLUID) == 60
