"""No frontier reachable: ``NavigatorConfig.no_frontier`` ("spin" of v3, "sample_goal" now).

The condition of the three val episodes that never moved (issue 25): the agent starts in a
gap the world lets it through (0.25 m wide, agent radius 0.10 m) but narrower than the
planner's margin (obstacles dilated by 2 cells of 5 cm, pooled to 10 cm), so frontiers exist
on the map but none has a finite path from the agent.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from t2nav.agent import AgentConfig, T2NavAgent, run_episode
from t2nav.core.contracts import Action
from t2nav.core.paths import DATA_DIR
from t2nav.evaluation.runs.lines import config_hash
from t2nav.evaluation.runs.resolved import agent_of, config_path, read_resolved
from t2nav.mapping.frontiers import Blacklist, find_frontiers
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.navigation.config import NavigatorConfig
from t2nav.navigation.exploration import FrontierExplorer
from t2nav.navigation.fallback import NoFrontierFallback
from t2nav.navigation.planner import Planner
from t2nav.perception.config import EncoderConfig
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.toy import ToyEpisode, ToyObject, ToyWorld

CELL = 0.05


def _corridor_map() -> OccupancyMap:
    """A 0.25 m wide explored corridor along x in [-0.5, 1.0) m around the agent at (0, 0):
    walls on the fine rows just outside y in [-0.1, 0.15), unknown beyond both ends."""
    occ = OccupancyMap(cell_m=CELL, size_m=8.0)
    c = occ.n // 2
    cols = slice(c - 10, c + 20)  # x in [-0.5, 1.0)
    occ.free_seen[c - 2 : c + 3, cols] = True  # five free rows: y in [-0.1, 0.15)
    occ.explored[c - 2 : c + 3, cols] = True
    for r in (c - 3, c + 3):
        occ.obstacle[r, cols] = True
        occ.explored[r, cols] = True
    return occ


def test_the_condition_frontiers_exist_but_none_is_reachable():
    occ, planner = _corridor_map(), Planner()
    fr = find_frontiers(occ, min_size=3)
    assert sorted(f.size for f in fr) == [5, 5]  # one 5-cell cluster at each end
    explorer = FrontierExplorer(planner, min_cells=3, interval_steps=10)
    empty = np.zeros((0, 2))
    assert not explorer.select(occ, np.zeros(2), 12, empty, np.zeros(0), Blacklist())
    assert explorer.xy is None  # "no frontier": every frontier cell has an infinite path
    pts = np.vstack([f.cells_xy for f in fr])
    fld = planner.field_from(occ, np.zeros(2), extra_xy=pts)
    assert not np.isfinite([fld.at(p) for p in pts]).any()
    assert np.isfinite(fld.dist).sum() <= 9  # the agent's cell and its freed neighbours


def test_spin_turns_and_sample_goal_heads_for_the_nearest_frontier():
    occ, planner = _corridor_map(), Planner()
    pose = np.zeros(3)
    spin = NoFrontierFallback("spin", planner, FrontierExplorer(planner, 3, 10), 4, 0.15)
    assert spin.act(occ, pose, 12) == (Action.TURN_LEFT, None)
    fb = NoFrontierFallback("sample_goal", planner, FrontierExplorer(planner, 3, 10), 4, 0.15)
    action, goal = fb.act(occ, pose, 12)
    assert fb.kind == "frontier"
    # the nearer end (x = -0.475, 10 cells away against 19), on the agent's row
    np.testing.assert_allclose(goal, [-0.475, 0.025])
    assert action == Action.TURN_LEFT  # facing +x: it turns toward the goal behind it
    assert fb.planner.factor == 1 and fb.planner.hard_cells == 0


def test_the_relaxed_frontier_is_for_an_enclosed_agent_only():
    planner = Planner()
    fb = NoFrontierFallback("sample_goal", planner, FrontierExplorer(planner, 3, 10), 4, 0.15)
    assert fb.enclosed(_corridor_map(), np.zeros(2), 0)  # <= 9 cells of 0.01 m^2 reachable
    # the room: 39 free rows and columns, 2 lost to the radius on each side: 35, i.e. 17 whole
    # 10 cm planning cells a side, 17^2 = 289 cells = 2.89 m^2 > 1 m^2
    field = planner.field_from(_closed_box(), np.zeros(2))
    assert np.isfinite(field.dist).sum() == 289
    assert not fb.enclosed(_closed_box(), np.zeros(2), 1)  # (solved once per step)


def _closed_box() -> OccupancyMap:
    """A fully explored 2 m x 2 m room (walls all round): no frontier anywhere."""
    occ = OccupancyMap(cell_m=CELL, size_m=8.0)
    c = occ.n // 2
    occ.explored[c - 20 : c + 21, c - 20 : c + 21] = True
    occ.free_seen[c - 20 : c + 21, c - 20 : c + 21] = True
    occ.obstacle[c - 20 : c + 21, c - 20 : c + 21] = True
    occ.obstacle[c - 19 : c + 20, c - 19 : c + 20] = False
    return occ


def _sampled(seed: int, bad=()):
    planner = Planner()
    explorer = FrontierExplorer(planner, 8, 10)
    explorer.bad.extend(np.asarray(b, dtype=float) for b in bad)
    fb = NoFrontierFallback("sample_goal", planner, explorer, 4, 0.15, seed=seed)
    _, goal = fb.act(_closed_box(), np.zeros(3), 20)
    return fb, goal


def test_without_any_frontier_a_seeded_goal_is_sampled_inside_the_room():
    planner = Planner()
    first = NoFrontierFallback("sample_goal", planner, FrontierExplorer(planner, 8, 10), 4, 0.15)
    # asked for a frontier only (before a final guess): none, so no goal and no move
    assert first.act(_closed_box(), np.zeros(3), 20, sample=False) == (Action.TURN_LEFT, None)
    assert first.goal is None and first.steps_active == 0
    fb, goal = _sampled(0)
    assert fb.kind == "sampled"
    assert np.all(np.abs(goal) < 0.95)  # inside the walls at +-0.95 .. 1.0 m
    assert fb.planner.field_from(_closed_box(), np.zeros(2)).at(goal) >= 1.0
    again = _sampled(0)[1]
    np.testing.assert_array_equal(goal, again)  # deterministic
    assert not np.array_equal(goal, _sampled(1)[1])  # the seed moves it
    assert np.hypot(*(_sampled(0, bad=[goal])[1] - goal)) >= 0.5  # a given-up goal is not redrawn


def test_the_field_refuses_other_values_and_spin_keeps_the_shipped_hash():
    with pytest.raises(ValueError, match="no_frontier"):
        NavigatorConfig(no_frontier="teleport")
    with pytest.raises(ValueError, match="no_frontier"):
        AgentConfig().with_values({"navigator.no_frontier": "wait"})
    shipped = DATA_DIR / "results/embedded_val/learned/baseline.jsonl"
    line = json.loads(shipped.read_text().splitlines()[0])
    ran = agent_of(read_resolved(config_path(shipped)))  # its YAML has no no_frontier: spin
    assert ran.navigator.no_frontier == "spin"
    assert config_hash(ran, WorldConfig()) == line["config_hash"]
    fallback = ran.with_values({"navigator.no_frontier": "sample_goal"})
    assert config_hash(fallback, WorldConfig()) != line["config_hash"]
    assert AgentConfig().canonical_view()["navigator.no_frontier"] == "sample_goal"


def _nook(mode: str):
    """A 3 m x 3 m room (y in [1.4, 4.4) m) with a dead-end corridor 0.25 m wide below it;
    the agent starts 0.95 m down the corridor facing the room; the goal chair is in the room."""
    walls = np.ones((int(4.6 / CELL), int(3.4 / CELL)), bool)
    walls[int(1.4 / CELL) : int(4.4 / CELL), int(0.2 / CELL) : int(3.2 / CELL)] = False
    c0 = int(1.6 / CELL)
    walls[int(0.2 / CELL) : int(1.4 / CELL), c0 : c0 + 5] = False
    chair = ToyObject(1, "chair", (2.6, 3.8), 0.25, 0.9, (30, 60, 200))
    world = ToyWorld(walls, [chair], CELL, WorldConfig(max_steps=60))
    x = (c0 + 2.5) * CELL
    ep = ToyEpisode("nook", (x, 0.45, math.pi / 2), 1, (2.0, 2.8, math.radians(45)), "chair")
    cfg = AgentConfig.ablation("baseline", encoder=EncoderConfig("histogram")).with_values(
        {"matching.reid": "off", "navigator.no_frontier": mode}
    )  # re-identification off: the toy world runs without torch (the Python 3.9 core suite)
    agent = T2NavAgent(cfg, world.config)
    return run_episode(world, ep, agent, seed=0), agent


def test_in_a_nook_spin_never_moves_and_the_fallback_walks_out():
    out, agent = _nook("spin")
    assert len(out.actions) == 60 and not out.stopped
    assert np.ptp(out.positions, axis=0).max() == 0.0  # never moved
    assert all(s.subgoal is None for s in out.agent.steps)
    assert find_frontiers(agent.occ, min_size=8)  # frontiers were on the map all along
    out, agent = _nook("sample_goal")
    y = out.positions[:, 2]  # agent_position is (x, 0, y) of the plan
    assert y.max() > 1.4  # out of the corridor, into the room
    assert agent.navigator.fallback.steps_active >= 1
    assert any(s.subgoal is not None for s in out.agent.steps[12:])
