"""Loop responses on hand-built cases (issue 27): visited_cost on a crossing path, redirect
away from a cycle, the authors' multiplier and its 0.7 gate, each with both explorers; the
loops oracle's per_event and per_run firing; the default hashes unchanged."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from fakes import corridor, room_with_two_openings

from t2nav.agent.config import AgentConfig
from t2nav.agent.oracles import AgentOracle
from t2nav.core.oracle import OracleChannel
from t2nav.core.record import StepRecord
from t2nav.core.registry import lookup
from t2nav.evaluation.runs.resolved import hash_of
from t2nav.mapping.frontiers import Blacklist
from t2nav.navigation.config import NavigatorConfig
from t2nav.navigation.exploration import FrontierExplorer
from t2nav.navigation.loop_memory import LoopContext, LoopMemory, path_crossings
from t2nav.navigation.planner import Planner
from t2nav.navigation.unigoal import UniGoalExplorer
from t2nav.perception.config import DetectorConfig

NONE_XY, NONE_W = np.zeros((0, 2)), np.zeros(0)
RESULTS = Path(__file__).resolve().parents[1] / "data" / "results"


def loop(step=50, matched=(1.2, 0.0), conf=1.0, pose=(0.3, 0.0), cycle=None):
    cyc = np.array(cycle if cycle is not None else [pose])
    return LoopContext(step, np.array(matched), 10, conf, np.array(pose), cyc)


def respond(name, ctx, explorer, **cfg):
    memory = LoopMemory(Blacklist())
    lookup("loop_response", name)(NavigatorConfig(loop_response=name, **cfg)).respond(
        ctx, memory, explorer
    )
    return memory


def pick(ex, occ, xy, step, memory=None):
    bl = memory.blacklist if memory is not None else Blacklist()
    ex.select(occ, np.asarray(xy, dtype=float), step, NONE_XY, NONE_W, bl, memory)
    return ex.xy


def test_path_crossings_by_hand():
    """Field from the agent at x = 0.05 in a corridor: a disc of 0.5 m at x = 2 lies on the
    path to every cell east of x = 1.5 and on none to the west."""
    occ = corridor(4.0, 6.0)
    fld = Planner().field_from(occ, np.array([0.05, 0.05]))
    cross = path_crossings(fld, np.array([[2.0, 0.0]]), 0.5)
    for x, want in [(-3.0, 0), (1.0, 0), (1.6, 1), (3.0, 1), (5.5, 1)]:
        r, c = fld.coarse((x, 0.05))
        assert cross[r, c] == want, x
    two = path_crossings(fld, np.array([[2.0, 0.0], [4.0, 0.0]]), 0.5)
    r, c = fld.coarse((5.0, 0.05))
    assert two[r, c] == 2


def test_loop_memory_adjust_by_hand():
    m = LoopMemory()
    m.add_damped((0.0, 0.0), 1.5, 0.3, until_step=30)
    cells = np.array([[1.0, 0.0], [2.0, 0.0], [0.5, 0.0]])
    got = m.adjust(np.array([9.0, 7.0, -0.5]), cells, None, 10, 1.0)
    np.testing.assert_allclose(got, [2.7, 7.0, -0.5 / 0.3])  # a negative score gets worse
    assert not m.acts(30)  # the window is over
    m.add_cycle([[0.0, 0.0], [1.0, 0.0]], margin_m=1.0, cost_m=6.0, until_step=60)
    # centroid (0.5, 0), extent 0.5 + 1.0 = 1.5 m: a cell 0.75 m away pays 6 * 0.5 = 3 m
    np.testing.assert_allclose(m.cost_m(np.array([[1.25, 0.0], [3.0, 0.0]]), None, 40), [3, 0])
    assert m.add_visited((1.0, 1.0), 1.0, 4.0) and not m.add_visited((1.5, 1.0), 1.0, 4.0)


@pytest.mark.parametrize("explorer", ["kit", "unigoal"])
def test_visited_cost_on_a_crossing_path(explorer):
    """The nearer frontier's path crosses the loop location: it loses to the other."""
    # the location's 1 m disc holds the path east but not the agent (inside it, every path
    # would cross it and the cost would change no choice)
    if explorer == "kit":  # room: east opening 1.7 m, west 2.3 m (kit scores 0.1 apart)
        occ, xy, loc = room_with_two_openings(), (0.3, 0.0), (1.5, 0.0)
        make = lambda: FrontierExplorer(Planner(), 8, 10)  # noqa: E731
    else:  # corridor: east end 4.5 m, west 5 m (UniGoal scores 0.5 apart)
        occ, xy, loc = corridor(5.0, 4.5), (0.0, 0.0), (2.0, 0.0)
        make = lambda: UniGoalExplorer(Planner())  # noqa: E731
    assert pick(make(), occ, xy, 0)[0] > 0
    ex = make()
    memory = respond("visited_cost", loop(matched=loc), ex)
    assert len(memory.visited) == 1
    assert pick(ex, occ, xy, 60, memory)[0] < 0  # 4 m of path for the crossing
    far = respond("visited_cost", loop(matched=(0.0, 5.0)), make())  # on no path
    assert pick(make(), occ, xy, 60, far)[0] > 0


@pytest.mark.parametrize("explorer", ["kit", "unigoal"])
def test_redirect_away_from_the_cycle(explorer):
    """A cycle on the east side: the current (east) frontier is dropped and frontiers near the
    cycle's centroid pay; the agent goes west, until the penalty expires."""
    cycle = [[1.0 + 0.3 * np.cos(a), 0.3 * np.sin(a)] for a in np.linspace(0, 6.0, 12)]
    if explorer == "kit":
        occ, xy = room_with_two_openings(), (0.3, 0.0)
        ex = FrontierExplorer(Planner(), 8, 10, skip_reached=False)
    else:
        occ, xy = corridor(5.0, 4.5), (0.0, 0.0)
        cycle = [[3.5 + 0.3 * np.cos(a), 0.3 * np.sin(a)] for a in np.linspace(0, 6.0, 12)]
        ex = UniGoalExplorer(Planner())
    assert pick(ex, occ, xy, 0)[0] > 0
    memory = respond("redirect", loop(step=10, cycle=cycle), ex)
    assert ex.selected_step < 0  # dropped: choose anew
    assert pick(ex, occ, xy, 11, memory)[0] < 0
    assert len(memory.cycles) == 1 and not memory.acts(10 + 60)


@pytest.mark.parametrize("explorer", ["kit", "unigoal"])
@pytest.mark.parametrize("conf", [0.7, 0.71])
def test_authors_multiplier_and_its_gate(explorer, conf):
    """Above confidence 0.7 the scores within 1.5 m of the pose are multiplied by 0.3."""
    if explorer == "kit":  # at x = 1.2: east opening 0.8 m (score ~0.87), west ~0.47
        occ, pose = room_with_two_openings(), (1.2, 0.0)
        ex = FrontierExplorer(Planner(), 8, 10)
    else:  # UniGoal drops cells nearer than 3 m: in this corridor the 1.5 m disc meets none
        occ, pose = corridor(5.0, 4.5), (0.0, 0.0)
        ex = UniGoalExplorer(Planner())
    memory = respond("authors", loop(conf=conf, pose=pose), ex)
    assert len(memory.damped) == (1 if conf > 0.7 else 0)
    xy = pick(ex, occ, pose, 60, memory)
    turned = explorer == "kit" and conf > 0.7
    assert (xy[0] < 0) if turned else (xy[0] > 0)
    if explorer == "unigoal":
        assert np.all(memory.factor(ex.last_cells, 60) == 1.0)


def test_authors_radius_is_the_codes_30_cells():
    cfg = NavigatorConfig()
    assert (cfg.authors_radius_m, cfg.authors_factor, cfg.authors_min_confidence) == (
        30 * 0.05,
        0.3,
        0.7,
    )


# ---------------------------------------------------------------- the loops oracle
def _steps(n):
    return [
        StepRecord(t, (0.1 * t, 0.0, 0.0), 1, "none", 0.0, None, None, {}, 0, {}) for t in range(n)
    ]


@pytest.mark.parametrize("fires, want", [("per_run", [40, 50]), ("per_event", [40, 44, 50])])
def test_loops_oracle_per_event_and_per_run(fires, want):
    """One run of revisit steps 40-46 that leaves exploring at 42-43 and comes back (two
    exploring events), and a second run at 50-51: per_run fires twice, per_event 3 times."""
    ch = OracleChannel(carries_revisits=True)
    oracle = AgentOracle(ch, False, True, 0.5, fires)
    steps = _steps(60)
    plan = {t: (t, 3) for t in range(40, 47)} | {50: (50, 8), 51: (51, 8)}
    modes = {42: "approaching", 43: "verifying"}
    fired = []
    for t in range(38, 55):
        ch.step, ch.revisit = t, plan.get(t)
        ev = oracle.loop(t, modes.get(t, "exploring"), steps[:t])
        if ev is not None:
            fired.append(ev.t)
    assert fired == want


def test_loops_oracle_fires_is_validated():
    with pytest.raises(ValueError, match="loops_oracle_fires"):
        AgentConfig(loops_oracle_fires="sometimes")


# ---------------------------------------------------------------- hashes unchanged
@pytest.mark.parametrize("perception", ["oracle", "learned"])
def test_default_hashes_are_the_shipped_ones(perception):
    """Rule 2: the new fields at their defaults (and loops_oracle_fires without the oracle)
    do not enter; every shipped configuration's YAML rebuilds to its recorded hash, the
    ``*+loops_oracle`` ones at ``per_run``. (Today's defaults differ from the shipped runs in
    other fields: the re-identification blend and ``no_frontier``, issue 25.)"""
    folder = RESULTS / "embedded_val" / perception
    docs = sorted(folder.glob("*.config.yaml"))
    assert docs
    for path in docs:
        doc = yaml.safe_load(path.read_text())
        assert hash_of(doc) == doc["config_hash"], path.name
        name = doc["config"]
        if "loops_oracle" in name:
            continue
        cfg = AgentConfig.ablation(name, detector=DetectorConfig(perception))
        view = cfg.canonical_view()
        new = [k for k in view if k.startswith("navigator.") and "_" in k.split(".")[1]]
        assert not [k for k in new if k.split(".")[1].startswith(("kit_", "unigoal_"))]
        assert "navigator.explorer" not in view and "loops_oracle_fires" not in view


def test_the_navigator_builds_both_by_name_and_hands_the_cycle_over():
    from t2nav.agent import T2NavAgent
    from t2nav.agent.episode import observe, open_truth_channel
    from t2nav.graphs.config import MatchingConfig
    from t2nav.perception.config import EncoderConfig
    from t2nav.worlds.toy import two_room_world

    world, eps = two_room_world()
    cfg = AgentConfig.ablation(
        "tslc", encoder=EncoderConfig("histogram"), matching=MatchingConfig(reid="off")
    ).with_values({"navigator.explorer": "unigoal", "navigator.loop_response": "redirect"})
    agent = T2NavAgent(cfg, world.config)
    agent.reset(observe(world.reset(eps[0]), open_truth_channel(agent)), seed=0)
    nav = agent.navigator
    assert isinstance(nav.explorer, UniGoalExplorer)
    nav.trail = [np.array([0.1 * t, 0.0]) for t in range(20)]
    nav.on_loop(np.array([0.5, 0.0]), 20, 0.9, 5, np.array([0.6, 0.1, 0.0]))
    ((c, extent, cost, until),) = nav.loop_memory.cycles
    # the cycle: steps 5..19 (x = 0.5 .. 1.9) and the pose now (0.6, 0.1)
    np.testing.assert_allclose(c, [18.6 / 16, 0.1 / 16])
    assert extent == pytest.approx(np.hypot(1.9 - 18.6 / 16, 0.1 / 16) + 1.0)
    assert (cost, until) == (6.0, 80)
