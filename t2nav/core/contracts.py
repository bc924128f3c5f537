"""The contracts between the kit's layers: actions, observations, the World and the Agent.

Frames
------
World positions are 3-D ``[x, y, z]`` in metres with **y up** (habitat-sim and MiniWorld
agree on this); the ground plane is x-z. The agent never sees world coordinates: its
``pose`` is GPS + compass in the *episode frame*: origin at the start position, x along
the start heading, y to the agent's left, theta counter-clockwise in radians, 0 at start.

Truth
-----
A :class:`World` returns a :class:`WorldObservation`: the sensors, the goal image, and the
world's truth (the id pass of the frame and of the goal image, the goal camera's depth, the
id -> category table, the backend's extras). :func:`split_observation` divides it into the
agent's :class:`Observation` (RGB, depth, GPS + compass, collision, step, the goal image's
RGB and field of view) and the :class:`Truth`. The agent type has no field for truth, so an
agent can only get at it through a channel the evaluation opens on purpose
(:class:`t2nav.core.oracle.TruthChannel`, for a detector that reads ids).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any, Protocol, runtime_checkable

import numpy as np

from t2nav.core.record import AgentLog


class Action(IntEnum):
    """Discrete actions, numbered as in habitat-lab. Introduced in notebook 05."""

    STOP = 0
    MOVE_FORWARD = 1
    TURN_LEFT = 2
    TURN_RIGHT = 3


@dataclass
class GoalImage:
    """The goal of an instance-image-navigation episode, as the agent receives it.

    The goal camera's pixels and its parameters only: no depth and no id pass (those are
    the world's :class:`Truth`).

    Attributes
    ----------
    rgb : (H, W, 3) uint8
    hfov_deg : float, horizontal field of view of the goal camera (its own, not the agent's)

    Introduced in notebook 05.
    """

    rgb: np.ndarray
    hfov_deg: float


@dataclass
class Observation:
    """One step's sensor readings, as the agent receives them (no world truth).

    Attributes
    ----------
    rgb : (H, W, 3) uint8
    depth : (H, W) float32, metric depth along the optical axis in metres (0 = no return)
    pose : (3,) float64, (x, y, theta) GPS + compass in the episode frame (m, m, rad)
    goal : GoalImage
    collided : bool, the last action was blocked
    step : int, actions taken so far in this episode

    Introduced in notebook 05.
    """

    rgb: np.ndarray
    depth: np.ndarray
    pose: np.ndarray
    goal: GoalImage
    collided: bool = False
    step: int = 0


@dataclass
class WorldGoal:
    """The goal camera's render as a world produces it (the goal image and its truth).

    Attributes
    ----------
    rgb : (H, W, 3) uint8
    depth : (H, W) float32 metres, or None
    instance_ids : (H, W) int32, 0 = nothing, or None when the world renders no id pass
    hfov_deg : float, horizontal field of view of the goal camera

    Introduced in notebook 05.
    """

    rgb: np.ndarray
    depth: np.ndarray | None
    instance_ids: np.ndarray | None
    hfov_deg: float


@dataclass
class WorldObservation:
    """What a :class:`World` returns each step: the agent's sensors and the world's truth.

    :func:`split_observation` divides it into the agent's :class:`Observation` and the
    :class:`Truth`; the episode loop (:func:`t2nav.agent.episode.run_episode`) is the one
    place that does, and only the observation reaches the agent.

    Attributes
    ----------
    rgb, depth, pose, collided, step : as in :class:`Observation`
    instance_ids : (H, W) int32 or None, world object id per pixel, 0 = nothing; None when
        the world renders no id pass (``render_ids=False``, learned perception)
    goal : WorldGoal
    categories : dict of int -> str, the world's id -> category table (the simulator's
        semantic annotation, counterpart of a detector's vocabulary)
    info : dict, free-form extras of a backend

    Introduced in notebook 05.
    """

    rgb: np.ndarray
    depth: np.ndarray
    instance_ids: np.ndarray | None
    pose: np.ndarray
    goal: WorldGoal
    collided: bool = False
    step: int = 0
    categories: dict[int, str] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Truth:
    """The world's truth of one step, which no learned-perception agent receives.

    It reaches the evaluation (scorer, goal visibility, failure classes, loop truth) and
    the oracle channels (:class:`t2nav.core.oracle.TruthChannel` of a detector whose
    ``reads_ids`` is True; the recognition oracle's goal masks), nothing else.

    Attributes
    ----------
    instance_ids : (H, W) int32 or None, the frame's id pass
    goal_ids : (H, W) int32 or None, the goal image's id pass
    goal_depth : (H, W) float32 metres or None, the goal camera's depth
    categories : dict of int -> str, the world's id -> category table
    info : dict, the backend's extras

    Introduced in notebook 05.
    """

    instance_ids: np.ndarray | None
    goal_ids: np.ndarray | None
    goal_depth: np.ndarray | None
    categories: dict[int, str]
    info: dict[str, Any]


def split_observation(frame: WorldObservation) -> tuple[Observation, Truth]:
    """Divide a world's ``frame`` into the agent's observation and the world's truth.

    The arrays are shared, not copied.

    Raises
    ------
    ValueError
        If ``frame`` is not a :class:`WorldObservation`.

    Introduced in notebook 05.
    """
    if not isinstance(frame, WorldObservation):
        raise ValueError(
            f"split_observation: a World returns a WorldObservation, got {type(frame).__name__}"
        )
    g = frame.goal
    obs = Observation(
        rgb=frame.rgb,
        depth=frame.depth,
        pose=frame.pose,
        goal=GoalImage(rgb=g.rgb, hfov_deg=g.hfov_deg),
        collided=frame.collided,
        step=frame.step,
    )
    truth = Truth(
        instance_ids=frame.instance_ids,
        goal_ids=g.instance_ids,
        goal_depth=g.depth,
        categories=frame.categories,
        info=frame.info,
    )
    return obs, truth


@runtime_checkable
class World(Protocol):
    """What the agent, the runner and the metrics need from a simulator backend.

    Introduced in notebook 05.
    """

    def reset(self, episode: Any) -> WorldObservation:
        """Start ``episode`` (an :class:`t2nav.worlds.episodes.Episode`)."""

    def step(self, action: int) -> WorldObservation:
        """Apply one :class:`Action`."""

    @property
    def episode_over(self) -> bool:
        """True after STOP or when the step budget is spent."""

    def agent_position(self) -> np.ndarray:
        """World position (3,) of the agent in metres (for metrics only)."""

    def geodesic_distance_to_goal(self, position: np.ndarray | None = None) -> float:
        """Geodesic distance in metres from ``position`` (default: the agent) to the
        nearest view point of the episode's goal; ``inf`` if unreachable."""

    def close(self) -> None:
        """Release the renderer."""


@runtime_checkable
class Agent(Protocol):
    """An instance-image-navigation policy.

    The runner calls ``reset`` with the first observation of an episode (its ``goal``
    holds the goal image), then ``act`` once per step until the world reports the
    episode over. Both receive the agent's :class:`Observation` only, never the world's
    :class:`Truth`; an agent whose detector reads ids (``reads_ids = True``) is given the
    truth through a :class:`t2nav.core.oracle.TruthChannel` (``open_truth``).
    ``episode_log`` returns the typed :class:`t2nav.core.record.AgentLog`.

    Introduced in notebook 05.
    """

    def reset(self, observation: Observation, seed: int = 0) -> None: ...

    def act(self, observation: Observation) -> Action: ...

    def episode_log(self) -> AgentLog: ...
