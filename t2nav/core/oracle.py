"""The component oracles' channel: what the evaluation tells an agent that runs an oracle axis.

The headroom runs of issue 18 (``recognition: oracle``, ``loops: oracle``) give the agent world
truth that no detector could give it, to measure how much a perfect component would add. That
truth reaches the agent through one object only, an :class:`OracleChannel`, which the
evaluation fills before every ``act`` (:mod:`t2nav.evaluation.runs.oracles`) and which the agent
accepts only when its configuration names an oracle axis
(:meth:`t2nav.agent.agent.T2NavAgent.open_oracle`). It carries no world id and no world
coordinate:

- ``goal_mask``: which pixels of this step's frame show the goal instance (from the world's id
  pass; the agent matches it to its own detections by IoU);
- ``revisit``: ``(t, s)`` when step ``t`` is a ground-truth revisit of the place of step ``s``
  (the agent looks up its own pose at ``s``).

Introduced in notebook 06.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["OracleChannel"]


@dataclass
class OracleChannel:
    """This step's oracle truth, written by the evaluation, read by the agent.

    Attributes
    ----------
    step : int, the step the values below belong to (-1 before the first observation)
    goal_mask : (H, W) bool or None, the goal instance's pixels in this step's frame (None
        when the channel does not carry recognition truth)
    revisit : (t, s) ints or None, this step ``t`` revisits the place of the earlier step ``s``
    carries_goal : bool, the evaluation fills ``goal_mask`` (recognition oracle)
    carries_revisits : bool, the evaluation fills ``revisit`` (loop oracle)

    Introduced in notebook 06.
    """

    step: int = -1
    goal_mask: np.ndarray | None = None
    revisit: tuple[int, int] | None = None
    carries_goal: bool = False
    carries_revisits: bool = False
