"""The test scaffolding of ``tests/fakes.py``: the fake world moves and measures, the scripted
agent reaches the goal."""

from __future__ import annotations

import numpy as np
from fakes import FakeWorld, ScriptedAgent, fake_episodes, scripted_run_episode

from t2nav.core.contracts import Action


def test_fake_world_moves_and_measures():
    ep = fake_episodes(1)[0]
    w = FakeWorld()
    w.reset(ep)
    p0 = w.agent_position()
    w.step(Action.MOVE_FORWARD)
    assert np.isclose(np.linalg.norm(w.agent_position() - p0), 0.25)
    w.step(Action.STOP)
    assert w.episode_over


def test_scripted_agent_reaches_goal_mostly():
    eps = fake_episodes(8)
    dists = []
    for ep in eps:
        w = FakeWorld()
        out = scripted_run_episode(w, ep, ScriptedAgent(), seed=0)
        assert out.actions[-1] == int(Action.STOP)
        dists.append(w.geodesic_distance_to_goal())
    assert min(dists) < 0.2 and max(dists) < 1.0
