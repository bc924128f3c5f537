"""The motion model of MiniHouseWorld and MeshWorld: a disk moving through free space, sliding.

Free space is a predicate ``is_free(xz (n, 2)) -> (n,) bool`` on agent-centre positions; for a
:class:`~t2nav.worlds.scene.SceneSpec` it is :func:`disk_free` (the agent disk touches no wall
and no floor-standing object footprint, the same geometry as the free-space map).
``move_forward`` moves the agent by ``step`` unless it would leave free space. The path is
checked, not only its end (no tunnelling through walls between rooms). When blocked, the
agent advances to the first contact (to 1/512 of the step) and, with ``allow_sliding``,
slides by whichever axis-aligned component of the rest of the move gets farther (walls are
axis-aligned), like habitat-sim's sliding. Any world with such a predicate can use it.

Introduced in notebook 05.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from t2nav.worlds.scene import SceneSpec

__all__ = ["advance", "disk_free", "move_forward"]

FreeSpace = Callable[[np.ndarray], np.ndarray]


def disk_free(spec: SceneSpec, radius_m: float) -> FreeSpace:
    """``is_free(xz (n, 2)) -> (n,) bool``: a disk of ``radius_m`` at ``xz`` touches nothing.

    Introduced in notebook 05.
    """

    def is_free(xz: np.ndarray) -> np.ndarray:
        return spec.clearance(xz) >= radius_m

    return is_free


def advance(is_free: FreeSpace, p: np.ndarray, d: np.ndarray) -> float:
    """Largest t in [0, 1] (to 1/512) such that the agent stays free on ``p + [0, t] d``.

    ``p`` and ``d`` are (2,) world (x, z) in metres. The whole path is sampled (33 points,
    7.8 mm apart for a 0.25 m step, then 17 in the first blocked interval), so a step cannot
    tunnel through a zero-thickness wall.

    Introduced in notebook 05.
    """
    ts = np.linspace(0.0, 1.0, 33)
    ok = is_free(p + ts[:, None] * d)
    if ok.all():
        return 1.0
    k = int(np.argmin(ok))
    if k == 0:
        return 0.0
    ts = np.linspace(ts[k - 1], ts[k], 17)
    ok = is_free(p + ts[:, None] * d)
    return float(ts[int(np.argmin(ok)) - 1])


def move_forward(
    is_free: FreeSpace, pos: np.ndarray, step: np.ndarray, allow_sliding: bool
) -> tuple[np.ndarray, bool]:
    """New position (2,) world (x, z) m after moving by ``step`` (2,), and whether it collided.

    ``collided`` is True whenever the full move was not made.

    Introduced in notebook 05.
    """
    t = advance(is_free, pos, step)
    if t == 1.0:
        return pos + step, False
    p = pos + t * step
    if allow_sliding:
        rest = (1.0 - t) * step
        best = np.zeros(2)
        for axis in (0, 1):  # the axis-aligned part of the rest that goes farthest
            d = np.zeros(2)
            d[axis] = rest[axis]
            if abs(d[axis]) > 1e-9:
                moved = advance(is_free, p, d) * d
                if np.abs(moved).sum() > np.abs(best).sum() + 1e-12:
                    best = moved
        p = p + best
    return p, True
