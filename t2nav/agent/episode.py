"""Drive one episode: ``reset``, then ``act`` / ``step`` until the world says it is over.

:func:`run_episode` is the one loop every caller uses (``t2nav run``, the evaluation runner,
the benchmark, notebook 05). It returns one :class:`t2nav.core.record.EpisodeRecord`: the
world positions the metrics need (start first, one per step, from
:meth:`World.agent_position`, never shown to the agent), the actions, the agent's own log and
wall-clock timings split into world (render + physics) and agent time.

It is also the one place where the world's :class:`~t2nav.core.contracts.WorldObservation` is
divided (:func:`observe`): the agent receives the :class:`~t2nav.core.contracts.Observation`,
and the :class:`~t2nav.core.contracts.Truth` goes into a
:class:`~t2nav.core.oracle.TruthChannel` that :func:`open_truth_channel` opens only for an
agent whose detector reads ids (``reads_ids = True``). A learned-perception agent gets no
channel, so nothing of the truth reaches it.

Introduced in notebook 05.
"""

from __future__ import annotations

import time

import numpy as np

from t2nav.core.contracts import Observation, WorldObservation, split_observation
from t2nav.core.oracle import TruthChannel
from t2nav.core.record import EpisodeRecord, RunTimings

__all__ = ["observe", "open_truth_channel", "run_episode"]


def open_truth_channel(agent) -> TruthChannel | None:
    """Open a :class:`~t2nav.core.oracle.TruthChannel` on ``agent`` if its detector reads ids.

    Returns the channel (after ``agent.open_truth(channel)``), or None for any agent whose
    ``reads_ids`` is not True: such an agent is never given the world's truth.

    Introduced in notebook 05.
    """
    if getattr(agent, "reads_ids", False) is not True:
        return None
    channel = TruthChannel()
    agent.open_truth(channel)
    return channel


def observe(frame: WorldObservation, channel: TruthChannel | None) -> Observation:
    """The agent's observation of ``frame``; its truth is written into ``channel`` (if any).

    Introduced in notebook 05.
    """
    obs, truth = split_observation(frame)
    if channel is not None:
        channel.step, channel.truth = int(obs.step), truth
    return obs


def run_episode(
    world, episode, agent, seed: int = 0, max_steps: int | None = None, callback=None
) -> EpisodeRecord:
    """Run ``agent`` on ``episode`` in ``world``.

    Parameters
    ----------
    world : World (:mod:`t2nav.core.contracts`)
    episode : an episode the world accepts (:class:`t2nav.worlds.episodes.Episode`)
    agent : Agent
    seed : int, passed to ``agent.reset``
    max_steps : int, optional extra cap on actions (the world's own budget still applies)
    callback : callable ``(step, frame, action)``, optional; called after each ``act`` with
        the world's :class:`~t2nav.core.contracts.WorldObservation` (the caller's, truth
        included; e.g. to keep a few frames for a figure)

    Returns
    -------
    EpisodeRecord (:mod:`t2nav.core.record`): ``actions``, ``positions`` ((T + 1, 3) world
    metres, start first), ``agent`` (the agent's :class:`~t2nav.core.record.AgentLog`),
    ``timings`` (:class:`~t2nav.core.record.RunTimings`), ``episode_id``; ``stopped``.

    Introduced in notebook 05.
    """
    channel = open_truth_channel(agent)
    t0 = time.perf_counter()
    frame = world.reset(episode)
    t_world = time.perf_counter() - t0
    t1 = time.perf_counter()
    agent.reset(observe(frame, channel), seed=seed)
    t_reset = time.perf_counter() - t1
    positions = [np.asarray(world.agent_position(), dtype=float).tolist()]
    actions: list[int] = []
    t_agent = 0.0
    while not world.episode_over:
        if max_steps is not None and len(actions) >= max_steps:
            break
        ta = time.perf_counter()
        action = int(agent.act(observe(frame, channel)))
        if callback is not None:
            callback(len(actions), frame, action)
        tb = time.perf_counter()
        frame = world.step(action)
        tc = time.perf_counter()
        t_agent += tb - ta
        t_world += tc - tb
        actions.append(action)
        positions.append(np.asarray(world.agent_position(), dtype=float).tolist())
    total = t_world + t_agent
    timings = RunTimings(
        world_s=round(t_world, 4),
        agent_s=round(t_agent, 4),
        reset_s=round(t_reset, 4),
        steps=len(actions),
        steps_per_s=round(len(actions) / total, 2) if total > 0 else None,
    )
    return EpisodeRecord(
        episode_id=str(getattr(episode, "episode_id", "")),
        actions=actions,
        positions=np.asarray(positions, dtype=np.float64),
        agent=agent.episode_log(),
        timings=timings,
    )
