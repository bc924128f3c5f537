"""The agent state shared by the embedded-style worlds: a disk on one floor, turning about +y.

:class:`PlanarAgent` is the part of :class:`~t2nav.worlds.minihouse.MiniHouseWorld` and
:class:`~t2nav.worlds.mesh.MeshWorld` that does not depend on how free space is known: the
position ``(x, z)`` on a floor at height ``y``, the heading ``yaw`` (habitat's convention: 0
looks along -z, ``turn_left`` adds ``turn_angle_deg``), the episode-frame pose, the step
budget and the action semantics. A world supplies ``move(pos (2,), step (2,)) -> (pos,
collided)`` (its collision model, e.g. :func:`t2nav.worlds.motion.move_forward` on
its free-space predicate) and renders its own observation.

Introduced in notebook 05.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from t2nav.core.contracts import Action
from t2nav.core.frames import heading_vector, world_to_episode, wrap_angle, yaw_to_quaternion

__all__ = ["PlanarAgent"]

Move = Callable[[np.ndarray, np.ndarray], "tuple[np.ndarray, bool]"]


class PlanarAgent:
    """Position, heading, pose and step budget of a world's agent (a mixin).

    The world sets ``self.config`` (a :class:`~t2nav.worlds.config.WorldConfig`), calls
    :meth:`place` in ``reset`` and :meth:`apply` in ``step``.

    Introduced in notebook 05.
    """

    config = None
    _pos = np.zeros(2)
    _floor_y = 0.0
    _yaw = 0.0
    _start = (np.zeros(3), 0.0)
    _steps = 0
    _over = True
    _collided = False

    def place(self, position_xyz, yaw_rad: float) -> None:
        """Put the agent at a world position (3,) m with heading ``yaw_rad``; start a budget."""
        p = np.asarray(position_xyz, dtype=float)
        self._pos, self._floor_y = np.array([p[0], p[2]]), float(p[1])
        self._yaw = float(wrap_angle(float(yaw_rad), include_pi=True))
        self._start = (self.agent_position(), self._yaw)
        self._steps, self._over, self._collided = 0, False, False

    def apply(self, action: int, move: Move) -> None:
        """Apply one :class:`~t2nav.core.contracts.Action`; ``move`` is the collision model."""
        if self._over:
            raise RuntimeError("episode is over (or not started): call reset(episode)")
        a, cfg = Action(int(action)), self.config
        self._steps += 1
        self._collided = False
        if a == Action.STOP:
            self._over = True
        elif a == Action.MOVE_FORWARD:
            step = cfg.forward_step_m * heading_vector(self._yaw)[[0, 2]]
            self._pos, self._collided = move(self._pos, step)
        else:
            turn = math.radians(cfg.turn_angle_deg) * (1 if a == Action.TURN_LEFT else -1)
            self._yaw = float(wrap_angle(self._yaw + turn, include_pi=True))
        if self._steps >= cfg.max_steps:
            self._over = True

    @property
    def episode_over(self) -> bool:
        """True after STOP or when ``max_steps`` actions were taken."""
        return self._over

    def agent_position(self) -> np.ndarray:
        """World position (3,) [x, y, z] m of the agent (on the floor)."""
        return np.array([self._pos[0], self._floor_y, self._pos[1]])

    def agent_yaw(self) -> float:
        """Heading (rad) about +y, habitat convention (0 looks along -z)."""
        return self._yaw

    def agent_rotation(self) -> tuple[float, float, float, float]:
        """Heading as a quaternion [x, y, z, w]."""
        return yaw_to_quaternion(self._yaw)

    def pose(self) -> np.ndarray:
        """(3,) GPS + compass (x forward, y left, theta CCW) in the episode frame (m, m, rad)."""
        p0, yaw0 = self._start
        return world_to_episode(p0, yaw0, self.agent_position(), self._yaw)

    def camera_position(self) -> np.ndarray:
        """World position (3,) m of the camera: the agent plus ``camera_height_m`` up."""
        return self.agent_position() + np.array([0.0, self.config.camera_height_m, 0.0])
