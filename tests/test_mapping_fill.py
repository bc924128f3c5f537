"""The scanline polygon fill against scikit-image's ``draw.polygon`` (the trusted cells)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from skimage.draw import polygon

from t2nav.mapping.fill import polygon_window


def cells(rows, cols, shape):
    """The set of (row, col) cells of :func:`polygon_window`."""
    r0, c0, mask = polygon_window(rows, cols, shape)
    rr, cc = np.nonzero(mask)
    return set(zip((rr + r0).tolist(), (cc + c0).tolist()))


def reference(rows, cols, shape):
    rr, cc = polygon(np.asarray(rows, float), np.asarray(cols, float), shape=shape)
    return set(zip(rr.tolist(), cc.tolist()))


def test_triangle_by_hand():
    # skimage's docstring triangle (rows 1, 2, 8; cols 1, 7, 4): its vertices are drawn
    got = cells([1, 2, 8], [1, 7, 4], (10, 10))
    want = {(1, 1), (2, 2), (2, 3), (2, 4), (2, 5), (2, 6), (2, 7), (3, 2), (3, 3), (3, 4)}
    want |= {(3, 5), (3, 6), (4, 3), (4, 4), (4, 5), (4, 6), (5, 3), (5, 4), (5, 5)}
    want |= {(6, 4), (6, 5), (7, 4), (8, 4)}
    assert got == want
    assert got == reference([1, 2, 8], [1, 7, 4], (10, 10))


def fan(rng, n_rays, centre, radius):
    """A free-space fan as the occupancy map draws it: the camera, then one point per ray."""
    th = rng.uniform(0, 2 * math.pi) + np.linspace(-0.6, 0.6, n_rays)
    rng_m = rng.uniform(0, radius, n_rays) * (rng.random(n_rays) < 0.9)
    rows = np.concatenate([[centre[0]], centre[0] + rng_m * np.sin(th)])
    cols = np.concatenate([[centre[1]], centre[1] + rng_m * np.cos(th)])
    return rows, cols


@pytest.mark.parametrize("seed", range(6))
def test_random_fans_match_skimage(seed):
    rng = np.random.default_rng(seed)
    for _ in range(150):
        centre = rng.uniform(-5, 65, 2)
        rows, cols = fan(rng, int(rng.integers(3, 45)), centre, rng.uniform(1, 40))
        if rng.random() < 0.3:  # vertices on cell centres and edges through them
            rows, cols = np.round(rows * 2) / 2, np.round(cols)
        assert cells(rows, cols, (60, 60)) == reference(rows, cols, (60, 60))


def test_degenerate_polygons_match_skimage():
    shape = (20, 20)
    for rows, cols in (
        ([5, 5, 5], [1, 4, 9]),  # flat
        ([1, 8, 8, 1], [2, 2, 9, 9]),  # axis-aligned square on cell centres
        ([3, 3, 10, 10, 3], [3, 8, 8, 3, 3]),  # closed explicitly
        ([-4, 30, 30, -4], [-4, -4, 30, 30]),  # larger than the grid
        ([2, 2 + 1e-13, 9], [3, 3, 6]),  # two vertices within the vertex tolerance
        ([2.5], [3.5]),
        ([4], [4]),
    ):
        assert cells(rows, cols, shape) == reference(rows, cols, shape)
    assert cells([], [], shape) == set()
    with pytest.raises(ValueError, match="rows"):
        polygon_window([1, 2], [1], shape)
