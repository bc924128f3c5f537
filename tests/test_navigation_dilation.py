"""The planner's kept obstacle dilations against scipy's dilation of the window alone."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from t2nav.mapping.occupancy import OccupancyMap
from t2nav.navigation.dilation import ObstacleDilation, pool_any
from t2nav.navigation.distance_field import disk


def test_pool_any_by_hand():
    a = np.zeros((4, 6), dtype=bool)
    a[0, 1] = a[3, 5] = a[2, 2] = True
    want = np.array([[True, False, False], [False, True, True]])
    assert np.array_equal(pool_any(a, 2), want)
    assert np.array_equal(pool_any(a, 1), a)
    with pytest.raises(ValueError, match="multiple"):
        pool_any(a, 4)


def test_pool_any_matches_reshape():
    rng = np.random.default_rng(3)
    a = rng.random((12, 18)) < 0.1
    for f in (1, 2, 3):
        want = a.reshape(12 // f, f, 18 // f, f).any(axis=(1, 3))
        assert np.array_equal(pool_any(a, f), want)


def test_incremental_dilation_equals_scipy_on_every_window():
    """Obstacles added step by step (and one removed): each window's dilations are scipy's
    dilation of that window alone, also where obstacles lie just outside the window."""
    occ = OccupancyMap(cell_m=0.05, size_m=6.0)
    structures = (disk(3), disk(1))
    dil = ObstacleDilation(structures)
    rng = np.random.default_rng(0)
    n = occ.n
    for step in range(40):
        rr = rng.integers(0, n, 5)
        cc = rng.integers(0, n, 5)
        occ.obstacle[rr, cc] = True
        if step == 25:  # a map written by hand loses an obstacle
            r, c = np.argwhere(occ.obstacle)[0]
            occ.obstacle[r, c] = False
        r0, c0 = rng.integers(0, n // 2, 2)
        r1, c1 = r0 + rng.integers(4, n // 2), c0 + rng.integers(4, n // 2)
        rs, cs = slice(int(r0), int(r1)), slice(int(c0), int(c1))
        got = dil.window(occ, rs, cs)
        win = occ.obstacle[rs, cs]
        for s, g in zip(structures, got):
            assert np.array_equal(g, ndimage.binary_dilation(win, structure=s))


def test_new_map_starts_again():
    a, b = OccupancyMap(size_m=4.0), OccupancyMap(size_m=4.0)
    a.obstacle[40, 40] = True
    dil = ObstacleDilation((disk(2),))
    full = (slice(0, a.n), slice(0, a.n))
    assert dil.window(a, *full)[0].sum() == disk(2).sum()
    assert not dil.window(b, *full)[0].any()


def test_at_many_is_at_of_each_point():
    from t2nav.navigation.distance_field import DistanceField

    rng = np.random.default_rng(1)
    dist = rng.random((7, 9))
    dist[2, 3] = np.inf
    fld = DistanceField(dist, dist > 2, dist, r0=100, c0=96, factor=2, cell_m=0.05, n=240)
    xy = rng.uniform(-1.5, 0.5, (200, 2))
    xy[:3] = [[-0.6, -0.5], [-0.575, -0.5], [3.0, 3.0]]  # cell edges and outside the window
    want = np.array([fld.at(p) for p in xy])
    assert np.array_equal(fld.at_many(xy), want)
    assert np.isinf(fld.at_many(xy[2:3]))[0]
