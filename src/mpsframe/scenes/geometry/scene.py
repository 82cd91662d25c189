"""The ``geometry`` scene: fluid regions and solids of any 2D/3D shape from the config or a CAD file."""

from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from pydantic import Field, model_validator

from mpsframe.components import Params, Scene
from mpsframe.scenes.geometry.build import Region, build_particles, inner_cells, report_text
from mpsframe.scenes.geometry.shapes import TankSlab, make_shape
from mpsframe.scenes.geometry.spec import AXES, DomainSpec, FluidRegion, ShapeSpec, TankSpec, _coords, check_box, check_shape, check_walls
from mpsframe.scenes.layout import SceneLayout, assemble, hydrostatic_rows


class GeometryParams(Params):
    dim: Literal[2, 3] = Field(2, description="spatial dimension; the last axis is vertical (2D: x, z; 3D: x, y, z)")
    spacing: float = Field(..., gt=0, description="initial particle spacing l0 [m]")
    domain: DomainSpec = Field(..., description="the inner box [m]: where the fluid may be")
    tank: TankSpec = Field(default_factory=TankSpec, description="wall + ghost layers outside faces of the domain")
    fluid: list[FluidRegion] = Field(..., min_length=1, description="fluid regions: each a shape, optionally with velocity [m/s]")
    solids: dict[str, ShapeSpec] = Field(default_factory=dict, description="walls and obstacles: name -> shape")
    initial_pressure: Literal["hydrostatic", "none"] = Field(
        "hydrostatic", description="hydrostatic: p = rho g (surface - z), one surface height prepared as the tank scenes "
                                   "(rows compressed to match the solver); none: a plain lattice at p = 0")
    velocity_scale: Optional[float] = Field(
        None, gt=0, description="U [m/s] for the sound speed and dt_max; default sqrt(2 g H), H the fluid height (1 m/s without gravity)")
    wall_layers: Optional[int] = Field(None, ge=1, le=8, description="wall + ghost layers; default ceil(re_laplacian), at least 3")

    @model_validator(mode="after")
    def _check(self):
        d = self.dim
        check_box(self.domain.lo, self.domain.hi, d, "scene.domain")
        walls = check_walls(self.tank.walls, d)
        for i, region in enumerate(self.fluid):
            check_shape(region, d, f"scene.fluid.{i}")
            if region.velocity is not None:
                _coords(region.velocity, d, f"scene.fluid.{i}.velocity", "components")
        for name, shape in self.solids.items():
            if not name.strip():
                raise ValueError("scene.solids: a solid needs a name (an empty key was given)")
            if name == "tank" and walls:
                raise ValueError("scene.solids.tank: the name tank is the tank's own (scene.tank.walls); choose another name")
            check_shape(shape, d, f"scene.solids.{name}")
        return self

    def walls(self) -> list[str]:
        """The walled faces of the tank (``x_min`` ...)."""
        return check_walls(self.tank.walls, self.dim)


class GeometryScene(Scene):
    """Fluid regions and solids of any shape, in a domain with optional tank walls (2D or 3D).

    The particles lie on one lattice anchored at ``domain.lo``: a point is fluid inside
    a fluid region, the domain and no solid; it is a wall (layer 0) or ghost particle
    inside a solid, less than ``wall_layers`` spacings below its surface (see
    :mod:`mpsframe.scenes.geometry.build`). The shapes are published for components
    that select a solid's particles: ``layout.info["solids"]`` maps each solid's name
    (the tank as ``tank``) to a shape whose ``signed_distance(pos) < 0`` marks its
    wall and ghost particles; ``layout.info["geometry_report"]`` gives the particles
    of each shape and how far the lattice moved its edges (printed by
    ``mpsframe run --explain``).

    Velocity scale U = sqrt(2 g H) with H the fluid height (top of the highest fluid
    cell minus bottom of the lowest), unless ``velocity_scale`` is given; 1 m/s
    without gravity. Initial pressure ``hydrostatic``: when the fluid's top lies at
    one height in every lattice column (the usual case), the tank scenes'
    preparation: rows compressed so that the discrete number density matches the
    solver's n/n0 at p = rho g (surface - z), walls following the rows, wall pressure
    rho g (surface - z) clipped at 0. With several surface heights (sloping or
    separate water levels) p = rho g (s - z), s the top of the fluid in the
    particle's lattice column (the nearest column with fluid for a wall particle),
    on the uncompressed lattice. Boundaries: ``wall``; no probes.
    """

    name = "geometry"
    Params = GeometryParams
    #: a dam break (a = 0.05715 m, 10 particles across) against an obstacle on the bed
    example_config = {"scene": {
        "name": "geometry", "spacing": 0.005715,
        "domain": {"lo": [0.0, 0.0], "hi": [0.40005, 0.2286]},
        "fluid": [{"box": {"lo": [0.0, 0.0], "hi": [0.05715, 0.1143]}}],
        "solids": {"obstacle": {"box": {"lo": [0.2286, -0.028575], "hi": [0.257175, 0.028575]}}}}}

    def __init__(self, params, config):
        super().__init__(params, config)
        self._particles = None

    def layers(self, ctx) -> int:
        return self.params.wall_layers or max(3, int(np.ceil(ctx.re_lap_factor)))

    def regions(self):
        """(fluid regions, solids) as :class:`~mpsframe.scenes.geometry.build.Region` lists;
        reads mesh files (ValueError naming the key when one cannot be used)."""
        pr = self.params
        d = pr.dim
        fluid = [Region(f"scene.fluid.{i}", make_shape(r, d, f"scene.fluid.{i}"), f"fluid.{i}",
                        None if r.velocity is None else np.asarray(r.velocity, float)) for i, r in enumerate(pr.fluid)]
        solids = [Region(f"scene.solids.{n}", make_shape(s, d, f"scene.solids.{n}"), n) for n, s in pr.solids.items()]
        walls = pr.walls()
        if walls:  # its inner faces on the lattice: the cell faces next to the domain's last cells
            lo = np.asarray(pr.domain.lo, float)
            hi = lo + inner_cells(lo, pr.domain.hi, pr.spacing) * pr.spacing
            solids.append(Region("scene.tank", TankSlab(lo, hi, walls), "tank"))
        return fluid, solids

    def particles(self, ctx):
        """The classified lattice (built once per run: the velocity scale needs the fluid height)."""
        if self._particles is None:
            pr = self.params
            fluid, solids = self.regions()
            self._particles = build_particles(pr.domain.lo, pr.domain.hi, pr.spacing, self.layers(ctx), fluid, solids,
                                              set(pr.walls()), ctx.re_lap_factor)
            self._solids = {s.name: s.shape for s in solids}
        return self._particles

    def velocity_scale(self, sim) -> float:
        """U = sqrt(2 g H), H the fluid height; ``scene.velocity_scale`` when given; 1 m/s without gravity."""
        if self.params.velocity_scale:
            return float(self.params.velocity_scale)
        g = self.config.fluid.gravity
        return float(np.sqrt(2.0 * g * self.particles(sim).fluid_height)) if g > 0 else 1.0

    def _pressure(self, ctx, geo):
        """(positions, pressures, surface height, text) of the initial state."""
        pr = self.params
        l0, rho, g = pr.spacing, self.config.fluid.density, self.config.fluid.gravity
        nf = geo.n_fluid
        pos = geo.position.copy()
        p = np.zeros(len(pos))
        zi = geo.index[:, -1]
        z0 = geo.lattice.lo[-1]
        cols, col_of = np.unique(geo.index[:nf, :-1], axis=0, return_inverse=True)
        col_of = col_of.reshape(-1)
        top = np.full(len(cols), np.iinfo(np.int64).min)
        np.maximum.at(top, col_of, zi[:nf])
        s_col = z0 + (top + 1) * l0
        if pr.initial_pressure != "hydrostatic" or g <= 0:
            why = "initial_pressure none" if pr.initial_pressure != "hydrostatic" else "no gravity"
            return pos, p, float(s_col.max()), f"p = 0 on the uniform lattice ({why})"
        if top.min() == top.max():
            from mpsframe.kernels.lattice import vertical_compression_table
            from mpsframe.scenes.tanks import _follow_rows

            e, ratio = vertical_compression_table(ctx.kernel, pr.dim, l0, ctx.re_factor)
            yrows, prow, surface = hydrostatic_rows(int(top[0]) + 1, l0, rho, g, ctx.pressure_solver.density_ratio,
                                                    lambda r: np.interp(r, ratio, e))
            pos[:nf, -1] = z0 + yrows[zi[:nf]]
            pos[nf:, -1] = z0 + _follow_rows((zi[nf:] + 0.5) * l0, yrows, l0)
            p[:nf] = prow[zi[:nf]]
            surface = z0 + surface
            p[nf:] = np.maximum(0.0, rho * g * (surface - pos[nf:, -1]))
            return pos, p, float(surface), (f"hydrostatic, one free surface at z = {surface:.6g} m: rows compressed to the "
                                            "solver's n/n0 (the tank scenes' preparation)")
        from scipy.spatial import cKDTree

        p[:nf] = rho * g * (s_col[col_of] - pos[:nf, -1])
        centres = geo.lattice.lo[:-1] + (cols + 0.5) * l0
        _, near = cKDTree(centres).query(pos[nf:, :-1])
        p[nf:] = np.maximum(0.0, rho * g * (s_col[near] - pos[nf:, -1]))
        return pos, p, float(s_col.max()), (f"hydrostatic with several surface heights (z = {s_col.min():.6g} to "
                                            f"{s_col.max():.6g} m): p = rho g (s - z), s the fluid top of the lattice "
                                            "column, on the uncompressed lattice")

    def build(self, ctx):
        pr = self.params
        l0, d = pr.spacing, pr.dim
        geo = self.particles(ctx)
        layers = geo.layers
        nf = geo.n_fluid
        pos, p, surface, pressure_text = self._pressure(ctx, geo)
        parent = geo.parent[nf:]
        state = assemble(pos[:nf], pos[nf:], geo.kind[nf:], np.where(parent >= 0, parent - nf, -1), d)
        state.pressure[:] = p
        state.velocity[:] = geo.velocity
        lo, hi = np.asarray(pr.domain.lo, float), np.asarray(pr.domain.hi, float)
        margin = (layers + 1) * l0
        grid_lo, grid_hi = lo - margin, hi + margin
        grid_hi[-1] = max(hi[-1], surface) + margin
        fluid_lo, fluid_hi = lo - 0.5 * l0, hi + 0.5 * l0
        if "z_max" not in pr.walls():  # the fluid may rise above an open top
            fluid_hi[-1] = lo[-1] + 2.0 * (hi[-1] - lo[-1]) + 10 * l0
        H = geo.fluid_height
        U = ctx.velocity_scale
        lat = geo.lattice
        counts = " x ".join(str(int(n)) for n in lat.i_hi - lat.i_lo)
        rule = "scene.velocity_scale" if pr.velocity_scale else ("sqrt(2 g H)" if self.config.fluid.gravity > 0 else "1 m/s without gravity")
        snapped = lat.lo + lat.n_in * l0  # the domain's upper faces on the lattice (its cells' faces)
        report = {
            "regions": geo.report,
            "lattice": {"lo": lat.box_lo.tolist(), "hi": lat.box_hi.tolist(), "cells": (lat.i_hi - lat.i_lo).tolist(),
                        "wall_layers": layers, "domain_hi": snapped.tolist()},
            "initial_pressure": pressure_text,
            "velocity_scale": f"U = {U:.6g} m/s ({rule}), H = {H:.6g} m",
        }
        box = ", ".join(f"{a} [{lat.box_lo[k]:.6g}, {lat.box_hi[k]:.6g}]" for k, a in enumerate(AXES[d]))
        text = (f"geometry: lattice {counts} cells of {l0:g} m over {box} m, {layers} wall layers; "
                f"{nf} fluid, {len(pos) - nf} wall and ghost particles\n"
                + "".join(f"  the domain ends at {a} = {snapped[k]:.6g} m on the lattice (scene.domain.hi {hi[k]:.6g} m)\n"
                          for k, a in enumerate(AXES[d]) if abs(snapped[k] - hi[k]) > 1e-9 * l0)
                + report_text(geo.report, d)
                + f"\n  initial pressure: {pressure_text}\n  velocity scale: {report['velocity_scale']}")
        info = {"solids": dict(self._solids), "geometry_report": report, "water_depth": H, "surface": surface}
        return SceneLayout(state, grid_lo, grid_hi, fluid_lo, fluid_hi, U, H, boundaries=["wall"], probes=[],
                           info=info, sortable=True, report=text)
