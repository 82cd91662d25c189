"""Cell-linked neighbour list against brute force."""

import numpy as np
import pytest

from mpsframe.neighbors import brute_force_neighbors, build_neighbor_list


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("reach", [1, 2, 3])
def test_cell_list_matches_brute_force(dim, periodic, reach):
    rng = np.random.default_rng(1)
    n = 400 if dim == 2 else 600
    box = np.array([1.0] * dim)
    pos = rng.random((n, dim)) * box
    active = rng.random(n) > 0.1
    radius = 0.13
    period = np.zeros(dim)
    if periodic:
        period[0] = box[0]
    nl = build_neighbor_list(pos, active, radius, np.zeros(dim), box, period, short_radius=0.07, reach=reach)
    ref = brute_force_neighbors(pos, active, radius, period)
    for i in range(n):
        got = np.sort(nl.index[nl.start[i]:nl.start[i + 1]])
        assert np.array_equal(got, ref[i]), i


@pytest.mark.parametrize("reach", [1, 2, 3])
def test_shortest_periodic_axis_visits_no_cell_twice(reach):
    """A period of exactly 3 search radii: with cells of side radius / reach the wrapped
    neighbourhood must still list every pair once (no duplicates from a cell seen twice)."""
    rng = np.random.default_rng(5)
    radius = 0.1
    box = np.array([3 * radius, 1.0])
    pos = rng.random((300, 2)) * box
    period = np.array([box[0], 0.0])
    nl = build_neighbor_list(pos, np.ones(300, bool), radius, np.zeros(2), box, period, reach=reach)
    ref = brute_force_neighbors(pos, np.ones(300, bool), radius, period)
    for i in range(300):
        row = nl.index[nl.start[i]:nl.start[i + 1]]
        assert len(set(row.tolist())) == row.size
        assert np.array_equal(np.sort(row), ref[i]), i


def test_particles_outside_grid_are_still_found():
    pos = np.array([[0.0, 0.0], [0.05, 0.0], [5.0, 5.0], [5.05, 5.0]])
    nl = build_neighbor_list(pos, np.ones(4, bool), 0.1, np.zeros(2), np.ones(2))
    assert sorted(nl.index[nl.start[2]:nl.start[3]]) == [3]
    assert sorted(nl.index[nl.start[0]:nl.start[1]]) == [1]


def test_short_periodic_axis_is_an_error():
    with pytest.raises(ValueError, match="periodic length"):
        build_neighbor_list(np.zeros((2, 2)), np.ones(2, bool), 0.4, np.zeros(2), np.ones(2), np.array([1.0, 0.0]))


def test_short_radius_neighbours_come_first():
    rng = np.random.default_rng(3)
    pos = rng.random((300, 2))
    nl = build_neighbor_list(pos, np.ones(300, bool), 0.15, np.zeros(2), np.ones(2), short_radius=0.08)
    for i in range(300):
        row = nl.index[nl.start[i]:nl.start[i + 1]]
        r = np.linalg.norm(pos[row] - pos[i], axis=1)
        k = nl.short_end[i] - nl.start[i]
        assert np.all(r[:k] < 0.08) and np.all(r[k:] >= 0.08)
