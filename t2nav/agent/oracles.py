"""The agent's side of the component oracles: recognition and loop truth from the channel.

Only an agent whose configuration names an oracle axis holds an :class:`AgentOracle`
(:meth:`t2nav.agent.agent.T2NavAgent.open_oracle`); every other part of the agent sees what it
sees without one. The truth comes from :class:`t2nav.core.oracle.OracleChannel`, which the
evaluation fills before each step.

- **Recognition** (``AgentConfig.recognition = "oracle"``): the detection of this frame whose
  mask has the highest IoU with the channel's goal-instance mask, if that IoU is at least
  ``AgentConfig.recognition_iou`` (0.5, the usual detection-match IoU), is the goal; the
  scene-graph node it merges into is marked as the goal for the rest of the episode. The
  matcher's candidate scores and the decision scores the navigator targets and verifies with
  (and its final guess) become 1.0 for goal nodes and 0.0 for every other candidate, so the
  verifier accepts exactly the goal. TeRM still folds these scores; it has no recognition
  left to do.
- **Loops** (``AgentConfig.loops = "oracle"``): the channel says when a step is a true revisit
  of an earlier step's place (:mod:`t2nav.evaluation.metrics.loops`'s definition), and the
  loop response (whichever ``NavigatorConfig.loop_response`` selects) is triggered at the
  agent's own pose of the revisited step, with confidence 1.0; the detector does not run.
  When it fires is ``AgentConfig.loops_oracle_fires``:

  - ``"per_event"`` (the default since issue 27): at the first step of every exploring
    revisit event, a run of consecutive revisit steps during which the navigator is
    exploring (its mode after the previous step's decision, the mode it explores with). A
    run of revisit steps that leaves exploring and comes back fires again.
  - ``"per_run"`` (benchmark v3's lines, :data:`t2nav.agent.canonical.BEFORE`): once per run
    of consecutive revisit steps, at its first step in exploring mode.

Introduced in notebook 07.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from t2nav.core.oracle import OracleChannel
from t2nav.core.record import LoopEvent, StepRecord

__all__ = ["ORACLE_FIRES", "AgentOracle", "best_iou"]

#: When the loops oracle triggers the loop response (``AgentConfig.loops_oracle_fires``).
ORACLE_FIRES = ("per_event", "per_run")


def best_iou(masks: Sequence[np.ndarray], target: np.ndarray | None) -> tuple[int | None, float]:
    """Index of the mask with the highest IoU with ``target`` and that IoU.

    Parameters
    ----------
    masks : sequence of (H, W) bool arrays (one frame's detections)
    target : (H, W) bool array or None

    Returns
    -------
    (index or None, IoU in [0, 1]); None when there is no mask or ``target`` is empty.

    Introduced in notebook 07.
    """
    if target is None or not np.any(target) or not len(masks):
        return None, 0.0
    t = np.asarray(target, dtype=bool)
    best, best_v = None, 0.0
    for j, m in enumerate(masks):
        m = np.asarray(m, dtype=bool)
        if m.shape != t.shape:
            raise ValueError(f"best_iou: mask {j} has shape {m.shape}, the goal mask {t.shape}")
        union = int((m | t).sum())
        v = int((m & t).sum()) / union if union else 0.0
        if v > best_v:
            best, best_v = j, v
    return best, best_v


class AgentOracle:
    """Recognition and loop truth of one episode, read from an :class:`OracleChannel`.

    Parameters
    ----------
    channel : OracleChannel, filled by the evaluation before each step
    recognition : bool, use its goal masks
    loops : bool, use its revisits
    iou : float, IoU at which a detection is the goal
    fires : str, ``"per_event"`` or ``"per_run"`` (:data:`ORACLE_FIRES`, module docstring)

    Introduced in notebook 07.
    """

    def __init__(
        self,
        channel: OracleChannel,
        recognition: bool,
        loops: bool,
        iou: float,
        fires: str = "per_event",
    ) -> None:
        if fires not in ORACLE_FIRES:
            raise ValueError(f"loop oracle: fires must be one of {ORACLE_FIRES}, got {fires!r}")
        if recognition and not channel.carries_goal:
            raise ValueError("recognition oracle: the channel carries no goal mask")
        if loops and not channel.carries_revisits:
            raise ValueError("loop oracle: the channel carries no revisits")
        self.channel = channel
        self.recognition, self.loops, self.iou = bool(recognition), bool(loops), float(iou)
        self.goal_nodes: set[int] = set()
        self.fires = fires
        self._event_open = False
        self._responded = False

    def _current(self, step: int) -> OracleChannel:
        if self.channel.step != step:
            raise ValueError(
                f"oracle channel holds step {self.channel.step}, the agent acts at step {step}: "
                "the evaluation must fill it before every act"
            )
        return self.channel

    def goal_detection(self, step: int, detections) -> object | None:
        """The detection of this frame that is the goal instance, or None."""
        mask = self._current(step).goal_mask
        j, v = best_iou([d.mask for d in detections], mask)
        return detections[j] if j is not None and v >= self.iou else None

    def note_seen(self, seen, goal_det) -> None:
        """Mark the node the goal detection merged into (``seen``: [(node id, detection)])."""
        if goal_det is None:
            return
        for nid, det in seen:
            if det is goal_det:
                self.goal_nodes.add(int(nid))

    def scores(self, scores: dict[int, float], exclude=()) -> dict[int, float]:
        """``scores`` replaced by the truth: 1.0 for goal nodes (added when missing and not in
        ``exclude``), 0.0 for every other candidate."""
        out = {k: (1.0 if k in self.goal_nodes else 0.0) for k in scores}
        for k in self.goal_nodes:
            if k not in out and k not in exclude:
                out[k] = 1.0
        return out

    def loop(self, step: int, mode: str, steps: Sequence[StepRecord]) -> LoopEvent | None:
        """The loop event to respond to at ``step`` (navigator ``mode``), or None."""
        rv = self._current(step).revisit
        if rv is None:
            self._event_open = self._responded = False
            return None
        if not self._event_open:
            self._event_open, self._responded = True, False
        if mode != "exploring":
            if self.fires == "per_event":  # the exploring event ends here
                self._responded = False
            return None
        if self._responded:
            return None
        t, s = (int(x) for x in rv)
        if t != step or not 0 <= s < len(steps):
            raise ValueError(f"oracle revisit {rv} at step {step}: not (this step, a past step)")
        self._responded = True
        x, y = steps[s].pose[:2]
        return LoopEvent(t, s, (float(x), float(y)), 1.0, 0.0)
