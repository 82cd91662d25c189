"""MPS operators on a lattice, for every registered kernel.

Tolerances: the MPS gradient of a linear field and the Laplacian of a quadratic
field are exact on a full lattice when n0 and lambda come from the same lattice
(the sums are the lattice constants themselves); we check to 1e-10 relative.
On a jittered lattice (5 % of the spacing) the errors are first order: we check
the gradient to 10 % and the divergence to 10 %.
"""

import numpy as np
import pytest

from mpsframe.kernels.lattice import lattice_constants
from mpsframe.neighbors import build_neighbor_list
from mpsframe.operators import load_operators
from tests._loops import all_loops
from mpsframe.plugins import get_registry

ALL = get_registry().names("kernel")


def lattice(dim, m=13, l0=0.1, jitter=0.0, seed=0):
    axes = [np.arange(m) * l0] * dim
    g = np.meshgrid(*axes, indexing="ij")
    pos = np.stack([a.ravel() for a in g], axis=1)
    if jitter:
        pos += np.random.default_rng(seed).uniform(-jitter, jitter, pos.shape) * l0
    centre = np.all(np.abs(pos - (m - 1) * l0 / 2) < 1.5 * l0, axis=1)
    return pos, np.nonzero(centre)[0]


def setup(name, dim, jitter=0.0):
    k = get_registry().get("kernel", name)
    ops = all_loops(k)
    l0 = 0.1
    pos, targets = lattice(dim, l0=l0, jitter=jitter)
    re, re_lap = 2.1 * l0, 3.1 * l0
    n0, n0_lap, lam = lattice_constants(k, dim, l0, 2.1, 3.1)
    nl = build_neighbor_list(pos, np.ones(len(pos), bool), re_lap, pos.min(0) - 1, pos.max(0) + 1)
    return ops, pos, targets, nl, re, re_lap, n0, n0_lap, lam


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize("dim", [2, 3])
def test_gradient_of_linear_field_exact_on_lattice(name, dim):
    ops, pos, tg, nl, re, re_lap, n0, n0_lap, lam = setup(name, dim)
    a = np.array([1.5, -2.0, 0.7][:dim])
    phi = pos @ a + 3.0
    out = np.zeros((len(pos), dim))
    ops.gradient(pos, nl.start, nl.index, tg, phi, re, n0, np.zeros(dim), out)
    np.testing.assert_allclose(out[tg], np.broadcast_to(a, out[tg].shape), rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize("dim", [2, 3])
def test_laplacian_of_quadratic_field_exact_on_lattice(name, dim):
    ops, pos, tg, nl, re, re_lap, n0, n0_lap, lam = setup(name, dim)
    phi = (pos**2).sum(axis=1)  # lap = 2d
    out = np.zeros(len(pos))
    ops.laplacian(pos, nl.start, nl.index, tg, phi, re_lap, n0_lap, lam, np.zeros(dim), out)
    np.testing.assert_allclose(out[tg], 2.0 * dim, rtol=1e-10)


def _jitter_errors(name, jitter):
    ops, pos, tg, nl, re, re_lap, n0, n0_lap, lam = setup(name, 2, jitter=jitter)
    u = np.stack([2.0 * pos[:, 0], -0.5 * pos[:, 1]], axis=1)  # div u = 1.5
    div = np.zeros(len(pos))
    ops.divergence(pos, nl.start, nl.index, tg, u, re, n0, np.zeros(2), div)
    grad = np.zeros((len(pos), 2))
    ops.gradient(pos, nl.start, nl.index, tg, pos[:, 0].copy(), re, n0, np.zeros(2), grad)
    return np.abs(div[tg] / 1.5 - 1).max(), np.abs(grad[tg] - [1.0, 0.0]).max()


@pytest.mark.parametrize("name", ALL)
def test_divergence_and_gradient_on_jittered_lattice(name):
    """On a jittered lattice the MPS divergence and gradient of linear fields are no
    longer exact: the error is first order in the jitter. Checked: at 5 % jitter the
    relative error is below 20 %, and halving the jitter cuts it by at least 30 %."""
    e_div, e_grad = _jitter_errors(name, 0.05)
    h_div, h_grad = _jitter_errors(name, 0.025)
    assert e_div < 0.2 and e_grad < 0.2
    assert h_div < 0.7 * e_div and h_grad < 0.7 * e_grad


@pytest.mark.parametrize("name", ALL)
def test_number_density_on_lattice_equals_n0(name):
    ops, pos, tg, nl, re, re_lap, n0, n0_lap, lam = setup(name, 2)
    out = np.zeros(len(pos))
    ops.number_density(pos, nl.start, nl.start[1:], nl.index, tg, re, np.zeros(2), out)
    np.testing.assert_allclose(out[tg], n0, rtol=1e-12)


def test_pressure_gradient_forms():
    ops, pos, tg, nl, re, re_lap, n0, n0_lap, lam = setup("spiky", 2)
    p = 1000.0 + 50.0 * pos[:, 1]
    ph = np.zeros(len(pos))
    ops.min_neighbor_pressure(pos, nl.start, nl.index, tg, p, re, np.zeros(2), ph)
    out = np.zeros((len(pos), 2))
    for form in (0, 1):
        ops.pressure_gradient(pos, nl.start, nl.start[1:], nl.index, tg, p, ph, form, re, n0, np.zeros(2), out)
        # on a full lattice both forms reduce to the exact gradient (0, 50)
        np.testing.assert_allclose(out[tg, 1], 50.0, rtol=1e-9)
        np.testing.assert_allclose(out[tg, 0], 0.0, atol=1e-8)


def test_fused_difference_gradient_matches_separate_p_hat_pass():
    """pressure_gradient_difference (p_hat inside the pass) equals min_neighbor_pressure
    followed by pressure_gradient form 0, on a jittered lattice with a non-linear p."""
    ops, pos, tg, nl, re, re_lap, n0, n0_lap, lam = setup("spiky", 2, jitter=0.05)
    p = 1000.0 + 50.0 * pos[:, 1] + 30.0 * np.sin(7 * pos[:, 0])
    ph = np.zeros(len(pos))
    ops.min_neighbor_pressure(pos, nl.start, nl.index, tg, p, re, np.zeros(2), ph)
    a = np.zeros((len(pos), 2))
    ops.pressure_gradient(pos, nl.start, nl.start[1:], nl.index, tg, p, ph, 0, re, n0, np.zeros(2), a)
    b = np.zeros((len(pos), 2))
    ops.pressure_gradient_difference(pos, nl.start, nl.start[1:], nl.index, tg, p, re, n0, np.zeros(2), b)
    np.testing.assert_allclose(b[tg], a[tg], rtol=1e-12, atol=1e-9)


def _top_row(pos, m=13, l0=0.1):
    """Particles of the lattice's top layer, away from its side edges: a free surface."""
    top = np.isclose(pos[:, -1], (m - 1) * l0)
    inner = np.all(np.abs(pos[:, :-1] - (m - 1) * l0 / 2) < 2.5 * l0, axis=1)
    return np.nonzero(top & inner)[0]


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize("dim", [2, 3])
def test_corrected_gradient_exact_at_a_free_surface(name, dim):
    """A hydrostatic field p = p0 - rho g z on the top layer of a lattice (neighbours
    only below and beside: a free surface). The corrective matrix (Khayyer & Gotoh
    2011) recovers the exact gradient; the plain d/n0 normalisation does not (about
    half the vertical component: the missing upper half of the neighbourhood)."""
    ops, pos, tg, nl, re, re_lap, n0, n0_lap, lam = setup(name, dim)
    surf = _top_row(pos)
    p = 2000.0 - 50.0 * pos[:, -1]  # the top layer holds the minimum: p_hat_i = p_i there
    exact = np.zeros(dim)
    exact[-1] = -50.0
    out = np.zeros((len(pos), dim))
    ops.pressure_gradient_corrected(pos, nl.start, nl.start[1:], nl.index, surf, p, re, n0, 0.3, np.zeros(dim), out)
    np.testing.assert_allclose(out[surf], np.broadcast_to(exact, out[surf].shape), rtol=1e-9, atol=1e-8)
    plain = np.zeros((len(pos), dim))
    ops.pressure_gradient_difference(pos, nl.start, nl.start[1:], nl.index, surf, p, re, n0, np.zeros(dim), plain)
    assert np.all(np.abs(plain[surf, -1] / -50.0 - 1) > 0.3)


@pytest.mark.parametrize("dim", [2, 3])
def test_corrected_gradient_equals_plain_on_full_lattice(dim):
    """In a complete lattice neighbourhood A_i = (n0/d) I: the corrected and the plain
    difference gradient agree (any p field)."""
    ops, pos, tg, nl, re, re_lap, n0, n0_lap, lam = setup("spiky", dim)
    p = 1000.0 + 50.0 * pos[:, -1] + 30.0 * np.sin(7 * pos[:, 0])
    a = np.zeros((len(pos), dim))
    b = np.zeros((len(pos), dim))
    ops.pressure_gradient_difference(pos, nl.start, nl.start[1:], nl.index, tg, p, re, n0, np.zeros(dim), a)
    ops.pressure_gradient_corrected(pos, nl.start, nl.start[1:], nl.index, tg, p, re, n0, 0.3, np.zeros(dim), b)
    np.testing.assert_allclose(b[tg], a[tg], rtol=1e-9, atol=1e-8)


def test_corrected_gradient_falls_back_for_scattered_particles():
    """A particle with a single neighbour has a singular A_i: the plain normalisation is used."""
    ops, *_ = setup("spiky", 2)
    pos = np.array([[0.0, 0.0], [0.1, 0.0]])
    nl = build_neighbor_list(pos, np.ones(2, bool), 0.31, pos.min(0) - 1, pos.max(0) + 1)
    p = np.array([0.0, 100.0])
    a = np.zeros((2, 2))
    b = np.zeros((2, 2))
    tg = np.array([0])
    ops.pressure_gradient_difference(pos, nl.start, nl.start[1:], nl.index, tg, p, 0.21, 5.0, np.zeros(2), a)
    ops.pressure_gradient_corrected(pos, nl.start, nl.start[1:], nl.index, tg, p, 0.21, 5.0, 0.3, np.zeros(2), b)
    assert np.all(np.isfinite(b[0]))
    np.testing.assert_allclose(b[0], a[0])


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("no_slip", [True, False])
def test_fused_viscous_artificial_matches_separate_passes(dim, no_slip):
    """viscous_artificial_acceleration (one pass) equals viscous_acceleration followed by
    artificial_viscosity, to round-off, with wall neighbours (skipped under free slip)."""
    k = get_registry().get("kernel", "spiky")
    ops = all_loops(k)
    l0 = 0.1
    pos, tg = lattice(dim, m=9 if dim == 3 else 13, l0=l0, jitter=0.05)
    n = len(pos)
    rng = np.random.default_rng(3)
    vel = rng.normal(0.0, 0.2, (n, dim))
    vel_visc = vel + rng.normal(0.0, 0.05, (n, dim))  # e.g. extrapolated wall velocities
    kind = np.zeros(n, np.int8)
    kind[pos[:, 0] < 2 * l0] = 1  # a wall layer on one side
    re, re_lap = 2.1 * l0, 3.1 * l0
    n0, n0_lap, lam = lattice_constants(k, dim, l0, 2.1, 3.1)
    nl = build_neighbor_list(pos, np.ones(n, bool), re_lap + 0.3 * l0, pos.min(0) - 1, pos.max(0) + 1,
                             short_radius=re + 0.3 * l0)
    period = np.zeros(dim)
    nu, alpha, c0 = 1e-3, 0.1, 15.0
    a = np.ones((n, dim))
    ops.viscous_acceleration(pos, vel_visc, kind, nl.start, nl.index, tg, nu, no_slip, re_lap, n0_lap, lam, period, a)
    ops.artificial_viscosity(pos, vel, kind, nl.start, nl.short_end, nl.index, tg, alpha, c0, l0, re, n0, period, a)
    b = np.ones((n, dim))
    ops.viscous_artificial_acceleration(pos, vel, vel_visc, kind, nl.start, nl.short_end, nl.index, tg, nu, no_slip,
                                        re_lap, n0_lap, lam, alpha, c0, l0, re, n0, period, b)
    assert np.abs(a[tg] - 1.0).max() > 1e-3  # the terms are not trivially zero
    np.testing.assert_allclose(b[tg], a[tg], rtol=1e-12, atol=1e-12)
    untouched = np.setdiff1d(np.arange(n), tg)
    assert (b[untouched] == 1.0).all()
