"""Geodesic fields against straight-line bounds and hand-solved layouts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from t2nav.worlds.geodesic import GeodesicMap

CELL = 0.05


def _grid(h, w):
    rc = np.indices((h, w))
    return (rc[1] + 0.5) * CELL, (rc[0] + 0.5) * CELL  # x, z of cell centres


def _l_corridor(width_m):
    """Arms x in [0, 5] x z in [0, width] and x in [5 - width, 5] x z in [0, 5]."""
    x, z = _grid(100, 100)
    free = ((x < 5.0) & (z < width_m)) | ((x > 5.0 - width_m) & (x < 5.0) & (z < 5.0))
    return GeodesicMap(free, (0.0, 0.0), CELL)


def test_wide_l_corridor_matches_hand_solution():
    # The shortest path from (0.5, 0.5) to (4.5, 4.5) bends round the inner corner (4, 1):
    # |(0.5, 0.5) - (4, 1)| + |(4, 1) - (4.5, 4.5)| = 2 sqrt(12.5) = 7.0711 m.
    g = _l_corridor(1.0)
    exact = 2.0 * math.sqrt(12.5)
    d = g.distance_between([0.5, 0.5], [4.5, 4.5])
    euclid = math.hypot(4.0, 4.0)
    assert d > euclid + 1.0  # the wall forces a detour
    # 16-connected grid paths are at most 2.75% long, plus a cell or two at the corner
    assert exact - 2 * CELL <= d <= exact * 1.0275 + 2 * CELL


def test_one_cell_l_corridor_is_exact_manhattan():
    # A corridor one cell wide admits no diagonal or knight move: the path is the centre line.
    free = np.zeros((60, 60), bool)
    free[5, 5:50] = True  # along x at z row 5
    free[5:40, 49] = True  # along z at x col 49
    g = GeodesicMap(free, (0.0, 0.0), CELL)
    a, b = g.to_xz(np.array([5, 5])), g.to_xz(np.array([39, 49]))
    assert g.distance_between(a, b) == pytest.approx((44 + 34) * CELL, abs=1e-9)
    path = g.path([b], a)
    assert np.allclose(path[0], a) and np.allclose(path[-1], b)
    assert len(path) == 44 + 34 + 1


def test_open_space_within_documented_bias():
    g = GeodesicMap(np.ones((200, 200), bool), (0.0, 0.0), CELL)
    c = g.to_xz(np.array([100, 100]))
    f = g.field_to([c])
    worst = 0.0
    for ang in np.linspace(0.0, 2 * math.pi, 97):
        p = g.snap(c + 3.7 * np.array([math.cos(ang), math.sin(ang)]))
        e = float(np.linalg.norm(p - c))
        d = g.distance(f, p)
        assert d >= e - 1e-9
        worst = max(worst, d / e - 1.0)
    assert 0.01 < worst <= 0.0275
    # axis-aligned and 45-degree straight lines are exact
    assert g.distance(f, c + [2.0, 0.0]) == pytest.approx(2.0)
    assert g.distance(f, c + [1.5, 1.5]) == pytest.approx(1.5 * math.sqrt(2))


def test_straight_line_lower_bound_with_obstacles():
    rng = np.random.default_rng(3)
    free = np.ones((120, 120), bool)
    for _ in range(25):
        r, c = rng.integers(0, 110, 2)
        free[r : r + rng.integers(3, 15), c : c + rng.integers(3, 15)] = False
    g = GeodesicMap(free, (1.0, -2.0), CELL)
    cells = np.argwhere(free)
    src = g.to_xz(cells[rng.integers(len(cells))])
    f = g.field_to([src])
    for rc in cells[rng.integers(len(cells), size=200)]:
        d = f[rc[0], rc[1]]
        e = float(np.linalg.norm(g.to_xz(rc) - src))
        assert d >= e - 1e-9
    assert np.all(np.isinf(f[~free]))


def test_nearest_of_several_targets_and_unreachable():
    free = np.ones((40, 80), bool)
    free[:, 40] = False  # a full wall: the right half is unreachable from the left
    g = GeodesicMap(free, (0.0, 0.0), CELL)
    t1, t2 = g.to_xz(np.array([10, 5])), g.to_xz(np.array([10, 30]))
    f = g.field_to([t1, t2])
    q = g.to_xz(np.array([10, 25]))
    assert g.distance(f, q) == pytest.approx(5 * CELL)
    assert math.isinf(g.distance(f, g.to_xz(np.array([10, 60]))))
    assert g.path([t1], g.to_xz(np.array([10, 60]))).shape == (0, 2)


def test_navigability_snap_and_3d_points():
    free = np.zeros((20, 20), bool)
    free[5:15, 5:15] = True
    g = GeodesicMap(free, (-0.5, -0.5), CELL, max_snap_m=0.3)
    assert g.is_navigable([0.0, 0.0])  # cell (10, 10)
    assert g.is_navigable([0.0, 0.7, 0.0])  # y is ignored
    assert not g.is_navigable([-0.45, 0.0]) and not g.is_navigable([5.0, 5.0])
    s = g.snap([-0.45, 0.0])  # left of the box: nearest free column is 5
    assert s == pytest.approx([-0.5 + 5.5 * CELL, -0.5 + 10.5 * CELL])
    f = g.field_to([[0.0, 0.0]])
    # the blocked query point costs its straight distance to the snapped cell on top
    d = g.distance(f, [-0.45, 0.025])
    assert d == pytest.approx(g.distance(f, s) + float(np.linalg.norm(s - [-0.45, 0.025])))
    with pytest.raises(ValueError, match="free space"):
        g.snap([10.0, 10.0])
    assert math.isinf(g.distance(f, [10.0, 10.0]))


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        ((np.ones((3, 3)), (0, 0), 0.05), "bool"),
        ((np.ones((3, 3), bool), (0, 0, 0), 0.05), "origin_xz"),
        ((np.ones((3, 3), bool), (0, 0), 0.0), "cell_m"),
        ((np.zeros((3, 3), bool), (0, 0), 0.05), "navigable"),
    ],
)
def test_bad_arguments(args, needle):
    with pytest.raises(ValueError, match=needle):
        GeodesicMap(*args)
