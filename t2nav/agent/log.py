"""The agent's side of the episode record: its parts, its precision, its entries.

:class:`~t2nav.agent.agent.T2NavAgent` writes one :class:`t2nav.core.record.AgentLog` per
episode; the functions here build its entries from one step's values, rounded to the record's
precision (poses 0.1 mm, positions 1 mm, scores 1e-3, loop confidences 1e-4, step times
0.01 ms, episode times 0.1 ms), so that logs stay small and diff cleanly.

Introduced in notebook 05.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from t2nav.core.record import AgentLog, LoopEvent, StepRecord
from t2nav.navigation.decision import Decision

__all__ = ["STEP_PARTS", "TIMING_PARTS", "loop_event", "new_log", "rounded", "step_record"]

#: The parts of one step, in the order of Figure 2 (``StepRecord.ms``, milliseconds).
STEP_PARTS = ("perception", "mapping", "scene_graph", "matching", "memory", "loops", "decision")

#: The parts summed over the episode (``AgentLog.timings``, seconds); ``decision`` is split
#: into choosing frontiers and planning (the rest of a decision is negligible).
TIMING_PARTS = (
    "perception",
    "mapping",
    "scene_graph",
    "matching",
    "memory",
    "loops",
    "frontiers",
    "planning",
)


def rounded(values: Iterable[float], ndigits: int = 3) -> tuple[float, ...]:
    """Each value as a Python float rounded to ``ndigits`` decimals.

    Introduced in notebook 05.
    """
    return tuple(round(float(v), ndigits) for v in values)


def new_log(config, encoder: str, seed: int, goal_graph: dict[str, Any], goal_s: float):
    """An empty :class:`AgentLog` for an episode of an agent with ``config`` (AgentConfig).

    ``encoder`` is the encoder's name, ``goal_graph`` the goal graph's ``to_dict()`` and
    ``goal_s`` the seconds it took to build.

    Introduced in notebook 05.
    """
    return AgentLog(
        config={
            "use_term": config.use_term,
            "use_tslc": config.use_tslc,
            "encoder": encoder,
            "perception": config.detector.name,
            "verify_score": config.verify_threshold(),
            "recognition": config.recognition,
            "loops": config.loop_mode(),
        },
        perception=config.detector.name,
        seed=int(seed),
        goal_graph=goal_graph,
        goal_encode_s=round(goal_s, 4),
        timings={k: 0.0 for k in TIMING_PARTS},
    )


def step_record(
    step: int,
    pose,
    decision: Decision,
    stage: str,
    overlap: float,
    target: int | None,
    scores: dict[int, float],
    n_nodes: int,
    ms: dict[str, float],
    loop: LoopEvent | None,
    mode: str = "exploring",
) -> StepRecord:
    """The :class:`StepRecord` of one step.

    Parameters
    ----------
    step : int
    pose : (3,) float, (x m, y m, theta rad)
    decision : Decision, the navigator's
    stage : str, matching stage on the decision scores
    overlap : float, goal-graph overlap in [0, 1]
    target : int or None, the targeted node after the decision
    scores : dict of node id -> decision score
    n_nodes : int, scene-graph size
    ms : dict of part -> milliseconds
    loop : LoopEvent or None
    mode : str, the navigator's mode after the decision (:data:`t2nav.core.record.MODES`)

    Introduced in notebook 05.
    """
    sub = decision.subgoal
    return StepRecord(
        t=step,
        pose=rounded(pose, 4),
        action=int(decision.action),
        stage=stage,
        overlap=round(overlap, 3),
        target=target,
        subgoal=None if sub is None else rounded(sub),
        beliefs={str(k): round(v, 3) for k, v in sorted(scores.items())},
        n_nodes=n_nodes,
        ms=ms,
        loop=loop,
        final_guess=decision.final_guess,
        mode=mode,
    )


def loop_event(step: int, result) -> LoopEvent:
    """The :class:`LoopEvent` of a detection (a :class:`t2nav.topology.detector.LoopResult`).

    Introduced in notebook 05.
    """
    return LoopEvent(
        t=int(step),
        matched_step=int(result.match["step"]),
        matched_xy=rounded(result.match["position"]),
        confidence=round(float(result.confidence), 4),
        distance=round(float(result.match["distance"]), 4),
    )
