"""Mapping: depth + pose -> obstacle / free / unknown grid (t2nav.mapping.occupancy)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from t2nav.core.frames import camera_points, intrinsics_for, to_episode_frame
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.worlds.config import WorldConfig


def wall_depth(H, W, K, dist_m, cam_h=0.88, wall_h=2.5):
    """Depth of a fronto-parallel wall at ``dist_m`` (floor before it, nothing above)."""
    v = np.arange(H)[:, None] * np.ones((1, W))
    e = -(v - K[1, 2]) / K[1, 1]  # height gain per unit forward
    h_at_wall = cam_h + e * dist_m
    floor = np.where(e < 0, cam_h / np.maximum(-e, 1e-9), np.inf)
    d = np.where((h_at_wall >= 0) & (h_at_wall <= wall_h), dist_m, floor)
    d = np.where(np.isfinite(d) & (d < dist_m), d, np.where(h_at_wall > wall_h, 0.0, dist_m))
    return d.astype(np.float32)


def test_intrinsics_height_width_order():
    wc = WorldConfig(width_px=160, height_px=120, hfov_deg=79.0)
    K = intrinsics_for(120, 160, 79.0)
    np.testing.assert_allclose(K, wc.intrinsics())
    f = 80.0 / math.tan(math.radians(39.5))
    assert K[0, 0] == pytest.approx(f) and K[1, 1] == pytest.approx(f)
    assert K[0, 2] == pytest.approx(79.5) and K[1, 2] == pytest.approx(59.5)
    # a portrait image has its principal point the other way round
    Kp = intrinsics_for(160, 120, 79.0)
    assert Kp[0, 2] == pytest.approx(59.5) and Kp[1, 2] == pytest.approx(79.5)


def test_backprojection_hand_computed():
    K = intrinsics_for(120, 160, 90.0)  # f = 80
    depth = np.zeros((120, 160), np.float32)
    depth[59, 159] = 2.0  # right edge, just above the centre row
    pc = camera_points(depth, K)
    assert pc.shape == (1, 3)
    np.testing.assert_allclose(pc[0], [2.0, (159 - 79.5) * 2 / 80, (59.5 - 59) * 2 / 80])
    # facing +y (theta = 90 deg) from (1, 0): forward -> +y, right -> +x
    ep = to_episode_frame(pc, np.array([1.0, 0.0, math.pi / 2]), 0.88)
    np.testing.assert_allclose(ep[0], [1.0 + pc[0, 1], 2.0, 0.88 + pc[0, 2]], atol=1e-12)


def test_wall_ahead_becomes_obstacle_and_floor_free():
    H, W = 120, 160
    K = intrinsics_for(H, W, 79.0)
    occ = OccupancyMap(cell_m=0.05, size_m=12.0)
    occ.update(wall_depth(H, W, K, 2.0), np.array([0.0, 0.0, 0.0]), K)
    # obstacle cells sit at x ~ 2.0 m, in front of the camera (y within the FOV half-width)
    rr, cc = np.nonzero(occ.obstacle)
    xy = occ.to_xy(np.stack([rr, cc], 1))
    assert len(xy) > 20
    assert np.all(np.abs(xy[:, 0] - 2.0) < 0.06)
    half = 2.0 * math.tan(math.radians(39.5))
    assert np.abs(xy[:, 1]).max() <= half + 0.1
    # the floor between camera and wall is free, including the strip under the lower FOV
    for x in (0.3, 0.8, 1.5, 1.9):
        r, c = occ.to_cell((x, 0.0))
        assert occ.free[r, c], x
    # behind the wall and behind the camera: unknown
    assert occ.unknown[occ.to_cell((2.5, 0.0))]
    assert occ.unknown[occ.to_cell((-1.0, 0.0))]


def test_height_band_ignores_floor_and_ceiling():
    H, W = 60, 80
    K = intrinsics_for(H, W, 79.0)
    occ = OccupancyMap(cell_m=0.05, size_m=12.0, obstacle_min_m=0.05, obstacle_max_m=1.18)
    # everything is a ceiling at 2.5 m or a floor: no obstacle at all
    v = np.arange(H)[:, None] * np.ones((1, W))
    e = -(v - K[1, 2]) / K[1, 1]
    with np.errstate(divide="ignore"):
        d = np.where(e < 0, 0.88 / -e, np.where(e > 0, (2.5 - 0.88) / e, 0.0))
    d = np.where(d < 10, d, 0.0).astype(np.float32)
    occ.update(d, np.array([0.0, 0.0, 0.0]), K)
    assert not occ.obstacle.any()
    assert occ.free.sum() > 100


def test_pose_rotates_the_map_consistently():
    H, W = 120, 160
    K = intrinsics_for(H, W, 79.0)
    a = OccupancyMap(size_m=12.0)
    a.update(wall_depth(H, W, K, 2.0), np.array([0.0, 0.0, math.pi / 2]), K)
    rr, cc = np.nonzero(a.obstacle)
    xy = a.to_xy(np.stack([rr, cc], 1))
    assert np.all(np.abs(xy[:, 1] - 2.0) < 0.06)  # facing +y: the wall is at y = 2


def test_collision_marks_cells_ahead():
    occ = OccupancyMap(size_m=6.0)
    occ.mark_collision(np.array([1.0, 1.0, 0.0]))
    assert occ.obstacle[occ.to_cell((1.2, 1.0))]
    assert not occ.obstacle[occ.to_cell((1.0, 1.0))]


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="cell_m"):
        OccupancyMap(cell_m=0.0)
    occ = OccupancyMap(size_m=6.0)
    with pytest.raises(ValueError, match="depth"):
        occ.update(np.zeros(5), np.zeros(3), np.eye(3))


def test_segment_cells_by_hand_and_kept():
    occ = OccupancyMap(size_m=10.0)  # 200 cells of 5 cm, the origin at the corner of 100, 100
    a, b = np.array([0.025, 0.025]), np.array([0.525, 0.025])  # centres of (100, 100), (100, 110)
    rr, cc = occ.segment_cells(a, b, 0.12)
    # centres 0.05 k from a (k = 0..10): farther than 0.12 m from both ends is k = 3..7
    assert rr.tolist() == [100] * 5 and cc.tolist() == [103, 104, 105, 106, 107]
    again = occ.segment_cells(a.copy(), b.copy(), 0.12)
    assert again[0] is rr and again[1] is cc and not rr.flags.writeable
    # skip 0: every cell but the two end cells themselves (distance 0, not above 0)
    assert occ.segment_cells(a, b, 0.0)[1].tolist() == list(range(101, 110))
    assert occ.segment_cells(a, b, 0.3)[1].tolist() == []  # nothing 0.3 m from both ends
