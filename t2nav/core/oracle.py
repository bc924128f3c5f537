"""The oracle channels: the only ways world truth reaches an agent.

- :class:`TruthChannel`: the world's :class:`~t2nav.core.contracts.Truth` of each step, for an
  agent whose detector reads ids (``reads_ids = True``, the oracle detector). The episode loop
  (:func:`t2nav.agent.episode.run_episode`) opens it for such an agent only
  (:func:`t2nav.agent.episode.open_truth_channel`) and writes each step's truth into it before
  the agent acts; every other agent receives the sensors alone.
- :class:`OracleChannel`: what the evaluation tells an agent that runs a component oracle.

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

Introduced in notebook 07.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from t2nav.core.contracts import Truth

__all__ = ["OracleChannel", "TruthChannel"]


@dataclass
class TruthChannel:
    """This step's world truth, written by the episode loop, read by an id-reading detector.

    Attributes
    ----------
    step : int, the step ``truth`` belongs to (-1 before the first observation)
    truth : Truth or None, the world's truth of that step (None before the first observation)

    Introduced in notebook 05.
    """

    step: int = -1
    truth: Truth | None = None

    def current(self, step: int) -> Truth:
        """The truth of step ``step``.

        Raises
        ------
        ValueError
            If the channel holds no truth, or the truth of another step.
        """
        if self.truth is None or self.step != int(step):
            raise ValueError(
                f"TruthChannel: no truth for step {step} (the channel holds step {self.step}); "
                "the episode loop writes it before each act (t2nav.agent.episode.run_episode)"
            )
        return self.truth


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

    Introduced in notebook 07.
    """

    step: int = -1
    goal_mask: np.ndarray | None = None
    revisit: tuple[int, int] | None = None
    carries_goal: bool = False
    carries_revisits: bool = False
