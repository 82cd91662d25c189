"""The ``force`` probe: the force and moment of the fluid on a solid, as a time series."""

from __future__ import annotations

from typing import Optional

import numpy as np
from pydantic import Field

from mpsframe.components import Params
from mpsframe.errors import ConfigError
from mpsframe.neighbors import build_neighbor_list
from mpsframe.operators.generate import load_loops
from mpsframe.probes.sensors import LOOPS, Sensor, SensorParams
from mpsframe.state import FLUID, GHOST, WALL
from mpsframe.variables import series

#: the solid of a scene that publishes none: every wall and ghost particle
ALL_WALLS = "tank"


class Box(Params):
    lo: list[float] = Field(..., description="lower corner [m]")
    hi: list[float] = Field(..., description="upper corner [m]")


class ForceParams(SensorParams):
    solid: str = Field(..., description="the solid: a name of the scene's solids (layout.info['solids']); "
                                        "'tank' (every wall and ghost particle) when the scene publishes none")
    within: Optional[Box] = Field(None, description="take only the solid's particles inside this box, {lo: [...], hi: [...]} [m] "
                                                    "(e.g. one wall of a tank)")
    reference_point: Optional[list[float]] = Field(None, description="point the moment is taken about [m]; default the origin")


class ForceSensor(Sensor):
    """Force [N; N m-1 in 2D] and moment [N m; N m m-1 in 2D] of the fluid on a solid.

    The body is the solid's boundary particles: those of kind wall or ghost
    inside the shape the scene publishes (``layout.info["solids"][solid]``,
    ``shape.signed_distance(x) < 0`` inside) and inside the ``within`` box. A
    scene that publishes no solids (the tanks) has one solid, ``tank``: every
    wall and ghost particle. The body is chosen at set-up.

    The force on body particle i is the reaction to the pair forces that the
    fluid particles j feel from it, in the momentum-conserving pair (symmetric)
    form of the MPS gradient and the MPS Laplacian (Koshizuka & Oka 1996, Nucl.
    Sci. Eng. 123:421; the pair form of the pressure gradient as in the
    CMPS method of Khayyer & Gotoh 2008, Coast. Eng. 55:236)::

        f_p,i = sum_j V0 (d / n0) (p_i + p_j) (r_i - r_j) / |r_i - r_j|**2 w(|r_ij|, re)
        f_v,i = sum_j mu V0 (2 d / (lambda n0_lap)) (u_j - u_i) w(|r_ij|, re_lap)

    with V0 = l0**d the volume of a particle (per unit width in 2D), n0 and
    n0_lap the reference number densities of the gradient radius re and the
    Laplacian radius re_lap, lambda the Laplacian constant, mu the viscosity
    model's reference (high-shear) dynamic viscosity, u_i the body particle's
    velocity (a wall function's viscous wall velocity where one is published)
    and u_j the fluid's. Each pair term is antisymmetric in (i, j), so the sum
    over the body, F = sum_i (f_p,i + f_v,i), is exactly what the fluid's
    momentum balance in that form carries across the body's surface. The
    viscous part uses u_i itself (a viscosity model that extrapolates the wall
    velocity for no-slip sees a larger shear) and no eddy viscosity.

    The moment about the reference point r_ref is M = sum_i (r_i - r_ref) x f_i:
    in 3D a vector (x, y, z); in 2D the scalar M = dx f_y - dy f_x, positive
    counter-clockwise in the (x, y) plane with y up (the component along
    e_x x e_y, out of the plane). Read as the x-z plane of a 3D frame (vertical
    z, spanwise y), it is minus the moment about +y.

    Variables over ``{label}_time``: ``{label}_force``, ``{label}_pressure_force``
    and ``{label}_viscous_force`` (time, dim); ``{label}_moment`` (time) in 2D,
    (time, dim) in 3D.
    """

    name = "force"
    Params = ForceParams
    reads = ("position", "velocity", "pressure")
    #: the force of the default dam break on the right wall of its tank
    example_config = {"scene": {"name": "dam_break", "spacing": 0.05715 / 10},
                      "probes": [{"name": "force", "label": "right_wall", "solid": "tank", "every": 0.0,
                                  "within": {"lo": [0.39, -0.1], "hi": [0.5, 0.3]}}]}

    def setup(self, sim) -> None:
        super().setup(sim)
        pr, d, st = self.params, sim.dim, sim.state
        solids = sim.layout.info.get("solids")
        body = (st.kind == WALL) | (st.kind == GHOST)
        if solids is None:
            if pr.solid != ALL_WALLS:
                raise ConfigError(f"{self.key}.solid: given {pr.solid!r}; this scene publishes no solids: allowed "
                                  f"{ALL_WALLS!r} (every wall and ghost particle)")
        else:
            if pr.solid not in solids:
                raise ConfigError(f"{self.key}.solid: given {pr.solid!r}; the scene's solids: {', '.join(map(repr, solids))}")
            inside = np.zeros(st.capacity, bool)
            inside[body] = np.asarray(solids[pr.solid].signed_distance(st.position[body])) < 0
            body &= inside
        if pr.within is not None:
            for key in ("lo", "hi"):
                if len(getattr(pr.within, key)) != d:
                    raise ConfigError(f"{self.key}.within.{key}: given {getattr(pr.within, key)}; expected {d} "
                                      f"coordinates (scene.dim {d})")
            lo, hi = np.array(pr.within.lo, float), np.array(pr.within.hi, float)
            body &= ((st.position >= lo) & (st.position <= hi)).all(axis=1)
        self.body = np.nonzero(body)[0]
        if not len(self.body):
            where = f" inside {self.key}.within" if pr.within is not None else ""
            raise ConfigError(f"{self.key}.solid: given {pr.solid!r}; no wall or ghost particle of it lies{where}")
        ref = pr.reference_point
        if ref is not None and len(ref) != d:
            raise ConfigError(f"{self.key}.reference_point: given {ref}; expected {d} coordinates (scene.dim {d})")
        self.reference = np.zeros(d) if ref is None else np.array(ref, float)
        v0 = sim.l0 ** d
        mu = sim.viscosity.reference_viscosity()
        self.cp = v0 * d / sim.n0
        self.cv = mu * v0 * 2.0 * d / (sim.lam * sim.n0_lap)
        self.loops = load_loops(LOOPS, sim.kernel)
        self.units = ("N m-1", "N m m-1") if d == 2 else ("N", "N m")

    def series_variables(self, sim):
        force, moment = self.units
        t, vec = self.time_dim, {"dims": ("dim",), "sizes": {"dim": sim.dim}}
        what = f"of the fluid on {self.params.solid}" + (" (per unit width)" if sim.dim == 2 else "")
        out = [series(f"{self.label}_force", force, f"force {what}", t, **vec),
               series(f"{self.label}_pressure_force", force, f"pressure force {what}", t, **vec),
               series(f"{self.label}_viscous_force", force, f"viscous force {what}", t, **vec)]
        about = "counter-clockwise in the x-y plane" if sim.dim == 2 else "vector"
        out.append(series(f"{self.label}_moment", moment, f"moment {what} about the reference point ({about})", t,
                          **(vec if sim.dim == 3 else {}), reference_point=self.reference.tolist()))
        return out

    def measure(self, sim) -> dict:
        st = sim.state
        n, d = st.capacity, sim.dim
        radius = max(sim.re, sim.re_lap)
        mask = np.zeros(n, bool)
        mask[self.body] = True
        query = mask.copy()
        # the fluid near the body's bounding box (along the axes that are not periodic)
        fl = sim.fluid_idx
        bpos = st.position[self.body]
        fixed = sim.period <= 0
        lo, hi = bpos.min(axis=0)[fixed] - radius, bpos.max(axis=0)[fixed] + radius
        fpos = st.position[fl][:, fixed]
        mask[fl[((fpos >= lo) & (fpos <= hi)).all(axis=1)]] = True
        nl = build_neighbor_list(st.position, mask, radius, sim.layout.grid_lo, sim.layout.grid_hi, sim.period, query)
        wall_vel = sim.couplings.viscous_wall_velocity
        body_vel = np.ascontiguousarray((st.velocity if wall_vel is None else wall_vel)[self.body])
        fp, fv = np.zeros((len(self.body), d)), np.zeros((len(self.body), d))
        self.loops.body_forces(st.position, st.velocity, st.pressure, st.kind, FLUID, self.body, nl.start, nl.index,
                               sim.re, sim.re_lap, self.cp, self.cv, body_vel, sim.period, fp, fv)
        f = fp + fv
        arm = st.position[self.body] - self.reference
        moment = arm[:, 0] * f[:, 1] - arm[:, 1] * f[:, 0] if d == 2 else np.cross(arm, f)
        return {f"{self.label}_force": f.sum(axis=0), f"{self.label}_pressure_force": fp.sum(axis=0),
                f"{self.label}_viscous_force": fv.sum(axis=0), f"{self.label}_moment": moment.sum(axis=0)}
