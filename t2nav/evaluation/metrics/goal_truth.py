"""The world truth behind an episode's failure class: where the goal and its look-alikes are.

:func:`episode_facts` gathers the :class:`~t2nav.evaluation.metrics.failures.EpisodeFacts`
of a finished episode from the world it ran in (still on that episode), its record and the
scorer's goal-pixel counts (:class:`t2nav.evaluation.runs.visibility.GoalVisibility`). None
of it reaches the agent.

- **Objects** come from the world's scene spec (``world.scene``, a
  :class:`~t2nav.worlds.scene.SceneSpec`: footprints, categories, meshes and colours). A
  world without one gives the goal as its centre point (``world.goal.position``) and no other
  instances; a world with neither gives no goal position (nothing is "targeted").
- **Target positions** are in the agent's episode frame; they are mapped to the world with
  the episode's start (the record's first position and ``episode.start_yaw``,
  :func:`t2nav.core.frames.episode_to_world`).

Introduced in notebook 07.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from t2nav.core.frames import episode_to_world
from t2nav.core.record import EpisodeRecord
from t2nav.evaluation.metrics.failures import EpisodeFacts, FailureConfig, frames_seen
from t2nav.worlds.generate.goals import lookalikes
from t2nav.worlds.scene import SceneSpec

__all__ = ["episode_facts", "goal_reached", "target_positions"]

Distance = Callable[[np.ndarray], np.ndarray]


def _scene(world: Any) -> SceneSpec | None:
    spec = getattr(world, "scene", None)
    return spec if isinstance(spec, SceneSpec) else None


def _goal_distance(world: Any, goal_id: int) -> Distance | None:
    """Distance (m) from points (k, 2) x-z to the goal: its footprint, else its centre."""
    spec = _scene(world)
    if spec is not None:
        obj = spec.object(goal_id)
        return lambda xz: spec.object_distance(xz, obj)
    pos = getattr(getattr(world, "goal", None), "position", None)
    if pos is None:
        return None
    c = np.array([float(pos[0]), float(pos[2])])
    return lambda xz: np.hypot(*(np.asarray(xz, dtype=float) - c).T)


def _instance_distances(world: Any, goal_id: int, xz: np.ndarray) -> tuple[float, float]:
    """(nearest twin, nearest other same-category instance) footprint distances, metres."""
    spec = _scene(world)
    if spec is None:
        return math.inf, math.inf
    goal = spec.object(goal_id)
    twins = {int(o["id"]) for o in lookalikes(spec, goal)}
    twin = other = math.inf
    for o in spec.objects:
        if o["category"] != goal["category"] or int(o["id"]) == goal_id:
            continue
        d = float(spec.object_distance(xz, o))
        if int(o["id"]) in twins:
            twin = min(twin, d)
        else:
            other = min(other, d)
    return twin, other


def target_positions(record: EpisodeRecord, start_yaw: float) -> list[tuple[int, np.ndarray]]:
    """(target node id, world x-z (2,) m) of every step's target, in step order.

    A step's target position is its ``subgoal`` (the navigator heads for the target node's
    position) or, when the step has none (the final guess), the node's final scene-graph
    position; steps without a target are skipped.

    Introduced in notebook 07.
    """
    nodes = {}
    for n in (record.agent.scene_graph or {}).get("nodes", []):
        nodes[int(n["id"])] = (float(n["position"][0]), float(n["position"][1]))
    start = record.positions[0]
    out = []
    for s in record.agent.steps:
        if s.target is None:
            continue
        xy = s.subgoal if s.subgoal is not None else nodes.get(int(s.target))
        if xy is None:
            continue
        out.append((int(s.target), episode_to_world(start, start_yaw, xy)[0]))
    return out


def goal_reached(world: Any, positions: np.ndarray, success_distance_m: float) -> bool:
    """Whether any position (T + 1, 3) lies within ``success_distance_m`` (geodesic) of a
    goal view point. Introduced in notebook 07."""
    uniq = np.unique(np.round(np.asarray(positions, dtype=float), 4), axis=0)
    return any(float(world.geodesic_distance_to_goal(p)) < success_distance_m for p in uniq)


def episode_facts(
    world: Any,
    episode: Any,
    record: EpisodeRecord,
    goal_pixels: Sequence[int],
    frame_pixels: int,
    stop_kind: str,
    success: bool,
    distance_to_goal_m: float,
    config: FailureConfig | None = None,
) -> EpisodeFacts:
    """The facts :func:`~t2nav.evaluation.metrics.failures.failure_class` reads.

    Parameters
    ----------
    world : the World the episode ran in, still on it
    episode : the episode (``goal_object_id``, ``start_yaw``)
    record : its EpisodeRecord
    goal_pixels : (T + 1,) int, goal pixels of each frame; frame_pixels : int, H * W
    stop_kind : str, the line's (:func:`t2nav.evaluation.runs.episode.stop_kind`)
    success : bool, success at ``config.success_distance_m``
    distance_to_goal_m : float, final distance to the nearest view point, metres

    Introduced in notebook 07.
    """
    cfg = config or FailureConfig()
    goal_id = int(episode.goal_object_id)
    dist = _goal_distance(world, goal_id)
    start_yaw = getattr(episode, "start_yaw", None)
    goal_nodes: set[int] = set()
    if dist is not None and start_yaw is not None:
        for node, xz in target_positions(record, float(start_yaw)):
            if float(dist(xz[None, :])[0]) <= cfg.targeted_within_m:
                goal_nodes.add(node)
    log = record.agent
    dropped = bool(goal_nodes & set(int(n) for n in log.rejected)) or any(
        v.node in goal_nodes and not v.accepted for v in log.verifications
    )
    stop_xz = record.positions[-1][[0, 2]]
    twin, other = _instance_distances(world, goal_id, stop_xz)
    goal_m = math.inf if dist is None else float(dist(stop_xz[None, :])[0])
    return EpisodeFacts(
        stop_kind=stop_kind,
        success=bool(success),
        distance_to_goal_m=float(distance_to_goal_m),
        goal_frames_seen=frames_seen(goal_pixels, frame_pixels, cfg),
        targeted=bool(goal_nodes),
        goal_dropped=dropped,
        goal_reached=goal_reached(world, record.positions, cfg.success_distance_m),
        goal_object_m=goal_m,
        lookalike_m=twin,
        other_instance_m=other,
    )
