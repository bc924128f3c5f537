"""Explorers by name (issue 27): UniGoal's get_goal on hand-made maps, numbers by hand, and
each of the kit's three anti-loop switches changing the choice on a case built for it."""

from __future__ import annotations

import numpy as np
import pytest
from fakes import corridor, room_with_two_openings

from t2nav.core.registry import lookup
from t2nav.mapping.frontiers import Blacklist
from t2nav.navigation.config import NavigatorConfig
from t2nav.navigation.dilation import ObstacleDilation
from t2nav.navigation.distance_field import disk
from t2nav.navigation.exploration import FrontierExplorer
from t2nav.navigation.planner import Planner
from t2nav.navigation.unigoal import (
    UniGoalExplorer,
    frontier_cells,
    goal_bonus,
    unigoal_scores,
)

NONE_XY, NONE_W = np.zeros((0, 2)), np.zeros(0)


def unigoal(**kw) -> UniGoalExplorer:
    return UniGoalExplorer(Planner(), **kw)


def choose(ex, occ, xy=(0.0, 0.0), step=0, goal_xy=None, blacklist=None):
    ex.select(occ, np.array(xy), step, NONE_XY, NONE_W, blacklist or Blacklist(), None, goal_xy)
    return ex.xy


def test_explorers_are_registered_and_kit_is_the_default():
    assert NavigatorConfig().explorer == "kit"
    cfg = NavigatorConfig(explorer="unigoal", unigoal_replan_steps=7)
    ex = lookup("explorer", "unigoal")(cfg, Planner())
    assert isinstance(ex, UniGoalExplorer) and ex.replan_steps == 7
    kit = lookup("explorer", "kit")(NavigatorConfig(kit_hysteresis=False), Planner())
    assert isinstance(kit, FrontierExplorer) and not kit.hysteresis and kit.skip_reached


def test_unigoal_score_by_hand():
    # 10 - (clip(d, 0, 13) - 3): 3 m -> 10, 5 m -> 8, 14 m -> 0; nearer than 3 m is dropped
    got = unigoal_scores(np.array([3.0, 5.0, 14.0, 2.9, np.inf]))
    np.testing.assert_allclose(got, [10.0, 8.0, 0.0, -np.inf, -np.inf])
    # the goal bonus 1 - (clip(d_goal, 0, 13) - 3) / 10, at most 1
    np.testing.assert_allclose(goal_bonus(np.array([0.0, 3.0, 5.0, 13.0, 20.0])), [1, 1, 0.8, 0, 0])


def test_unigoal_frontier_cells_are_the_two_ends_away_from_the_walls():
    cells = frontier_cells(corridor(4.0, 6.0), dilate_cells=4)
    xs = np.unique(np.round(cells[:, 0], 3))
    np.testing.assert_allclose(xs, [-3.975, 5.975])  # the first and last known columns
    # walls at y = +-0.6 dilated by 4 cells (0.2 m): only |y| < 0.4 is left
    assert np.abs(cells[:, 1]).max() < 0.4
    wide = frontier_cells(corridor(4.0, 6.0), dilate_cells=0)
    assert np.abs(wide[:, 1]).max() > 0.5


def test_unigoal_frontier_cells_with_a_kept_dilation_are_the_same():
    # the corridor grows and gains obstacles; the kept dilation gives the cells of a fresh one
    occ = corridor(4.0, 6.0)
    kept = ObstacleDilation((disk(4),))
    for step in range(4):
        r, c = occ.to_cell((-3.8, 0.2 * step - 0.3))
        occ.obstacle[r, c] = occ.explored[r, c] = True  # a post by the west frontier
        r1, c1 = occ.to_cell((6.0 + 0.5 * step, 0.6))
        occ.explored[r1 - 24 : r1 + 1, c1 - 10 : c1 + 1] = True  # the east end grows
        occ.free_seen[r1 - 23 : r1, c1 - 10 : c1 + 1] = True
        cells = frontier_cells(occ, 4, kept)
        np.testing.assert_array_equal(cells, frontier_cells(occ, 4))
        # the west column keeps the 14 rows 5+ cells from both walls (rows 293-306), less
        # one per post: a post 4 columns east reaches only its own row (4^2 <= 4^2 + 0.5,
        # 4^2 + 1 is not)
        assert np.sum(cells[:, 0] < -3.9) == 13 - step
    with pytest.raises(ValueError, match="disc of 3 cells"):
        frontier_cells(occ, 3, kept)


def test_unigoal_takes_the_nearest_frontier_at_least_3_m_away():
    occ = corridor(4.0, 6.0)  # west end 4 m away (score 9), east end 6 m (score 7)
    ex = unigoal()
    xy = choose(ex, occ)
    assert xy[0] == pytest.approx(-3.975)
    best = np.max(ex.last_scores)
    assert best == pytest.approx(13.0 - 3.975, abs=0.11)  # 10 - (d - 3), d on a 10 cm grid
    # the west end at 2.5 m is dropped: the east end wins though it is farther
    assert choose(unigoal(), corridor(2.5, 6.0))[0] == pytest.approx(5.975)


def test_unigoal_takes_the_nearest_when_every_frontier_is_nearer_than_3_m():
    ex = unigoal()
    assert choose(ex, corridor(1.5, 2.5))[0] == pytest.approx(-1.475)
    assert not np.isfinite(unigoal_scores(np.array([1.5, 2.5]))).any()


def test_unigoal_rechooses_every_40_steps_or_within_half_a_metre():
    occ = corridor(4.0, 6.0)
    ex = unigoal()
    assert ex.select(occ, np.zeros(2), 0, NONE_XY, NONE_W, Blacklist())
    first = ex.xy.copy()
    for step in (1, 20, 39):  # the agent 1 m from the goal: kept
        assert not ex.select(occ, np.array([-2.9, 0.0]), step, NONE_XY, NONE_W, Blacklist())
    assert ex.selected_step == 0
    assert ex.select(occ, np.array([-2.9, 0.0]), 40, NONE_XY, NONE_W, Blacklist())
    assert ex.selected_step == 40
    assert ex.xy[0] == pytest.approx(5.975)  # the west end is now 1.1 m away: dropped
    ex.xy = first
    assert not ex.due(first + [0.6, 0.0], 41)
    assert ex.select(occ, first + [0.4, 0.0], 41, NONE_XY, NONE_W, Blacklist())  # < 0.5 m


def test_unigoal_goal_position_bonus_changes_the_choice():
    occ = corridor(5.0, 5.5)  # west 5 m (score 8), east 5.5 m (score 7.5)
    assert choose(unigoal(), occ)[0] < 0
    # goal at the east end: east +1 (d_goal 0, capped), west + 1 - (10.45 - 3) / 10 = 0.255
    ex = unigoal()
    assert choose(ex, occ, goal_xy=np.array([5.5, 0.0]))[0] == pytest.approx(5.475)
    assert np.max(ex.last_scores) == pytest.approx(13.0 - 5.475 + 1.0, abs=0.11)


def test_unigoal_keeps_no_memory_of_a_reached_goal():
    """No hysteresis and no list of reached goals: the choice depends on the map and the
    agent's position only."""
    occ = corridor(4.0, 6.0)
    a, b = unigoal(), unigoal()
    choose(a, occ, xy=(1.0, 0.0))
    a.select(occ, np.zeros(2), 40, NONE_XY, NONE_W, Blacklist())
    b.select(occ, np.zeros(2), 40, NONE_XY, NONE_W, Blacklist())
    np.testing.assert_array_equal(a.xy, b.xy)


# ---------------------------------------------------------------- the kit's three switches
def kit(**kw) -> FrontierExplorer:
    return FrontierExplorer(Planner(), 8, 10, **kw)


def kit_choose(ex, occ, xy, step, ev_xy=NONE_XY, ev_w=NONE_W):
    ex.select(occ, np.asarray(xy, dtype=float), step, ev_xy, ev_w, Blacklist())
    return ex.xy


@pytest.mark.parametrize("on", [True, False])
def test_kit_skip_reached(on):
    """The agent reaches the east opening: with the rule it never picks it again and turns
    west; without it, the east opening (still a frontier, and nearest) is picked again."""
    occ = room_with_two_openings()
    ex = kit(skip_reached=on)
    assert kit_choose(ex, occ, (0.5, 0.0), 0)[0] > 0
    xy = kit_choose(ex, occ, ex.xy + [-0.3, 0.0], 3)  # within 0.5 m: reached
    assert (xy[0] < 0) if on else (xy[0] > 0)
    assert len(ex.bad) == (1 if on else 0)


@pytest.mark.parametrize("on", [True, False])
def test_kit_hysteresis(on):
    """Heading west, the agent steps to x = +0.3: the east opening is 0.6 m nearer, a score
    lead of 0.1 < 0.2, so hysteresis keeps west; without it the agent turns east."""
    occ = room_with_two_openings()
    ex = kit(hysteresis=on)
    assert kit_choose(ex, occ, (-0.3, 0.0), 0)[0] < 0
    xy = kit_choose(ex, occ, (0.3, 0.0), 10)  # due: re-scored
    assert (xy[0] < 0) if on else (xy[0] > 0)


@pytest.mark.parametrize("on", [True, False])
def test_kit_gain_evidence(on):
    """Goal evidence at the west opening outweighs the east opening's 0.1 lead in path."""
    occ = room_with_two_openings()
    ev_xy, ev_w = np.array([[-2.0, 0.0]]), np.array([1.0])
    xy = kit_choose(kit(gain_evidence=on), occ, (0.3, 0.0), 0, ev_xy, ev_w)
    assert (xy[0] < 0) if on else (xy[0] > 0)


def test_kit_gain_term_switches_off():
    """Off, the gain term is gone too: a frontier with more unknown around it no longer
    gains (the score is path length only)."""
    from t2nav.mapping.frontiers import find_frontiers, score_frontiers

    occ = room_with_two_openings()
    fld = Planner().field_from(occ, np.array([0.3, 0.0]))
    on = score_frontiers(find_frontiers(occ, min_size=8), occ, fld)
    off = score_frontiers(find_frontiers(occ, min_size=8), occ, fld, w_gain=0.0, w_goal=0.0)
    for a, b in zip(on, off):
        assert a.score - b.score == pytest.approx(min(a.gain / 400.0, 1.0))
