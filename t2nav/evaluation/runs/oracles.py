"""The evaluation's side of the component oracles: world truth into the agent's oracle channel.

:func:`oracle_episode` is the ``episode_fn`` of a job whose configuration names an oracle axis
(:func:`t2nav.evaluation.runs.job.build_job` picks it; every other job runs
:func:`t2nav.agent.episode.run_episode`, and its agent never receives a channel). It opens an
:class:`~t2nav.core.oracle.OracleChannel` on the agent and runs the episode in an
:class:`OracleWorld`, which fills the channel from the world before every ``act``:

- **goal mask** (``recognition: oracle``): the pixels of the world's id pass equal to the
  episode's ``goal_object_id``. The job renders the id pass for this (:attr:`EvalJob.render_ids`)
  even under learned perception; it stays in the frame's truth, which the episode loop keeps
  from a learned agent (:func:`t2nav.agent.episode.observe`): a learned agent still gets no
  id image.
- **revisits** (``loops: oracle``): :class:`OnlineRevisits` applies
  :func:`t2nav.topology.revisits.true_revisits`'s definition (r = 1.0 m, k = 30 steps, away
  2.0 m) to the world positions as they come, giving the revisited step, never a position.

Introduced in notebook 07.
"""

from __future__ import annotations

import numpy as np

from t2nav.agent.episode import run_episode
from t2nav.core.oracle import OracleChannel
from t2nav.topology.revisits import AWAY_M, MIN_GAP_STEPS, REVISIT_RADIUS_M

__all__ = ["OnlineRevisits", "OracleWorld", "oracle_episode"]

_NEVER = np.iinfo(np.int64).max


class OnlineRevisits:
    """True revisits one position at a time (the same steps as ``true_revisits``).

    Parameters
    ----------
    r, k, away : return radius (m), minimum gap (steps), excursion distance (m)

    Introduced in notebook 07.
    """

    def __init__(
        self, r: float = REVISIT_RADIUS_M, k: int = MIN_GAP_STEPS, away: float = AWAY_M
    ) -> None:
        self.r, self.k, self.away = float(r), int(k), float(away)
        self._xz = np.zeros((0, 2))
        self._first_away = np.zeros(0, dtype=np.int64)

    def add(self, xz) -> tuple[int, int] | None:
        """Add the next position ``xz`` (2,) m; ``(t, s)`` when step ``t`` revisits the place
        of step ``s`` (the nearest such earlier step, ties the earliest), else None."""
        p = np.asarray(xz, dtype=np.float64).reshape(2)
        t = len(self._xz)
        d = np.sqrt(((self._xz - p) ** 2).sum(axis=1))  # (t,) metres
        newly = (self._first_away == _NEVER) & (d > self.away)
        self._first_away[newly] = t
        ok = (np.arange(t) <= t - self.k) & (d <= self.r) & (self._first_away < t)
        self._xz = np.vstack([self._xz, p[None, :]])
        self._first_away = np.append(self._first_away, _NEVER)
        if not ok.any():
            return None
        cand = np.flatnonzero(ok)
        return t, int(cand[np.argmin(d[cand])])


class OracleWorld:
    """A world whose observations fill an :class:`OracleChannel` before the agent sees them.

    Parameters
    ----------
    world : World
    channel : OracleChannel (its ``carries_*`` flags say what to fill)
    goal_id : int, the episode's ``goal_object_id`` (the world's instance id of the goal)

    The frames pass through unchanged (the same objects): the episode loop divides them.

    Introduced in notebook 07.
    """

    def __init__(self, world, channel: OracleChannel, goal_id: int) -> None:
        self.world, self.channel = world, channel
        self.goal_id = int(goal_id)
        self.revisits = OnlineRevisits()
        self._t = -1

    def _fill(self, obs):
        self._t += 1
        ch = self.channel
        ch.step = self._t
        if ch.carries_goal:
            if obs.instance_ids is None:
                raise ValueError(
                    "recognition oracle: the world rendered no id pass (the job must render "
                    "it, EvalJob.render_ids)"
                )
            ch.goal_mask = np.asarray(obs.instance_ids) == self.goal_id
        if ch.carries_revisits:
            xyz = np.asarray(self.world.agent_position(), dtype=float)
            ch.revisit = self.revisits.add(xyz[[0, 2]])
        return obs

    def reset(self, episode):
        """Reset the world and fill the channel for step 0."""
        self._t = -1
        self.revisits = OnlineRevisits()
        return self._fill(self.world.reset(episode))

    def step(self, action: int):
        """Step the world and fill the channel for the next step."""
        return self._fill(self.world.step(action))

    @property
    def episode_over(self) -> bool:
        return self.world.episode_over

    def agent_position(self) -> np.ndarray:
        return self.world.agent_position()

    def geodesic_distance_to_goal(self, position=None) -> float:
        return self.world.geodesic_distance_to_goal(position)

    def close(self) -> None:
        self.world.close()


def oracle_episode(world, episode, agent, seed: int = 0, max_steps=None, callback=None):
    """:func:`~t2nav.agent.episode.run_episode` with the agent's oracle channel open.

    The channel carries the goal mask when ``agent.config.recognition`` is ``"oracle"`` and
    the revisits when its loop mode is; an agent configured with neither refuses it.

    Introduced in notebook 07.
    """
    cfg = agent.config
    channel = OracleChannel(
        carries_goal=cfg.recognition == "oracle", carries_revisits=cfg.loop_mode() == "oracle"
    )
    agent.open_oracle(channel)
    goal_id = int(episode.goal_object_id)
    wrapped = OracleWorld(world, channel, goal_id)
    return run_episode(wrapped, episode, agent, seed=seed, max_steps=max_steps, callback=callback)
