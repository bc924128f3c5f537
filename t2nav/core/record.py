"""The episode record: what one episode leaves behind, as one versioned, typed schema.

The agent fills an :class:`AgentLog` while it acts; :func:`t2nav.agent.episode.run_episode`
wraps it with what the world saw (actions, world positions, timings) into an
:class:`EpisodeRecord`. Evaluation, figures and notebooks read these fields by name: no
reader ever guesses a key. ``to_dict`` / ``from_dict`` give the JSON form (logs on disk);
a record of another :data:`RECORD_SCHEMA` is refused with a clear error.

Introduced in notebook 05 (the agent's log) and notebook 06 (the runner's records).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from t2nav.core.jsonio import to_jsonable

__all__ = [
    "RECORD_SCHEMA",
    "AgentLog",
    "EpisodeRecord",
    "LEGACY_MODE",
    "LoopEvent",
    "MODES",
    "STOP_KINDS",
    "RunTimings",
    "StepRecord",
    "Verification",
]

#: Version of the record schema; bump when a field changes meaning. Schema 3 adds
#: ``StepRecord.mode``; a schema-2 record is still read, its steps' mode :data:`LEGACY_MODE`.
RECORD_SCHEMA = 3

#: The navigator's modes, one per step (``StepRecord.mode``): heading for frontiers, walking to
#: a targeted candidate, framing and judging it within the stop distance, the final guess.
MODES = ("exploring", "approaching", "verifying", "final_guess")

#: The mode of a step read from a schema-2 record, which did not log it.
LEGACY_MODE = "unknown"

#: How an episode ended: STOP after a passed verification, STOP on the final guess (no
#: threshold), or no STOP at all (step budget spent).
STOP_KINDS = ("verified", "final_guess", "none")


@dataclass(frozen=True)
class LoopEvent:
    """One TSLC loop detection.

    Attributes
    ----------
    t : int, step of the detection
    matched_step : int, step of the matched earlier signature
    matched_xy : (2,) float, episode-frame position of the matched signature, metres
    confidence : float, ``exp(-d_min / theta_W)``
    distance : float, combined signature distance ``d_min``

    Introduced in notebook 05.
    """

    t: int
    matched_step: int
    matched_xy: tuple[float, float]
    confidence: float
    distance: float


@dataclass(frozen=True)
class Verification:
    """One check of a candidate before STOP.

    Attributes
    ----------
    t : int, step
    node : int, scene-graph node id of the candidate
    score : float, its decision score at the check
    accepted : bool, STOP was called
    final_guess : bool, the check happened during the final guess (no threshold applied)

    Introduced in notebook 05.
    """

    t: int
    node: int
    score: float
    accepted: bool
    final_guess: bool


@dataclass(frozen=True)
class StepRecord:
    """What the agent decided at one step.

    Attributes
    ----------
    t : int, step index (0-based)
    pose : (3,) float, (x m, y m, theta rad) in the episode frame
    action : int, :class:`t2nav.core.contracts.Action`
    stage : str, matching stage ``"none" | "partial" | "full"``
    overlap : float, goal-graph / scene-graph overlap in [0, 1]
    target : int or None, targeted candidate node
    subgoal : (2,) float or None, episode-frame sub-goal, metres
    beliefs : dict of str node id -> float, decision scores of the goal-category candidates
    n_nodes : int, scene-graph size
    ms : dict of part name -> float, wall time of each part of the step, milliseconds
    loop : LoopEvent or None, the detection made at this step
    final_guess : int or None, the node chosen as final guess at this step
    mode : str, the navigator's mode after this step's decision, one of :data:`MODES`
        (:data:`LEGACY_MODE` only in a record read from schema 2)

    Introduced in notebook 05.
    """

    t: int
    pose: tuple[float, float, float]
    action: int
    stage: str
    overlap: float
    target: int | None
    subgoal: tuple[float, float] | None
    beliefs: dict[str, float]
    n_nodes: int
    ms: dict[str, float]
    loop: LoopEvent | None = None
    final_guess: int | None = None
    mode: str = "exploring"

    def __post_init__(self) -> None:
        if self.mode not in MODES and self.mode != LEGACY_MODE:
            raise ValueError(f"StepRecord.mode must be one of {MODES}, got {self.mode!r}")


@dataclass
class AgentLog:
    """The agent's own account of one episode (:meth:`t2nav.core.contracts.Agent.episode_log`).

    Attributes
    ----------
    config : dict, the agent's configuration summary (switches, encoder, detector)
    seed : int
    goal_graph : dict, the goal graph built from the goal image (``GoalGraph.to_dict()``)
    goal_encode_s : float, seconds spent building the goal graph
    steps : list of StepRecord
    loop_detections : list of LoopEvent
    verifications : list of Verification
    timings : dict of part name -> float, seconds summed over the episode
    rejected : list of int, candidate nodes rejected by verification or budget
    n_encoded : int, crops the encoder embedded
    scene_graph : dict or None, final scene-graph snapshot (``SceneGraph.snapshot()``)
    perception : str, ``"oracle"`` or ``"learned"`` (``AgentConfig.detector.name``)
    stop_kind : str, one of :data:`STOP_KINDS`

    Introduced in notebook 05.
    """

    config: dict[str, Any]
    seed: int
    goal_graph: dict[str, Any]
    goal_encode_s: float = 0.0
    steps: list[StepRecord] = field(default_factory=list)
    loop_detections: list[LoopEvent] = field(default_factory=list)
    verifications: list[Verification] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    rejected: list[int] = field(default_factory=list)
    n_encoded: int = 0
    scene_graph: dict[str, Any] | None = None
    perception: str = "oracle"
    stop_kind: str = "none"

    def __post_init__(self) -> None:
        if self.stop_kind not in STOP_KINDS:
            raise ValueError(
                f"AgentLog.stop_kind must be one of {STOP_KINDS}, got {self.stop_kind!r}"
            )

    @property
    def n_steps(self) -> int:
        """Number of actions the agent chose."""
        return len(self.steps)

    def frontier_goals(self) -> np.ndarray:
        """Frontier goals in the order chosen, (k, 2) episode-frame metres.

        A step's ``subgoal`` while no candidate is targeted is a frontier; repeats dropped.
        """
        pts: list[tuple[float, float]] = []
        for rec in self.steps:
            if rec.subgoal is None or rec.target is not None:
                continue
            xy = (float(rec.subgoal[0]), float(rec.subgoal[1]))
            if not pts or np.hypot(pts[-1][0] - xy[0], pts[-1][1] - xy[1]) > 1e-6:
                pts.append(xy)
        return np.asarray(pts, dtype=np.float64).reshape(-1, 2)


@dataclass(frozen=True)
class RunTimings:
    """Wall-clock split of one episode run, seconds.

    Attributes
    ----------
    world_s : float, rendering and physics (reset included)
    agent_s : float, the agent's ``act`` calls
    reset_s : float, the agent's ``reset`` (goal graph)
    steps : int
    steps_per_s : float or None

    Introduced in notebook 05.
    """

    world_s: float
    agent_s: float
    reset_s: float
    steps: int
    steps_per_s: float | None


@dataclass
class EpisodeRecord:
    """One finished episode: the world's view (positions, actions) and the agent's log.

    Attributes
    ----------
    episode_id : str
    actions : list of int, the actions taken
    positions : (T + 1, 3) float array, world positions in metres, the start first (for
        metrics only; never shown to the agent)
    agent : AgentLog
    timings : RunTimings
    schema : int, :data:`RECORD_SCHEMA`

    Introduced in notebook 05.
    """

    episode_id: str
    actions: list[int]
    positions: np.ndarray
    agent: AgentLog
    timings: RunTimings
    schema: int = RECORD_SCHEMA

    def __post_init__(self) -> None:
        self.positions = np.asarray(self.positions, dtype=np.float64).reshape(-1, 3)
        if len(self.positions) != len(self.actions) + 1:
            raise ValueError(
                f"EpisodeRecord {self.episode_id!r}: positions must be (T + 1, 3) for "
                f"T = {len(self.actions)} actions, got {self.positions.shape}"
            )

    @property
    def stopped(self) -> bool:
        """True when the last action was STOP."""
        return bool(self.actions) and int(self.actions[-1]) == 0

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON form (numpy arrays become lists, non-finite floats None)."""
        return to_jsonable(dataclasses.asdict(self))

    @classmethod
    def from_dict(cls, doc: dict[str, Any], source: str = "record") -> EpisodeRecord:
        """Inverse of :meth:`to_dict`; ``source`` (e.g. a file name) goes into errors."""
        schema = doc.get("schema")
        if schema not in (2, RECORD_SCHEMA):
            raise ValueError(
                f"{source}: field 'schema' is {schema!r}; this kit reads schema {RECORD_SCHEMA}"
                " (and 2)"
            )
        try:
            a = dict(doc["agent"])
            steps = []
            for s in a.pop("steps", []):
                s = dict(s)
                s["pose"] = _tuple(s["pose"])
                s["subgoal"] = _tuple(s.get("subgoal"))
                if s.get("loop") is not None:
                    s["loop"] = _loop_event(s["loop"])
                if schema == 2:
                    s["mode"] = LEGACY_MODE
                steps.append(StepRecord(**s))
            agent = AgentLog(
                steps=steps,
                loop_detections=[_loop_event(e) for e in a.pop("loop_detections", [])],
                verifications=[Verification(**v) for v in a.pop("verifications", [])],
                **a,
            )
            return cls(
                episode_id=str(doc["episode_id"]),
                actions=[int(x) for x in doc["actions"]],
                positions=np.asarray(doc["positions"], dtype=np.float64),
                agent=agent,
                timings=RunTimings(**doc["timings"]),
                schema=int(schema),
            )
        except (KeyError, TypeError) as exc:
            raise ValueError(f"{source}: not an episode record ({exc})") from exc


def _tuple(v: Any) -> tuple | None:
    """A JSON list back to the tuple a fresh record holds (None stays None)."""
    return None if v is None else tuple(float(x) for x in v)


def _loop_event(doc: dict[str, Any]) -> LoopEvent:
    doc = dict(doc)
    doc["matched_xy"] = _tuple(doc["matched_xy"])
    return LoopEvent(**doc)
