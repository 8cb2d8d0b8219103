"""Neighbour search and mirror ghosts: cell lists against brute force, Verlet reuse, ghost sets,
the ghost pressure under a lateral body force and the reflection of wall crossings."""

import numpy as np
import pytest

from campaign.sph.neighbours import NeighbourLists, points_with_ghosts, brute_force_lists, candidate_lists
from campaign.sph.walls import build_ghosts, fill_extended, reflect_crossings

L, HT = 1.0, 1.0


def as_sets(start, nbr):
    return [set(nbr[start[i]:start[i + 1]].tolist()) for i in range(start.size - 1)]


def random_fluid(n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.0, L, n), rng.uniform(0.0, 0.4, n)


def ghost_points(x, y, reach):
    nl = NeighbourLists(L, HT, reach, 0.0)
    nl.rebuild(x, y)
    return nl, *points_with_ghosts(x, y, nl.parent, nl.mx, nl.my, L, HT)


def test_cell_lists_match_brute_force():
    x, y = random_fluid(1500, 1)
    radius = 0.05
    _, X, Y = ghost_points(x, y, radius)
    start, nbr = candidate_lists(X, Y, x.size, radius, -radius, -radius, int(1.1 / radius) + 1, int(1.1 / radius) + 1)
    bstart, bnbr = brute_force_lists(X, Y, x.size, radius)
    assert as_sets(start, nbr) == as_sets(bstart, bnbr)
    assert nbr.size > 10 * x.size  # not an empty comparison


def test_verlet_reuse_keeps_every_pair_until_rebuild():
    x, y = random_fluid(800, 2)
    support, skin = 0.05, 0.01
    nl = NeighbourLists(L, HT, support, skin)
    assert nl.update(x, y)
    rng = np.random.default_rng(3)
    step = rng.normal(size=(2, x.size))
    step *= 0.49 * skin / np.hypot(step[0], step[1]).max()
    x2 = np.clip(x + step[0], 1e-6, L - 1e-6)
    y2 = np.clip(y + step[1], 1e-6, HT - 1e-6)
    assert not nl.update(x2, y2)  # displacement < skin/2: reused
    fresh = NeighbourLists(L, HT, support, 0.0)
    fresh.rebuild(x2, y2)
    Xf, Yf = points_with_ghosts(x2, y2, fresh.parent, fresh.mx, fresh.my, L, HT)
    truth = as_sets(*brute_force_lists(Xf, Yf, x2.size, support))
    def keyed(sets, nlist):
        n = x.size
        out = []
        for s in sets:
            out.append({j if j < n else (int(nlist.parent[j - n]), int(nlist.mx[j - n]), int(nlist.my[j - n])) for j in s})
        return out

    kept = keyed(as_sets(nl.start, nl.nbr), nl)
    true_keyed = keyed(truth, fresh)
    for i in range(x.size):
        assert true_keyed[i] <= kept[i]
    assert nl.update(x2 + 0.6 * skin, y2)  # beyond skin/2: rebuilt


def test_ghost_sets_near_walls_and_corners():
    reach = 0.04
    x = np.array([0.5, 0.01, 0.99, 0.01, 0.5, 0.995])
    y = np.array([0.2, 0.2, 0.2, 0.01, 0.01, 0.99])
    parent, mx, my = build_ghosts(x, y, L, HT, reach)
    per_parent = np.bincount(parent, minlength=x.size)
    # interior: none; side walls: one; bottom-left corner: three; bottom: one; top-right corner: three
    assert per_parent.tolist() == [0, 1, 1, 3, 1, 3]
    corner = parent == 3
    assert sorted(zip(mx[corner].tolist(), my[corner].tolist())) == [(0, 1), (1, 0), (1, 1)]


def test_wall_crossings_are_mirrored_back_and_deep_ones_left_for_the_failure_scan():
    depth = 0.005
    # inside; through the left, right, bottom and roof; through a corner; too deep beyond the left
    x = np.array([0.5, -0.001, 1.002, 0.3, 0.7, -0.003, -0.006])
    y = np.array([0.2, 0.20, 0.30, -0.004, 1.001, -0.002, 0.2])
    u = np.array([0.1, -0.5, 0.4, 0.2, -0.1, -0.3, -2.0])
    v = np.array([0.1, 0.2, -0.1, -0.6, 0.7, -0.2, 0.0])
    x0, y0, u0, v0 = x.copy(), y.copy(), u.copy(), v.copy()
    flipped = np.full(x.size, -1, np.int8)
    assert reflect_crossings(x, y, u, v, L, HT, depth, flipped) == 5
    assert flipped.tolist() == [0, 1, 1, 2, 2, 3, 0]
    np.testing.assert_array_equal(x, [0.5, 0.001, 2 * L - 1.002, 0.3, 0.7, 0.003, -0.006])
    np.testing.assert_array_equal(y, [0.2, 0.20, 0.30, 0.004, 2 * HT - 1.001, 0.002, 0.2])
    sx = np.where(flipped & 1, -1.0, 1.0)
    sy = np.where(flipped & 2, -1.0, 1.0)
    np.testing.assert_array_equal(u, sx * u0)  # the normal velocity reverses, the tangential one stays
    np.testing.assert_array_equal(v, sy * v0)
    # the reflected particle sits where its ghost was: the extended field is the same
    assert x[1] == -x0[1] and y[1] == y0[1]


@pytest.mark.parametrize("fx", [0.0, 0.7, -1.3])
def test_mirror_ghost_pressure_under_lateral_force(fx):
    """Ghost density rho_f exp(f.(r_g - r_f)/c0^2): the exact hydrostatic integral of the linear EOS,
    so p_g - p_f = rho_f f.(r_g - r_f) to first order (docs/solver.md 12.1), f_x included."""
    rng = np.random.default_rng(4)
    n = 300
    x, y = rng.uniform(0, L, n), rng.uniform(0, 0.35, n)
    rho = 1000.0 + rng.uniform(0, 5, n)
    mass = rho * 1e-4
    fy = -9.81
    c0, rho0 = 20.0, 1000.0
    parent, mx, my = build_ghosts(x, y, L, HT, 0.05)
    nt = n + parent.size
    arrays = [np.empty(nt) for _ in range(9)]
    z = np.zeros(n)
    fill_extended(x, y, z, z, rho, mass, parent, mx, my, L, HT, fx, fy, c0, rho0, *arrays)
    X, Y, U, V, UN, VN, RHO, P, VOL = arrays
    g = np.arange(n, nt)
    p = parent
    work = fx * (X[g] - x[p]) + fy * (Y[g] - y[p])  # f.(r_g - r_f), m^2/s^2
    np.testing.assert_allclose(RHO[g], rho[p] * np.exp(work / c0**2), rtol=1e-14)
    np.testing.assert_allclose(P[g], c0**2 * (RHO[g] - rho0), rtol=1e-12)
    linear = P[p] + rho[p] * work
    second_order = rho[p] * work**2 / (2 * c0**2)
    np.testing.assert_allclose(P[g] - linear, second_order, rtol=1e-3, atol=1e-9)
    assert np.abs(work).max() > 0.1
    np.testing.assert_allclose(VOL[g], mass[p] / rho[p], rtol=1e-15)
    # mirrored positions: on the other side of the wall, at the same distance
    left = (mx == 1) & (my == 0)
    np.testing.assert_allclose(X[g][left], -x[p][left])
    bottom = (my == 1) & (mx == 0)
    np.testing.assert_allclose(Y[g][bottom], -y[p][bottom])
