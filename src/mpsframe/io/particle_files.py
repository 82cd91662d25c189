"""Particle files: the particles of a layout made elsewhere (CSV, netCDF, VTK).

The format follows the file's extension:

- ``.csv``: a header line naming the columns, then one particle per line; lines
  starting with ``#`` are comments. Columns: positions ``x, y`` in 2D (the
  second one vertical, as mpsframe's own positions; ``x, z`` is accepted too)
  or ``x, y, z`` in 3D (z vertical); ``kind`` (``fluid``, ``wall``, ``ghost`` or
  their codes 0, 1, 2); optional velocity ``u, v`` in 2D (``u, w`` with
  ``x, z``) or ``u, v, w`` in 3D; optional pressure ``p`` [Pa]. Other columns
  are ignored. :func:`write_particles_csv` writes this format.
- ``.nc``: an mpsframe output file, or any netCDF file with the same variables
  (``position(time, particle, dim)``, ``kind(time, particle)``, optional
  ``velocity(time, particle, dim)`` and ``pressure(time, particle)``), read at
  one complete frame through :mod:`mpsframe.io.reader` (rows the writer left
  unwritten are filled in). Kind codes are mapped by the variable's
  ``flag_values``/``flag_meanings`` when it has them.
- ``.vtu``, ``.vtk``: VTK XML UnstructuredGrid or legacy VTK, read with meshio
  (``pip install "mpsframe[geometry]"``): the points, point data ``kind``,
  optional ``velocity`` (3 components; z = 0 in 2D) and ``pressure``, as
  ``mpsframe export --vtk`` writes them. In 2D every point must have z = 0.

Every problem is a :class:`ParticleFileError` naming the config key it concerns
(``path``, ``frame`` or ``dim``) and the line (CSV) or particle (netCDF, VTK).
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mpsframe.state import FLUID, GHOST, KIND_NAMES, WALL

#: extension -> format
FORMATS = {".csv": "csv", ".nc": "netcdf", ".vtu": "vtk", ".vtk": "vtk"}
#: kinds a particle file may hold, by name (codes are their indices in KIND_NAMES)
FILE_KINDS = {KIND_NAMES[k]: k for k in (FLUID, WALL, GHOST)}


class ParticleFileError(ValueError):
    """A particle file that cannot be used; ``key`` is the config key it concerns
    (``path``, ``frame`` or ``dim``), ``str(exc)`` says what is wrong."""

    def __init__(self, key: str, message: str):
        super().__init__(message)
        self.key = key


@dataclass
class ParticleTable:
    """The particles of a file, in the file's order.

    Attributes
    ----------
    position : (N, d) float64, m (the last axis vertical)
    velocity : (N, d) float64, m s-1 (zero where the file has none)
    pressure : (N,) float64, Pa (zero where the file has none)
    kind : (N,) int8, codes of :data:`mpsframe.state.KIND_NAMES`
    source : str
        What was read, e.g. ``"frame 3 (t = 0.1 s) of out.nc"``.
    lines : (N,) int array or None
        The file line of each particle (CSV), for messages; None: particles are
        named by their index.
    """

    position: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray
    kind: np.ndarray
    source: str
    lines: np.ndarray | None = None

    def label(self, i: int) -> str:
        """How messages name particle ``i``: ``"line 12"`` or ``"particle 12"``."""
        return f"line {int(self.lines[i])}" if self.lines is not None else f"particle {int(i)}"


def _allowed_kinds() -> str:
    return ", ".join(FILE_KINDS) + " (or their codes " + ", ".join(str(c) for c in FILE_KINDS.values()) + ")"


def kind_codes(values, label, names=None) -> np.ndarray:
    """Kind codes (int8) from names or integer codes; ``label(i)`` names entry i in a message.

    ``names`` (optional) maps a file's own codes to kind names (netCDF ``flag_values``).
    Storage particles (code 3, the slots of open boundaries) are refused with the unknown kinds.
    """
    values = np.asarray(values)
    unique, first, inverse = np.unique(values, return_index=True, return_inverse=True)
    codes = np.empty(len(unique), np.int8)
    for u, (v, i) in enumerate(zip(unique.tolist(), first)):
        text = str(names.get(v, v) if names else v).strip().lower()
        code = FILE_KINDS.get(text)
        if code is None:
            try:
                number = float(text)
            except ValueError:
                number = None
            if number is not None and number in FILE_KINDS.values():
                code = int(number)
        if code is None:
            shown = text if names else str(v).strip()
            hint = " (storage slots belong to the open-boundary scenes)" if text in ("storage", "3", "3.0") else ""
            raise ParticleFileError("path", f"{label(int(i))}: kind {shown!r} unknown{hint}; allowed: {_allowed_kinds()}")
        codes[u] = code
    return codes[inverse.reshape(-1)]


# ---------------------------------------------------------------------------- CSV
def _csv_columns(header: list[str], dim: int, found: str) -> tuple[list[str], list[str] | None, str | None]:
    """(position columns, velocity columns or None, pressure column or None) of a CSV header."""
    cols = set(header)
    if dim == 2:
        if {"x", "y", "z"} <= cols:
            raise ParticleFileError("dim", f"the file has columns x, y and z (a 3D layout); scene.dim is 2 "
                                           f"(2D: x, y with y vertical, or x, z); columns found: {found}")
        vertical = "z" if "z" in cols and "y" not in cols else "y"
        pos = ["x", vertical]
        vel = ["u", "w" if vertical == "z" and "w" in cols else "v"]
        need = f"x, y (or x, z), kind; optional: u, {vel[1]} (velocity), p (pressure)"
    else:
        pos, vel = ["x", "y", "z"], ["u", "v", "w"]
        if {"x", "y"} <= cols and "z" not in cols:
            raise ParticleFileError("dim", f"the file has columns x, y but no z (a 2D layout); scene.dim is 3; "
                                           f"columns found: {found}")
        need = "x, y, z, kind; optional: u, v, w (velocity), p (pressure)"
    missing = [c for c in pos + ["kind"] if c not in cols]
    some_vel = [c for c in vel if c in cols]
    if some_vel and len(some_vel) < len(vel):
        missing += [c for c in vel if c not in cols]
    if missing:
        raise ParticleFileError("path", f"columns {', '.join(missing)} missing; columns found: {found}; required: {need}")
    return pos, (vel if some_vel else None), ("p" if "p" in cols else None)


def read_csv(path, dim: int) -> ParticleTable:
    """The particles of a CSV file (module docstring)."""
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise ParticleFileError("path", "cannot be read: not a text file (not UTF-8); expected CSV") from None
    except OSError as exc:
        raise ParticleFileError("path", f"cannot be read: {exc.strerror or exc}") from None
    rows = [(n, line) for n, line in enumerate(text.splitlines(), 1) if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        raise ParticleFileError("path", "holds no header line (and no particles); expected a header such as x,y,kind")
    parsed = list(csv.reader([line for _, line in rows], skipinitialspace=True))
    header = [h.strip().lower() for h in parsed[0]]
    found = ", ".join(header) if any(header) else "none"
    dup = sorted({h for h in header if header.count(h) > 1 and h})
    if dup:
        raise ParticleFileError("path", f"line {rows[0][0]}: column(s) {', '.join(dup)} given twice; columns found: {found}")
    pos_cols, vel_cols, p_col = _csv_columns(header, dim, found)
    data = parsed[1:]
    lines = np.array([n for n, _ in rows[1:]], np.int64)
    if not data:
        raise ParticleFileError("path", f"holds a header ({found}) but no particles")
    for k, values in enumerate(data):
        if len(values) != len(header):
            raise ParticleFileError("path", f"line {lines[k]} has {len(values)} values; the header (line {rows[0][0]}) "
                                            f"names {len(header)} columns")
    where = {h: j for j, h in enumerate(header)}

    def numbers(col):
        j = where[col]
        texts = [values[j] for values in data]
        try:
            return np.array(texts, dtype=float)
        except ValueError:
            for k, text in enumerate(texts):
                try:
                    float(text)
                except ValueError:
                    raise ParticleFileError("path", f"line {lines[k]}, column {col}: {text!r} is not a number") from None
            raise

    position = np.column_stack([numbers(c) for c in pos_cols])
    n = len(data)
    velocity = np.column_stack([numbers(c) for c in vel_cols]) if vel_cols else np.zeros((n, dim))
    pressure = numbers(p_col) if p_col else np.zeros(n)
    kind = kind_codes([values[where["kind"]] for values in data], lambda i: f"line {lines[i]}")
    return ParticleTable(position, velocity, pressure, kind, f"{path}", lines)


def write_particles_csv(path, state) -> None:
    """Write particles as a CSV file that :func:`read_csv` (the ``particles`` scene) reads.

    Columns ``x, y[, z], kind, u, v[, w], p`` (kinds by name, numbers in their
    shortest exact decimal form: read back bit for bit), after a comment line.

    Parameters
    ----------
    path : str or Path
        The CSV file to write.
    state : ParticleState or ParticleTable
        Anything with ``position`` (N, d), ``velocity`` (N, d), ``pressure`` (N,)
        and ``kind`` (N,) arrays, e.g. ``sim.state`` or :func:`read_particles` of an
        output file's frame. Storage slots cannot be written (the scene refuses them).
    """
    pos = np.asarray(state.position, float)
    n, d = pos.shape
    kind = np.asarray(state.kind)
    bad = np.nonzero(~np.isin(kind, list(FILE_KINDS.values())))[0]
    if bad.size:
        raise ValueError(f"particle {int(bad[0])} has kind {int(kind[bad[0]])}; a particle file holds "
                         f"{', '.join(FILE_KINDS)} particles only (select them first)")
    axes = ["x", "y", "z"][:d]
    vel_cols = ["u", "v", "w"][:d]
    names = np.array(KIND_NAMES, dtype=object)[kind.astype(np.int64)]
    cols = np.column_stack([pos, np.asarray(state.velocity, float), np.asarray(state.pressure, float)])
    with open(path, "w", encoding="utf-8", newline="") as fh:
        fh.write(f"# mpsframe particles: {n} particles, dim {d}, last axis vertical; positions [m], velocity [m/s], p [Pa]\n")
        fh.write(",".join(axes + ["kind"] + vel_cols + ["p"]) + "\n")
        for i in range(n):
            v = [repr(float(c)) for c in cols[i]]
            fh.write(",".join(v[:d] + [names[i]] + v[d:]) + "\n")


# ---------------------------------------------------------------------------- netCDF
def read_netcdf(path, dim: int, frame: int = -1) -> ParticleTable:
    """The particles at complete frame ``frame`` (-1: the last) of a netCDF file (module docstring)."""
    from mpsframe.io.reader import frame_values, open_netcdf
    from mpsframe.io.restart import complete_frames

    try:
        ds = open_netcdf(path)
    except OSError as exc:
        raise ParticleFileError("path", f"cannot be read as netCDF ({exc})") from None
    with ds:
        ds.set_auto_mask(True)
        found = ", ".join(ds.variables) or "none"
        missing = [v for v in ("position", "kind") if v not in ds.variables]
        if missing:
            raise ParticleFileError("path", f"variables {', '.join(missing)} missing; variables found: {found}; required: "
                                            "position(time, particle, dim), kind(time, particle); optional: "
                                            "velocity(time, particle, dim), pressure(time, particle)")
        want = {"position": ("time", "particle", "dim"), "kind": ("time", "particle"),
                "velocity": ("time", "particle", "dim"), "pressure": ("time", "particle")}
        for name, dims in want.items():
            if name in ds.variables and ds[name].dimensions != dims:
                raise ParticleFileError("path", f"variable {name} has dimensions ({', '.join(ds[name].dimensions)}); "
                                                f"expected ({', '.join(dims)})")
        d = ds["position"].shape[2]
        if d != dim:
            raise ParticleFileError("dim", f"the file's positions have {d} components (a {d}D layout); scene.dim is {dim}")
        n = complete_frames(ds)
        if n == 0:
            raise ParticleFileError("path", "holds no complete frame")
        if not -n <= frame < n:
            raise ParticleFileError("frame", f"the file has {n} complete frame(s): 0 to {n - 1}, or -1 for the last")
        f = frame % n
        raw_kind = frame_values(ds["kind"], f)
        kind = _netcdf_kinds(ds["kind"], raw_kind)
        values = {}
        for name in ("position", "velocity", "pressure"):
            if name in ds.variables:
                values[name] = np.asarray(frame_values(ds[name], f, raw_kind), float)
                _written_at(ds[name], values[name], kind, f)
        t = float(ds["time"][f]) if "time" in ds.variables else float("nan")
    npart = len(kind)
    velocity = values.get("velocity", np.zeros((npart, dim)))
    pressure = values.get("pressure", np.zeros(npart))
    return ParticleTable(values["position"], velocity, pressure, kind, f"frame {f} (t = {t:.6g} s) of {path}")


def _written_at(var, values, kind, f) -> None:
    """Raise when the file leaves out rows of ``var`` at frame ``f`` (``output.kinds``)."""
    from mpsframe.io.reader import WRITTEN_KINDS

    if WRITTEN_KINDS not in var.ncattrs():
        return
    written = str(var.getncattr(WRITTEN_KINDS)).split()
    lost = ~np.isin(kind, [KIND_NAMES.index(k) for k in written if k in KIND_NAMES])
    if f and lost.any():
        i = int(np.argmax(lost))
        raise ParticleFileError("frame", f"the file holds {var.name} at frames after 0 for the kinds "
                                         f"{', '.join(written)} only (output.kinds), not for particle {i} "
                                         f"({KIND_NAMES[kind[i]]}); frame 0 holds every particle")


def _netcdf_kinds(var, raw) -> np.ndarray:
    """Kind codes of a frame: mapped by the variable's flags when it has them."""
    attrs = var.ncattrs()
    raw = np.asarray(raw)
    label = lambda i: f"particle {i}"
    if "flag_values" in attrs and "flag_meanings" in attrs:
        names = str(var.getncattr("flag_meanings")).split()
        flags = [int(v) for v in np.atleast_1d(var.getncattr("flag_values"))]
        return kind_codes(raw.astype(np.int64), label, dict(zip(flags, names)))
    return kind_codes(raw.astype(np.int64), label)


# ---------------------------------------------------------------------------- VTK
def read_vtk(path, dim: int) -> ParticleTable:
    """The particles of a VTU or legacy VTK file, read with meshio (module docstring)."""
    try:
        import meshio
    except ImportError:
        raise ParticleFileError("path", 'reading VTK files needs meshio: pip install "mpsframe[geometry]"') from None
    reader = meshio.vtu.read if Path(path).suffix.lower() == ".vtu" else meshio.vtk.read
    try:
        mesh = reader(str(path))  # (meshio.read would print and exit on a bad file)
    except Exception as exc:  # noqa: BLE001 - meshio raises many kinds of errors for a bad file
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ParticleFileError("path", f"cannot be read as VTK ({first})") from None
    points = np.asarray(mesh.points, float)
    found = ", ".join(mesh.point_data) or "none"
    if "kind" not in mesh.point_data:
        raise ParticleFileError("path", f"point data kind missing; point data found: {found}; required: kind; "
                                        "optional: velocity, pressure")
    if dim == 2:
        if points.shape[1] == 3 and np.any(points[:, 2] != 0):
            i = int(np.nonzero(points[:, 2] != 0)[0][0])
            raise ParticleFileError("dim", f"particle {i} has z = {points[i, 2]:.6g} (a 3D layout); scene.dim is 2 "
                                           "(a 2D layout has z = 0 at every point, y vertical)")
        position = points[:, :2]
    else:
        if points.shape[1] < 3 or not np.any(points[:, 2] != 0):
            raise ParticleFileError("dim", "every point has z = 0 (a 2D layout); scene.dim is 3")
        position = points[:, :3]
    n = len(points)

    def point_array(name, comps):
        a = np.asarray(mesh.point_data[name], float).reshape(n, -1)
        if a.shape[1] < comps:
            raise ParticleFileError("path", f"point data {name} has {a.shape[1]} component(s); expected {comps}")
        return a[:, :comps]

    velocity = point_array("velocity", dim) if "velocity" in mesh.point_data else np.zeros((n, dim))
    if dim == 2 and "velocity" in mesh.point_data:
        full = np.asarray(mesh.point_data["velocity"], float).reshape(n, -1)
        if full.shape[1] > 2 and np.any(full[:, 2] != 0):
            i = int(np.nonzero(full[:, 2] != 0)[0][0])
            raise ParticleFileError("dim", f"particle {i} has a velocity z component {full[i, 2]:.6g}; scene.dim is 2")
    pressure = point_array("pressure", 1)[:, 0] if "pressure" in mesh.point_data else np.zeros(n)
    raw_kind = np.asarray(mesh.point_data["kind"]).reshape(n, -1)[:, 0]
    kind = kind_codes(raw_kind, lambda i: f"particle {i}")
    return ParticleTable(np.ascontiguousarray(position), np.ascontiguousarray(velocity), pressure, kind, f"{path}")


# ---------------------------------------------------------------------------- any
def read_particles(path, dim: int, frame: int = -1) -> ParticleTable:
    """The particles of a particle file, by its extension (module docstring).

    Parameters
    ----------
    path : str or Path
    dim : {2, 3}
        The spatial dimension the file must have.
    frame : int
        netCDF only: the complete frame to read (-1: the last).

    Raises
    ------
    ParticleFileError
        The file is missing, unreadable, of an unknown extension, lacks columns or
        variables, has another dimension, an unknown kind, or (netCDF) no such frame.
    """
    path = str(path)
    ext = Path(path).suffix.lower()
    fmt = FORMATS.get(ext)
    if fmt is None:
        hint = " (save a .vtp file as .vtu, e.g. in ParaView; meshio does not read .vtp)" if ext == ".vtp" else ""
        raise ParticleFileError("path", f"unknown extension {ext or '(none)'!r}{hint}; allowed: {', '.join(FORMATS)}")
    if not os.path.exists(path):
        raise ParticleFileError("path", "the file does not exist (a relative path in a config file is read from "
                                        "that file's folder)")
    if os.path.isdir(path):
        raise ParticleFileError("path", "is a directory; expected a particle file")
    if fmt == "csv":
        return read_csv(path, dim)
    if fmt == "netcdf":
        return read_netcdf(path, dim, frame)
    return read_vtk(path, dim)


__all__ = ["ParticleTable", "ParticleFileError", "read_particles", "read_csv", "read_netcdf", "read_vtk",
           "write_particles_csv", "kind_codes", "FORMATS"]
