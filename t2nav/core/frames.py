"""Frame maths of the kit: angles, yaw / quaternions, the episode frame, camera intrinsics.

Frames
------
- *World*: habitat's, positions ``[x, y, z]`` m with y up (MiniWorld agrees); the ground
  plane is x-z. A heading ``yaw`` (rad) is a rotation about +y; ``yaw = 0`` looks along -z,
  so the forward vector is ``(-sin yaw, 0, -cos yaw)`` (:func:`heading_vector`) and turning
  left adds to ``yaw``. Quaternions are ``[x, y, z, w]`` (:func:`yaw_to_quaternion`). A camera
  may also pitch (goal images): yaw about +y, then ``pitch`` about the camera's own x axis,
  positive looking up (:func:`yaw_pitch_to_quaternion`, :func:`quaternion_to_pitch`).
- *Episode*: the agent's GPS + compass frame of :mod:`t2nav.core.contracts`: origin at the start,
  x along the start heading, y to the left, z up (height above the floor), theta
  counter-clockwise (:func:`world_to_episode`, :func:`episode_to_world`).
- *Camera*: pinhole, depth ``d`` along the optical axis; a pixel ``(u, v)`` (column, row)
  maps to ``forward = d``, ``right = (u - cx) d / fx``, ``up = -(v - cy) d / fy``.
  Camera points go to the episode frame with the camera height and the pose.
- *Grid*: the top-down map of :mod:`t2nav.mapping.occupancy`; ``row`` grows with episode y and
  ``col`` with episode x, the episode origin at the centre cell.

Intrinsics: :func:`intrinsics_for` (``fx = fy = (W / 2) / tan(HFOV / 2)``) builds them for any
image shape ``(H, W)`` (rows first), so a goal image of another size is handled the right way
round; :meth:`t2nav.worlds.config.WorldConfig.intrinsics` is the same function on the
configured sensor.

Introduced in notebook 05.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "camera_points",
    "episode_to_world",
    "heading_vector",
    "intrinsics_for",
    "quaternion_to_pitch",
    "quaternion_to_yaw",
    "to_episode_frame",
    "vertical_fov_deg",
    "world_to_episode",
    "wrap_angle",
    "yaw_pitch_to_quaternion",
    "yaw_to_quaternion",
]


# --- angles ---------------------------------------------------------------------------------


def wrap_angle(a, include_pi: bool = False):
    """Angle(s) ``a`` (rad) wrapped to [-pi, pi), or to (-pi, pi] with ``include_pi``.

    ``a`` is a float or an array of any shape; returns a numpy float64 (array) of that shape.
    Both ranges agree except at the end point (an exact multiple of 2 pi away from pi).

    Introduced in notebook 05.
    """
    r = (np.asarray(a) + np.pi) % (2.0 * np.pi)
    if include_pi:
        r = np.where(r == 0.0, 2.0 * np.pi, r)
    return r - np.pi


def yaw_to_quaternion(yaw_rad: float) -> tuple[float, float, float, float]:
    """Quaternion [x, y, z, w] of a rotation by ``yaw_rad`` about +y. Introduced in notebook 05."""
    half = 0.5 * float(yaw_rad)
    return (0.0, math.sin(half), 0.0, math.cos(half))


def quaternion_to_yaw(q) -> float:
    """Heading (rad, in (-pi, pi]) of quaternion ``q`` = [x, y, z, w] (its -z axis in x-z).

    Introduced in notebook 05.
    """
    x, y, z, w = (float(v) for v in q)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not n > 0.0:
        raise ValueError(f"quaternion_to_yaw: q must be non-zero, got {q!r}")
    x, y, z, w = x / n, y / n, z / n, w / n
    # R @ (0, 0, -1): minus the third column of the rotation matrix.
    fx = -2.0 * (x * z + w * y)
    fz = -(1.0 - 2.0 * (x * x + y * y))
    return math.atan2(-fx, -fz)


def yaw_pitch_to_quaternion(yaw_rad: float, pitch_rad: float) -> tuple[float, float, float, float]:
    """Quaternion [x, y, z, w] of a yaw about +y followed by a pitch about the local x axis.

    ``pitch_rad > 0`` looks up. The forward (-z) axis becomes
    ``(-cos p sin y, sin p, -cos p cos y)``; ``pitch_rad = 0`` gives :func:`yaw_to_quaternion`.

    Introduced in notebook 05.
    """
    hy, hp = 0.5 * float(yaw_rad), 0.5 * float(pitch_rad)
    cy, sy, cp, sp = math.cos(hy), math.sin(hy), math.cos(hp), math.sin(hp)
    return (cy * sp, sy * cp, 0.0 - sy * sp, cy * cp)


def quaternion_to_pitch(q) -> float:
    """Pitch (rad, in [-pi/2, pi/2], up positive) of the forward (-z) axis of ``q`` = [x, y, z, w].

    Introduced in notebook 05.
    """
    x, y, z, w = (float(v) for v in q)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not n > 0.0:
        raise ValueError(f"quaternion_to_pitch: q must be non-zero, got {q!r}")
    x, y, z, w = x / n, y / n, z / n, w / n
    fy = 2.0 * (w * x - y * z)  # y of R @ (0, 0, -1)
    return math.asin(max(-1.0, min(1.0, fy)))


def heading_vector(yaw_rad: float) -> np.ndarray:
    """(3,) unit forward vector of an agent with heading ``yaw_rad`` (world frame, y up).

    Introduced in notebook 05.
    """
    return np.array([-math.sin(yaw_rad), 0.0, -math.cos(yaw_rad)])


# --- the episode frame ----------------------------------------------------------------------


def world_to_episode(start_position, start_yaw: float, position, yaw: float) -> np.ndarray:
    """GPS + compass (3,) ``(x, y, theta)`` (m, m, rad) of a world pose in the episode frame.

    Parameters
    ----------
    start_position : (3,) world position of the episode start in m
    start_yaw : heading (rad) at the start
    position : (3,) world position in m (its y, the height, is ignored)
    yaw : heading (rad)

    Returns
    -------
    (3,) float64: x along the start heading, y to the start's left (m), theta = yaw -
    start_yaw counter-clockwise, wrapped to (-pi, pi].

    Introduced in notebook 05.
    """
    d = np.asarray(position, dtype=float)[[0, 2]] - np.asarray(start_position, dtype=float)[[0, 2]]
    fwd = heading_vector(start_yaw)[[0, 2]]
    left = heading_vector(start_yaw + 0.5 * math.pi)[[0, 2]]
    return np.array([d @ fwd, d @ left, wrap_angle(yaw - start_yaw, include_pi=True)])


def episode_to_world(start_position, start_yaw: float, xy) -> np.ndarray:
    """Episode-frame points (k, 2) (x forward at start, y left; m) to world x-z (k, 2) in m.

    The episode frame's origin is ``start_position`` (3,) and its x axis the start heading
    ``(-sin yaw, -cos yaw)`` in world x-z; its y axis (left) is ``(-cos yaw, sin yaw)``.

    Introduced in notebook 06.
    """
    p = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    yaw = float(start_yaw)
    fwd = np.array([-math.sin(yaw), -math.cos(yaw)])
    left = np.array([-math.cos(yaw), math.sin(yaw)])
    start = np.array([start_position[0], start_position[2]], dtype=np.float64)
    return start + p[:, :1] * fwd + p[:, 1:2] * left


# --- the camera -----------------------------------------------------------------------------


def intrinsics_for(height_px: int, width_px: int, hfov_deg: float) -> np.ndarray:
    """Pinhole matrix (3, 3) in pixels for an ``(H, W)`` image with horizontal FOV ``hfov_deg``.

    Introduced in notebook 05.
    """
    if height_px < 1 or width_px < 1:
        raise ValueError(f"image shape must be positive, got ({height_px}, {width_px})")
    if not 0.0 < hfov_deg < 180.0:
        raise ValueError(f"hfov_deg must be in (0, 180), got {hfov_deg!r}")
    f = (width_px / 2.0) / math.tan(math.radians(hfov_deg) / 2.0)
    return np.array(
        [[f, 0.0, (width_px - 1) / 2.0], [0.0, f, (height_px - 1) / 2.0], [0.0, 0.0, 1.0]]
    )


def vertical_fov_deg(hfov_deg: float, height_px: int, width_px: int) -> float:
    """Vertical field of view (deg) of an ``(H, W)`` pinhole image with square pixels.

    Introduced in notebook 05.
    """
    half = math.tan(math.radians(hfov_deg) / 2.0) * height_px / width_px
    return math.degrees(2.0 * math.atan(half))


def camera_points(
    depth: np.ndarray, K: np.ndarray, stride: int = 1, mask: np.ndarray | None = None
) -> np.ndarray:
    """Back-project depth pixels to camera-frame points.

    Parameters
    ----------
    depth : (H, W) float array, metres along the optical axis (0 = no return)
    K : (3, 3) pinhole matrix for this image shape
    stride : int, keep every ``stride``-th row and column
    mask : (H, W) bool array, optional; only these pixels

    Returns
    -------
    (n, 3) float64 array of (forward, right, up) in metres, only pixels with depth > 0.

    Introduced in notebook 05.
    """
    depth = np.asarray(depth)
    if depth.ndim != 2:
        raise ValueError(f"depth must have shape (H, W), got {depth.shape}")
    rows = np.arange(0, depth.shape[0], stride)
    cols = np.arange(0, depth.shape[1], stride)
    d = depth[::stride, ::stride].astype(np.float64)  # rows x cols
    keep = d > 0
    if mask is not None:
        keep &= np.asarray(mask)[::stride, ::stride]
    vv, uu = np.nonzero(keep)
    d = d[vv, uu]
    u = cols[uu].astype(np.float64)
    v = rows[vv].astype(np.float64)
    right = (u - K[0, 2]) * d / K[0, 0]
    up = -(v - K[1, 2]) * d / K[1, 1]
    return np.stack([d, right, up], axis=1)


def to_episode_frame(points_cam: np.ndarray, pose: np.ndarray, camera_height_m: float):
    """Camera points (n, 3) to episode-frame points (n, 3) of (x, y, height) in metres.

    ``pose`` is the (3,) GPS + compass (x, y, theta) of the agent; the camera sits at
    ``camera_height_m`` above the floor and looks along theta.

    Introduced in notebook 05.
    """
    x0, y0, th = float(pose[0]), float(pose[1]), float(pose[2])
    c, s = math.cos(th), math.sin(th)
    fwd, left = points_cam[:, 0], -points_cam[:, 1]
    out = np.empty_like(points_cam, dtype=np.float64)
    out[:, 0] = x0 + fwd * c - left * s
    out[:, 1] = y0 + fwd * s + left * c
    out[:, 2] = camera_height_m + points_cam[:, 2]
    return out
