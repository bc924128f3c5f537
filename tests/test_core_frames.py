"""The frame maths of t2nav.core.frames: angles, the episode frame, the camera's FOV."""

from __future__ import annotations

import math

import numpy as np
import pytest

from t2nav.core.frames import (
    episode_to_world,
    heading_vector,
    intrinsics_for,
    vertical_fov_deg,
    world_to_episode,
    wrap_angle,
)


def test_wrap_angle_ranges():
    assert float(wrap_angle(3 * math.pi)) == pytest.approx(-math.pi)
    assert float(wrap_angle(math.pi)) == -math.pi  # [-pi, pi)
    assert float(wrap_angle(math.pi, include_pi=True)) == math.pi  # (-pi, pi]
    assert float(wrap_angle(-math.pi, include_pi=True)) == math.pi
    a = np.array([0.5, -7.0, 7.0, 2 * math.pi])
    np.testing.assert_allclose(wrap_angle(a), [0.5, 2 * math.pi - 7.0, 7.0 - 2 * math.pi, 0.0],
                               atol=1e-12)  # fmt: skip
    # the two ranges differ only at the end point
    x = np.linspace(-20.0, 20.0, 1001)
    np.testing.assert_array_equal(wrap_angle(x), wrap_angle(x, include_pi=True))


def test_world_to_episode_frame():
    start = [1.0, 0.0, 2.0]
    yaw0 = math.pi / 2  # facing -x
    # one metre along the heading, half a metre to the left (+z when facing -x)
    pose = world_to_episode(start, yaw0, [0.0, 0.0, 2.5], yaw0 + 0.3)
    assert pose == pytest.approx([1.0, 0.5, 0.3])
    assert world_to_episode(start, yaw0, start, yaw0) == pytest.approx([0.0, 0.0, 0.0])
    # theta wraps to (-pi, pi]
    assert world_to_episode(start, 3.0, start, -3.0)[2] == pytest.approx(2 * math.pi - 6.0)
    # the height (world y) does not matter
    assert world_to_episode(start, 0.0, [1.0, 5.0, 1.0], 0.0) == pytest.approx([1.0, 0.0, 0.0])


def test_episode_to_world_inverts_world_to_episode():
    rng = np.random.default_rng(0)
    start = np.array([0.7, 0.0, -1.3])
    for yaw0 in (-2.5, 0.0, 1.0, math.pi):
        pts = rng.uniform(-5.0, 5.0, size=(6, 3))
        pts[:, 1] = 0.0
        xy = np.array([world_to_episode(start, yaw0, p, 0.0)[:2] for p in pts])
        np.testing.assert_allclose(episode_to_world(start, yaw0, xy), pts[:, [0, 2]], atol=1e-12)
    # one metre forward at yaw 0 is -z, one metre left is -x
    got = episode_to_world([0.0, 0.0, 0.0], 0.0, [[1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_allclose(got, [[0.0, -1.0], [-1.0, 0.0]], atol=1e-12)


def test_heading_and_fov():
    np.testing.assert_allclose(heading_vector(math.pi / 2), [-1.0, 0.0, 0.0], atol=1e-12)
    # square pixels: tan(vfov / 2) / tan(hfov / 2) = H / W
    v = vertical_fov_deg(90.0, 120, 160)
    assert math.tan(math.radians(v) / 2) == pytest.approx(0.75)
    K = intrinsics_for(120, 160, 90.0)
    assert math.degrees(2 * math.atan(60.0 / K[1, 1])) == pytest.approx(v)
