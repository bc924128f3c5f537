"""Synthetic point clouds and trajectories for tests, notebooks 02-03 and the benchmark.

Every generator is deterministic given its ``seed``. Poses are (x, y, theta) with theta the
heading in radians; consecutive poses are ``step_m`` apart, like an agent moving 0.25 m.
"""

from __future__ import annotations

import numpy as np

from t2nav.core.frames import wrap_angle


def circle_points(n: int, radius: float = 1.0) -> np.ndarray:
    """(n, 2) points equally spaced on a circle of ``radius`` metres.

    Introduced in notebook 02.
    """
    t = 2 * np.pi * np.arange(n) / n
    return radius * np.column_stack([np.cos(t), np.sin(t)])


def figure_eight_points(n: int, radius: float = 1.0) -> np.ndarray:
    """(n, 2) points on two circles of ``radius`` touching at the origin (a figure eight).

    Introduced in notebook 02.
    """
    half = n // 2
    left = circle_points(half, radius) - [radius, 0.0]
    right = -circle_points(n - half, radius) + [radius, 0.0]
    return np.vstack([left, right])


def _poses_from_path(xy: np.ndarray) -> np.ndarray:
    d = np.diff(xy, axis=0, append=xy[-1:] + (xy[-1:] - xy[-2:-1]))
    return np.column_stack([xy, np.arctan2(d[:, 1], d[:, 0])])


def laps_trajectory(
    n_laps: float = 2.0, radius: float = 2.0, step_m: float = 0.25, noise_m: float = 0.0, seed=0
) -> np.ndarray:
    """Poses driving ``n_laps`` times around a circle of ``radius`` metres.

    Returns
    -------
    (n, 3) float array of (x, y, theta), metres and radians.

    Introduced in notebook 02.
    """
    rng = np.random.default_rng(seed)
    per_lap = max(int(round(2 * np.pi * radius / step_m)), 3)
    t = 2 * np.pi * np.arange(int(round(n_laps * per_lap))) / per_lap
    xy = radius * np.column_stack([np.cos(t), np.sin(t)])
    xy = xy + rng.normal(0.0, noise_m, xy.shape) if noise_m > 0 else xy
    return _poses_from_path(xy)


def block_trajectory(
    n_laps: int = 1, side_m: float = 2.5, step_m: float = 0.25, noise_m: float = 0.0, seed=0
) -> np.ndarray:
    """Poses driving ``n_laps`` times round a square block and back to the start.

    Counter-clockwise from (0, 0), heading along each side; one lap is ``4 side_m / step_m``
    poses, and the last pose is the start again. ``noise_m`` adds seeded Gaussian noise to the
    positions.

    Returns
    -------
    (n_laps * lap + 1, 3) float array of (x, y, theta), metres and radians.

    Introduced in notebook 03.
    """
    lap = int(round(4 * side_m / step_m))
    corners = [(0.0, 0.0), (side_m, 0.0), (side_m, side_m), (0.0, side_m)]
    out = []
    for k in range(lap):
        side = min(int(k * step_m // side_m), 3)
        d = k * step_m - side * side_m
        heading = side * np.pi / 2
        c = corners[side]
        out.append((c[0] + d * np.cos(heading), c[1] + d * np.sin(heading), heading))
    poses = np.array(out * int(n_laps) + out[:1], dtype=float)
    if noise_m > 0:
        rng = np.random.default_rng(seed)
        poses[:, :2] += rng.normal(0.0, noise_m, (poses.shape[0], 2))
    return poses


def straight_trajectory(n: int, step_m: float = 0.25, heading: float = 0.0) -> np.ndarray:
    """(n, 3) poses on a straight line from the origin along ``heading`` radians.

    Introduced in notebook 02.
    """
    s = step_m * np.arange(n)
    xy = np.column_stack([s * np.cos(heading), s * np.sin(heading)])
    return np.column_stack([xy, np.full(n, heading)])


def exploring_trajectory(
    n: int, step_m: float = 0.25, turn_std: float = 0.05, seed=0
) -> np.ndarray:
    """(n, 3) poses of an agent exploring forward with a slowly wandering heading.

    Introduced in notebook 03.
    """
    rng = np.random.default_rng(seed)
    heading = np.cumsum(rng.normal(0.0, turn_std, n))
    xy = np.cumsum(step_m * np.column_stack([np.cos(heading), np.sin(heading)]), axis=0)
    return np.column_stack([xy, heading])


def room_walk_trajectory(
    n: int, size_m: float = 8.0, step_m: float = 0.25, turn_std: float = 0.3, seed=0
) -> np.ndarray:
    """(n, 3) poses of a random walk with smooth heading, turning back at the walls of a square
    room of side ``size_m`` metres centred at the origin: it crosses its own path often.

    Introduced in notebook 03.
    """
    rng = np.random.default_rng(seed)
    half = size_m / 2.0
    out = np.empty((n, 3))
    p = np.zeros(2)
    th = 0.0
    for i in range(n):
        th += rng.normal(0.0, turn_std)
        q = p + step_m * np.array([np.cos(th), np.sin(th)])
        if np.any(np.abs(q) > half):
            th += np.pi / 2
            q = p
        p = q
        out[i] = (p[0], p[1], th)
    return out


def house_tour_trajectory(
    n: int,
    rooms: tuple[int, int] = (3, 2),
    room_m: float = 5.0,
    step_m: float = 0.25,
    max_turn: float = np.pi / 6,
    seed=0,
) -> np.ndarray:
    """(n, 3) poses of an agent touring a grid of rooms, revisiting them in random order.

    Rooms are ``room_m`` squares on a ``rooms`` grid; the agent heads for a random point of a
    randomly chosen other room, turning at most ``max_turn`` radians per step, so revisits
    close loops at the scale of the house (a stand-in for an exploring navigation agent).

    Introduced in notebook 03.
    """
    rng = np.random.default_rng(seed)
    nx, ny = rooms
    centres = np.array([[i * room_m, j * room_m] for i in range(nx) for j in range(ny)])
    room = 0
    p = centres[0].copy()
    th = 0.0
    goal = centres[0] + rng.uniform(-0.35, 0.35, 2) * room_m
    out = np.empty((n, 3))
    for i in range(n):
        if np.linalg.norm(goal - p) < 0.5:
            room = int(rng.choice([r for r in range(len(centres)) if r != room]))
            goal = centres[room] + rng.uniform(-0.35, 0.35, 2) * room_m
        want = np.arctan2(goal[1] - p[1], goal[0] - p[0])
        turn = wrap_angle(want - th)
        th += float(np.clip(turn + rng.normal(0.0, 0.05), -max_turn, max_turn))
        p = p + step_m * np.array([np.cos(th), np.sin(th)])
        out[i] = (p[0], p[1], th)
    return out
