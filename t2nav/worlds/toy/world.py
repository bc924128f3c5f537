"""A tiny 2.5-D ray-cast world for testing the agent without MiniWorld or OpenGL.

Walls come from a boolean occupancy grid (2.5 m high), objects are coloured vertical
cylinders with an id and a category. Rendering casts one ray per image column through the
grid and the cylinders and fills each pixel with the first surface its elevation meets
(object, wall, floor or ceiling), giving RGB, metric depth along the optical axis and an
exact id image at any size and HFOV, in a few milliseconds at 160 x 120.

It implements :class:`t2nav.core.contracts.World` with the same motion model as the embedded
houses (forward 0.25 m, turns of 30 deg, 0.10 m agent radius, STOP ends the episode), the
GPS + compass pose of :mod:`t2nav.core.contracts` and ``observation.categories``.
Poses live on a plan ``(x, y, yaw)`` (yaw counter-clockwise from +x); ``agent_position`` is
``[x, 0, y]`` (the plan's (x, y) on the ground plane) and the GPS + compass pose goes through
habitat's frame (:func:`habitat_pose`). The geodesic
distance is exact on the 5 cm plan (MCP_Geometric) to the goal's view cells (free cells
within 1.0 m of the object).

Not a benchmark: it exists so unit tests, the permutation test and CI can drive the full
agent end to end in seconds.

Introduced in notebook 05.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage
from skimage.graph import MCP_Geometric

from t2nav.core.contracts import Action, WorldGoal, WorldObservation
from t2nav.core.frames import world_to_episode, wrap_angle
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.toy.render import raycast

__all__ = ["CELL_M", "ToyEpisode", "ToyObject", "ToyWorld", "habitat_pose", "two_room_world"]

#: Side in metres of the plan's square cells (walls, free space and geodesic distances).
CELL_M = 0.05


def habitat_pose(x: float, y: float, yaw: float) -> tuple[np.ndarray, float]:
    """A plan pose as habitat's world position (3,) m and heading (rad).

    The plan (x right, y up the page, yaw counter-clockwise from +x) seen from above with
    habitat's y up is world ``(x, -z)``, and a plan yaw of 0 (along +x) is the habitat heading
    ``-pi / 2``: the pose becomes ``([x, 0, -y], yaw - pi / 2)``. Only used for the GPS +
    compass pose (:func:`t2nav.core.frames.world_to_episode`).

    Introduced in notebook 05.
    """
    return np.array([x, 0.0, -y]), yaw - 0.5 * math.pi


@dataclass
class ToyObject:
    """A cylinder: id (>= 1), category, centre (x, y) m, radius m, height m, RGB colour.

    Introduced in notebook 05.
    """

    oid: int
    category: str
    xy: tuple[float, float]
    radius: float
    height: float
    color: tuple[int, int, int]


@dataclass
class ToyEpisode:
    """Start pose (x, y, yaw rad), goal object id and the goal camera pose (x, y, yaw).

    Introduced in notebook 05.
    """

    episode_id: str
    start: tuple[float, float, float]
    goal_object_id: int
    goal_view: tuple[float, float, float]
    object_category: str = ""
    info: dict = field(default_factory=dict)


class ToyWorld:
    """Ray-cast world over a wall grid ``walls[row, col]`` (row = y, col = x, 5 cm cells).

    Introduced in notebook 05.
    """

    def __init__(
        self,
        walls: np.ndarray,
        objects: list[ToyObject],
        cell_m: float = CELL_M,
        config: WorldConfig | None = None,
    ) -> None:
        self.walls = np.asarray(walls, dtype=bool)
        self.objects = list(objects)
        self.cell_m = float(cell_m)
        self.config = config if config is not None else WorldConfig()
        self._over = True
        self._free = None

    # ---------------------------------------------------------------- rendering
    def render(self, x: float, y: float, yaw: float, width=None, height=None, hfov=None):
        """(rgb (H, W, 3) uint8, depth (H, W) float32 m, ids (H, W) int32) from a plan pose."""
        return raycast(
            self.walls, self.objects, self.cell_m, self.config, x, y, yaw, width, height, hfov
        )

    # ---------------------------------------------------------------- World API
    def _blocked(self, x: float, y: float) -> bool:
        r = self.config.agent_radius_m
        k = int(math.ceil(r / self.cell_m))
        row, col = int(y // self.cell_m), int(x // self.cell_m)
        r0, c0 = max(row - k, 0), max(col - k, 0)
        if (
            row - k < 0
            or col - k < 0
            or row + k >= self.walls.shape[0]
            or col + k >= self.walls.shape[1]
        ):
            return True
        if self.walls[r0 : row + k + 1, c0 : col + k + 1].any():
            return True
        return any(math.hypot(x - o.xy[0], y - o.xy[1]) < o.radius + r for o in self.objects)

    def _observe(self, collided: bool = False) -> WorldObservation:
        x, y, yaw = self._state
        rgb, depth, ids = self.render(x, y, yaw)
        start, start_yaw = habitat_pose(*self._ep.start)
        here, yaw = habitat_pose(x, y, yaw)
        return WorldObservation(
            rgb=rgb,
            depth=depth,
            instance_ids=ids,
            pose=world_to_episode(start, start_yaw, here, yaw),
            goal=self._goal,
            collided=collided,
            step=self._steps,
            categories=self.categories(),
        )

    def categories(self) -> dict[int, str]:
        """The id -> category table of the objects (``WorldObservation.categories``)."""
        return {o.oid: o.category for o in self.objects}

    def reset(self, episode: ToyEpisode) -> WorldObservation:
        """Start ``episode``: place the agent, render the goal image, observe."""
        self._ep = episode
        self._state = list(episode.start)
        self._steps = 0
        self._over = False
        gx, gy, gyaw = episode.goal_view
        grgb, gdepth, gids = self.render(gx, gy, gyaw)
        self._goal = WorldGoal(grgb, gdepth, gids, self.config.hfov_deg)
        self._field = None
        return self._observe()

    def step(self, action: int) -> WorldObservation:
        """Apply one :class:`~t2nav.core.contracts.Action` and observe."""
        if self._over:
            raise ValueError("episode is over; call reset")
        a = Action(int(action))
        collided = False
        if a == Action.STOP:
            self._over = True
        elif a == Action.MOVE_FORWARD:
            x, y, yaw = self._state
            nx_, ny_ = (
                x + self.config.forward_step_m * math.cos(yaw),
                y + self.config.forward_step_m * math.sin(yaw),
            )
            if self._blocked(nx_, ny_):
                collided = True
            else:
                self._state[0], self._state[1] = nx_, ny_
        else:
            turn = math.radians(self.config.turn_angle_deg) * (1 if a == Action.TURN_LEFT else -1)
            self._state[2] = float(wrap_angle(self._state[2] + turn))
        self._steps += 1
        if self._steps >= self.config.max_steps:
            self._over = True
        return self._observe(collided)

    @property
    def episode_over(self) -> bool:
        """True after STOP or when ``max_steps`` actions were taken."""
        return self._over

    def agent_position(self) -> np.ndarray:
        """Plan position as ``[x, 0, y]`` (3,) m (the plan's y as the third coordinate)."""
        return np.array([self._state[0], 0.0, self._state[1]])

    def free_grid(self) -> np.ndarray:
        """(H, W) bool, cells where the agent centre may stand."""
        if self._free is None:
            occ = self.walls.copy()
            yy, xx = np.mgrid[: occ.shape[0], : occ.shape[1]]
            cx, cy = (xx + 0.5) * self.cell_m, (yy + 0.5) * self.cell_m
            for o in self.objects:
                occ |= np.hypot(cx - o.xy[0], cy - o.xy[1]) < o.radius
            k = int(math.ceil(self.config.agent_radius_m / self.cell_m))
            st = np.ones((2 * k + 1, 2 * k + 1), bool)
            self._free = ~ndimage.binary_dilation(occ, structure=st)
        return self._free

    def geodesic_distance_to_goal(self, position=None) -> float:
        """Geodesic distance (m) from ``position`` (default the agent) to the goal's view cells."""
        if self._field is None:
            free = self.free_grid()
            o = next(o for o in self.objects if o.oid == self._ep.goal_object_id)
            yy, xx = np.mgrid[: free.shape[0], : free.shape[1]]
            cx, cy = (xx + 0.5) * self.cell_m, (yy + 0.5) * self.cell_m
            view = free & (np.hypot(cx - o.xy[0], cy - o.xy[1]) <= 1.0)
            cost = np.where(free, 1.0, np.inf)
            cum, _ = MCP_Geometric(cost, fully_connected=True).find_costs(
                list(zip(*np.nonzero(view)))
            )
            self._field = cum * self.cell_m
        p = self.agent_position() if position is None else np.asarray(position, float)
        r, c = int(p[2] // self.cell_m), int(p[0] // self.cell_m)
        if not (0 <= r < self._field.shape[0] and 0 <= c < self._field.shape[1]):
            return math.inf
        v = float(self._field[r, c])
        return v if np.isfinite(v) else math.inf

    def close(self) -> None:
        """Nothing to release."""


def two_room_world(config: WorldConfig | None = None, permute_ids=None) -> tuple[ToyWorld, list]:
    """Two rooms (4 m x 4 m each) joined by a 1 m door, two same-category chairs (red, blue),
    a table and a plant; returns the world and two episodes (goal: the blue chair).

    ``permute_ids`` maps each object id to another positive id (for the permutation test).

    Introduced in notebook 05.
    """
    cell = CELL_M
    H, W = int(4.4 / cell), int(8.4 / cell)
    walls = np.zeros((H, W), bool)
    t = 4  # 0.2 m walls
    walls[:t], walls[-t:], walls[:, :t], walls[:, -t:] = True, True, True, True
    mid = W // 2
    walls[:, mid - 2 : mid + 2] = True
    door = slice(int(1.7 / cell), int(2.7 / cell))
    walls[door, mid - 2 : mid + 2] = False
    objs = [
        ToyObject(1, "chair", (1.0, 1.0), 0.25, 0.9, (200, 30, 30)),
        ToyObject(2, "table", (1.2, 3.3), 0.4, 0.75, (120, 80, 40)),
        ToyObject(3, "chair", (7.2, 3.3), 0.25, 0.9, (30, 60, 200)),
        ToyObject(4, "plant", (6.6, 3.6), 0.2, 1.1, (40, 160, 40)),
        ToyObject(5, "barrel", (7.4, 0.9), 0.3, 0.8, (200, 160, 30)),
    ]
    if permute_ids is not None:
        for o in objs:
            o.oid = int(permute_ids[o.oid])
    goal_id = objs[2].oid
    eps = [
        ToyEpisode("toy-0", (1.5, 2.2, 0.0), goal_id, (5.9, 2.6, math.radians(20)), "chair"),
        ToyEpisode(
            "toy-1", (2.5, 1.0, math.pi / 2), goal_id, (5.9, 2.6, math.radians(20)), "chair"
        ),
    ]
    return ToyWorld(walls, objs, cell, config), eps
