"""Goal visibility for the scorer: how many pixels of each agent frame showed the goal.

The failure breakdown (:mod:`t2nav.evaluation.metrics.failures`) needs to know whether the
goal instance was ever in view. That is world truth the agent must never receive, so it is
counted here, outside the agent, by :class:`GoalVisibility`, a wrapper around the World that
the evaluation hands to the episode loop (:meth:`t2nav.evaluation.runs.job.EvalJob.make_world`).

Where the id image comes from
-----------------------------
- A world built with a scorer-only id pass (:class:`t2nav.worlds.minihouse.MiniHouseWorld`
  with ``score_ids=True``, as the evaluation's factory builds it) exposes the frame's ids
  through ``scorer_ids()``; its frames carry no ids under learned perception
  (``render_ids=False``), so the world does exactly what it does without the wrapper.
- Otherwise the world frame's own ``instance_ids`` (oracle perception, worlds that always
  render their id pass): the :class:`~t2nav.core.contracts.WorldObservation`, truth included,
  which the episode loop divides only after this wrapper has counted it.
- A world that offers neither is refused with a clear error: a line without visibility
  would carry a failure class that was guessed.

The wrapper passes every observation through unchanged (the same object) and forwards every
other attribute to the wrapped world, so the agent's actions are identical with and without
it (tested under oracle and learned perception).

Introduced in notebook 07.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from t2nav.core.contracts import WorldObservation

__all__ = ["GoalVisibility"]


class GoalVisibility:
    """A World wrapper that counts the goal's pixels in every agent frame, for the scorer.

    Parameters
    ----------
    world : the World to wrap (any :class:`t2nav.core.contracts.World`)

    Attributes
    ----------
    goal_pixels : list of int, goal pixels of each agent frame of the episode, the reset's
        frame first (T + 1 entries after T steps)
    frame_pixels : int, pixels of one agent frame (H * W)

    Introduced in notebook 07.
    """

    def __init__(self, world: Any) -> None:
        self.world = world
        self.goal_pixels: list[int] = []
        self.frame_pixels = 0
        self._goal_id: int | None = None

    def _ids(self, obs: WorldObservation) -> np.ndarray:
        if getattr(self.world, "score_ids", False):
            return np.asarray(self.world.scorer_ids())
        if obs.instance_ids is not None:
            return np.asarray(obs.instance_ids)
        raise ValueError(
            f"world {type(self.world).__name__}: no id image for the scorer (its observations "
            "carry no instance_ids and it has no scorer-only id pass, score_ids=True); goal "
            "visibility cannot be measured"
        )

    def _count(self, obs: WorldObservation) -> WorldObservation:
        ids = self._ids(obs)
        self.frame_pixels = int(ids.size)
        self.goal_pixels.append(int(np.count_nonzero(ids == self._goal_id)))
        return obs

    def reset(self, episode: Any, *args: Any, **kwargs: Any) -> WorldObservation:
        """Start ``episode`` in the wrapped world and count its first frame."""
        goal = getattr(episode, "goal_object_id", None)
        if goal is None:
            raise ValueError(
                f"episode {getattr(episode, 'episode_id', '?')!r}: no field 'goal_object_id'; "
                "goal visibility needs the goal's instance id"
            )
        self._goal_id = int(goal)
        self.goal_pixels = []
        return self._count(self.world.reset(episode, *args, **kwargs))

    def step(self, action: int) -> WorldObservation:
        """Apply ``action`` in the wrapped world and count the new frame."""
        return self._count(self.world.step(action))

    @property
    def episode_over(self) -> bool:
        """The wrapped world's ``episode_over``."""
        return self.world.episode_over

    def __getattr__(self, name: str) -> Any:
        if name == "world":  # not yet set (unpickling): no recursion
            raise AttributeError(name)
        return getattr(self.world, name)
