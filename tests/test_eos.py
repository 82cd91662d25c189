"""The WC-MPS equation of state (pressure/eos.py): Tait pressure, clipping, free surface."""

import numpy as np
import pytest

from mpsframe.pressure.eos import tait_pressure

RHO, C0, GAMMA, BETA, N0 = 1000.0, 20.0, 7.0, 0.96, 10.0


def _p(n, asym=None, clip=True, p_surface=0.0, asym_max=0.2):
    n = np.asarray(n, float)
    asym = np.zeros_like(n) if asym is None else np.asarray(asym, float)
    out = np.full(len(n), np.nan)
    tait_pressure(n, asym, asym_max, np.arange(len(n)), N0, RHO, C0, GAMMA, BETA, clip, p_surface, out)
    return out


def test_tait_pressure_of_compression():
    """p = (rho c0^2/gamma) [(n/n0)^gamma - 1] (seed eq. 3.16)."""
    n = np.array([10.0, 10.1, 10.5])
    expect = RHO * C0**2 / GAMMA * ((n / N0) ** GAMMA - 1.0)
    np.testing.assert_allclose(_p(n), expect, rtol=1e-14)


def test_negative_pressure_clipped_or_kept():
    n = [9.8]  # above beta n0 = 9.6, below n0: a small expansion
    assert _p(n)[0] == 0.0
    assert _p(n, clip=False)[0] == pytest.approx(RHO * C0**2 / GAMMA * (0.98**GAMMA - 1.0))


@pytest.mark.parametrize("p_surface", [0.0, 49.05])
def test_free_surface_particles_take_the_surface_pressure(p_surface):
    """n < beta n0, or n < n0 with an asymmetric neighbourhood: p = p_surface
    (pressure.surface_depth: rho |g| surface_depth l0; 0 by default). A compressed
    particle with an asymmetric neighbourhood (beside a wall) keeps its Tait pressure;
    clipping raises negative pressures to p_surface."""
    out = _p([9.0, 9.9, 10.2, 9.9], asym=[0.0, 0.5, 0.5, 0.1], p_surface=p_surface)
    assert out[0] == p_surface and out[1] == p_surface
    assert out[2] == pytest.approx(RHO * C0**2 / GAMMA * (1.02**GAMMA - 1.0))
    assert out[3] == p_surface  # interior, slightly expanded: clipped to the surface level


def test_surface_depth_sets_rho_g_depth(tmp_path):
    """The solver's surface pressure is rho |g| surface_depth l0 (0.5: half a spacing of water)."""
    from tests.conftest import run

    res, ds = run({"pressure.surface_depth": 0.5, "scene.spacing": 0.02, "time.end": 0.004, "output.every": 0.002,
                   "output.variables": ["position", "pressure", "number_density", "kind"]}, tmp_path,
                  config=__import__("pathlib").Path(__file__).resolve().parents[1] / "configs" / "hydrostatic.yaml")
    p = ds.pressure.isel(time=-1).values
    kind = ds.kind.isel(time=-1).values if "time" in ds.kind.dims else ds.kind.values
    fluid = p[kind == 0]
    assert np.isclose(fluid.min(), 1000 * 9.81 * 0.5 * 0.02)
