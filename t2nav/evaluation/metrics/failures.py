"""Why an episode failed: one class per episode, from world truth the agent never sees.

Computed after the episode by the scorer (:func:`failure_class`, facts gathered by
:func:`t2nav.evaluation.metrics.goal_truth.episode_facts`) and written as the result line's
``failure`` field with ``goal_frames_seen`` and ``goal_reached`` beside it.

Terms
-----
- **seen**: the goal instance covered at least ``FailureConfig.seen_fraction`` of an agent
  frame (0.5%, 96 of 160 x 120 pixels), counted from an id pass only the scorer reads
  (:mod:`t2nav.evaluation.runs.visibility`); ``goal_frames_seen`` counts such frames.
- **targeted**: at some step the agent's target node (``StepRecord.target``, at its position
  ``StepRecord.subgoal``, else the node's final scene-graph position) lay within
  ``FailureConfig.targeted_within_m`` (0.5 m) of the goal object's footprint.
- **reached**: the agent stood within the success distance (1.0 m, geodesic) of one of the
  goal's view points at some step (``goal_reached``).
- **at an instance**: the stop position lies within ``FailureConfig.instance_reach_m``
  (2.0 m) of the instance's footprint, and that instance is the nearest one of the goal's
  category: the success distance beyond the 1.0 m view-point radius the episode generator
  uses (``GenerateConfig.view_radius_m``), so it is the twin's analogue of success.
  A **twin** (look-alike) has the goal's category, mesh and colour
  (:func:`t2nav.worlds.generate.goals.lookalikes`).

Classes, in order of precedence (the first that applies)
--------------------------------------------------------
Successes (STOP within 1.0 m of a view point):

1. ``verified``: STOP after a passed verification;
2. ``final_guess``: STOP on the final guess (no threshold passed).

Failures:

3. ``stopped_at_lookalike``: STOP at a twin of the goal;
4. ``stopped_at_other_instance``: STOP at another instance of the goal's category, no twin;
5. ``stopped_near``: STOP within ``near_distance_m`` (2.0 m) of a goal view point, outside
   the success distance;
6. ``targeted_rejected``: the agent reached the goal, targeted it and dropped it (its
   verification rejected the goal node, or the node was given up), and never stopped there;
   whatever the ending;
7. ``budget_spent_seen``: no STOP (step budget spent), the goal was seen;
8. ``budget_spent_unseen``: no STOP, the goal was never seen;
9. ``never_seen``: STOP elsewhere, the goal was never seen;
10. ``seen_not_targeted``: STOP elsewhere, the goal was seen but never targeted;
11. ``stopped_elsewhere``: STOP elsewhere after the goal was seen and targeted (not reached
    and dropped).

Classes 9 to 11 split the stops away from every instance by how far the agent got with the
goal; a budget-spent episode is split only by sight (7, 8). Worlds without a scene spec
(HM3D) give no other instances: classes 3 and 4 do not occur there, and the goal is its
centre point (radius 0).

Introduced in notebook 07.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "FAILURE_CLASSES",
    "FAILURES",
    "SUCCESSES",
    "EpisodeFacts",
    "FailureConfig",
    "failure_class",
    "frames_seen",
]

#: The two success classes (the line's ``stop_kind`` of a success).
SUCCESSES = ("verified", "final_guess")

#: The failure classes, in order of precedence.
FAILURES = (
    "stopped_at_lookalike",
    "stopped_at_other_instance",
    "stopped_near",
    "targeted_rejected",
    "budget_spent_seen",
    "budget_spent_unseen",
    "never_seen",
    "seen_not_targeted",
    "stopped_elsewhere",
)

#: Every class, successes first: the values of a line's ``failure`` field.
FAILURE_CLASSES = SUCCESSES + FAILURES


@dataclass(frozen=True)
class FailureConfig:
    """The scorer's criteria (part of the result schema: changing one is a schema bump).

    Introduced in notebook 07.
    """

    seen_fraction: float = 0.005  # design: share of a frame; the generator's context share
    targeted_within_m: float = 0.5  # design: node position to the goal footprint
    success_distance_m: float = 1.0  # paper: the success distance the classes refer to
    near_distance_m: float = 2.0  # design (issue 18): "near" is within 2 m of a view point
    instance_reach_m: float = 2.0  # design: 1.0 m view radius + 1.0 m success distance

    def __post_init__(self) -> None:
        if not 0.0 < self.seen_fraction <= 1.0:
            raise ValueError(
                f"FailureConfig.seen_fraction must be in (0, 1], got {self.seen_fraction!r}"
            )
        for name in ("targeted_within_m", "success_distance_m", "instance_reach_m"):
            if not getattr(self, name) > 0:
                raise ValueError(f"FailureConfig.{name} must be > 0, got {getattr(self, name)!r}")
        if not self.near_distance_m > self.success_distance_m:
            raise ValueError(
                f"FailureConfig.near_distance_m ({self.near_distance_m!r}) must exceed "
                f"success_distance_m ({self.success_distance_m!r})"
            )


@dataclass(frozen=True)
class EpisodeFacts:
    """What the scorer knows about one finished episode (world truth, never the agent's).

    Attributes
    ----------
    stop_kind : str, ``verified``, ``final_guess`` or ``none`` (no STOP)
    success : bool, STOP within the success distance of a view point
    distance_to_goal_m : float, final geodesic distance to the nearest view point, metres
    goal_frames_seen : int, agent frames in which the goal was seen
    targeted : bool, a target node lay within ``targeted_within_m`` of the goal at some step
    goal_dropped : bool, a node that was targeted as the goal was rejected or given up
    goal_reached : bool, within the success distance of a view point at some step
    goal_object_m : float, stop position to the goal's footprint, metres
    lookalike_m : float, stop position to the nearest twin's footprint (inf: no twin)
    other_instance_m : float, stop position to the nearest other same-category instance
        that is no twin (inf: none)

    Introduced in notebook 07.
    """

    stop_kind: str
    success: bool
    distance_to_goal_m: float
    goal_frames_seen: int
    targeted: bool
    goal_dropped: bool
    goal_reached: bool
    goal_object_m: float = math.inf
    lookalike_m: float = math.inf
    other_instance_m: float = math.inf


def frames_seen(goal_pixels, frame_pixels: int, config: FailureConfig | None = None) -> int:
    """Frames whose goal pixels reach ``config.seen_fraction`` of ``frame_pixels``.

    Parameters
    ----------
    goal_pixels : (T + 1,) int, goal pixels of each agent frame
    frame_pixels : int, pixels of one frame (H * W)

    Introduced in notebook 07.
    """
    cfg = config or FailureConfig()
    px = np.asarray(goal_pixels, dtype=np.int64).reshape(-1)
    if px.size and int(frame_pixels) < 1:
        raise ValueError(f"frame_pixels must be >= 1, got {frame_pixels!r}")
    if np.any(px < 0):
        raise ValueError("goal_pixels must be >= 0")
    return int(np.count_nonzero(px >= cfg.seen_fraction * int(frame_pixels)))


def _stop_at_instance(f: EpisodeFacts, cfg: FailureConfig) -> str | None:
    """The instance class of a wrong STOP, if the nearest instance is not the goal."""
    twin, other = float(f.lookalike_m), float(f.other_instance_m)
    nearest = min(twin, other)
    if not nearest < cfg.instance_reach_m or nearest >= float(f.goal_object_m):
        return None
    return "stopped_at_lookalike" if twin <= other else "stopped_at_other_instance"


def failure_class(facts: EpisodeFacts, config: FailureConfig | None = None) -> str:
    """The class of one episode (:data:`FAILURE_CLASSES`; the module docstring's order).

    Raises
    ------
    ValueError
        For a ``stop_kind`` outside verified / final_guess / none, or a success without STOP.

    Introduced in notebook 07.
    """
    cfg = config or FailureConfig()
    f = facts
    if f.stop_kind not in ("verified", "final_guess", "none"):
        raise ValueError(
            f"EpisodeFacts.stop_kind must be verified, final_guess or none, got {f.stop_kind!r}"
        )
    stopped = f.stop_kind != "none"
    if f.success:
        if not stopped:
            raise ValueError("EpisodeFacts: success without STOP (stop_kind 'none')")
        return f.stop_kind
    if stopped:
        at = _stop_at_instance(f, cfg)
        if at is not None:
            return at
        d = float(f.distance_to_goal_m)
        if math.isfinite(d) and d < cfg.near_distance_m:
            return "stopped_near"
    if f.goal_reached and f.targeted and f.goal_dropped:
        return "targeted_rejected"
    seen = int(f.goal_frames_seen) > 0
    if not stopped:
        return "budget_spent_seen" if seen else "budget_spent_unseen"
    if not seen:
        return "never_seen"
    return "stopped_elsewhere" if f.targeted else "seen_not_targeted"
