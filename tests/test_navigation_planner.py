"""Planner: distance fields on the occupancy map and the discrete local policy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from t2nav.core.contracts import Action
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.navigation.planner import Planner


def known_map(walls_xy_boxes, size_m=8.0):
    """A fully explored map with axis-aligned wall boxes (x0, x1, y0, y1) in metres."""
    occ = OccupancyMap(cell_m=0.05, size_m=size_m)
    occ.explored[:] = True
    occ.free_seen[:] = True
    for x0, x1, y0, y1 in walls_xy_boxes:
        r0, c0 = occ.to_cell((x0, y0))
        r1, c1 = occ.to_cell((x1, y1))
        occ.obstacle[r0 : r1 + 1, c0 : c1 + 1] = True
    return occ


BORDER = [(-3, 3, -3, -2.9), (-3, 3, 2.9, 3), (-3, -2.9, -3, 3), (2.9, 3, -3, 3)]
# a wall across the middle with a gap at its top end: the path must detour
MAZE = BORDER + [(-0.1, 0.1, -3, 1.5)]


def test_straight_field_is_euclidean():
    occ = known_map(BORDER)
    pl = Planner()
    f = pl.field_to(occ, np.array([[2.0, 0.0]]), agent_xy=np.array([-2.0, 0.0]))
    assert f.at((-2.0, 0.0)) == pytest.approx(4.0, abs=0.11)
    assert f.at((2.0, 0.0)) == pytest.approx(0.0, abs=1e-9)


def test_detour_field_is_longer_than_straight_line():
    occ = knownmaze = known_map(MAZE)
    pl = Planner()
    f = pl.field_to(knownmaze, np.array([[2.0, -2.0]]), agent_xy=np.array([-2.0, -2.0]))
    d = f.at((-2.0, -2.0))
    # around the inflated wall end (x in [-0.25, 0.25], y >= 1.65): Euclidean length of the
    # shortest path, and 8-connected geodesics overestimate it by at most 8.2%
    exact = 2 * math.hypot(1.75, 3.65) + 0.5
    assert exact - 0.15 <= d <= 1.083 * exact + 0.1
    assert occ.obstacle.any()


def simulate(occ_true_boxes, start, goal, max_steps=400):
    """Drive a point agent with the planner on a known map; return (final pose, actions)."""
    occ = known_map(occ_true_boxes)
    pl = Planner()
    pose = np.array(start, dtype=float)
    acts = []
    field = pl.field_to(occ, np.array([goal]), agent_xy=pose[:2])

    def blocked(x, y):
        r, c = occ.to_cell((x, y))
        k = 2  # 0.10 m agent radius
        return occ.obstacle[r - k : r + k + 1, c - k : c + k + 1].any()

    for _ in range(max_steps):
        if field.at(pose[:2]) < 0.3:
            break
        a, _ = pl.act(field, pose)
        acts.append(int(a))
        if a == Action.MOVE_FORWARD:
            nx, ny = pose[0] + 0.25 * math.cos(pose[2]), pose[1] + 0.25 * math.sin(pose[2])
            if not blocked(nx, ny):
                pose[:2] = nx, ny
        elif a == Action.TURN_LEFT:
            pose[2] += math.radians(30)
        elif a == Action.TURN_RIGHT:
            pose[2] -= math.radians(30)
    return pose, acts


def test_policy_reaches_goal_through_maze_deterministically():
    pose1, acts1 = simulate(MAZE, (-2.0, -2.0, 0.0), (2.0, -2.0))
    pose2, acts2 = simulate(MAZE, (-2.0, -2.0, 0.0), (2.0, -2.0))
    assert math.hypot(pose1[0] - 2.0, pose1[1] + 2.0) < 0.4
    assert acts1 == acts2
    # it went over the wall's free end (y > 1.5), not through the wall
    assert len(acts1) < 200


def test_policy_turns_toward_goal_behind():
    occ = known_map(BORDER)
    pl = Planner()
    f = pl.field_to(occ, np.array([[-2.0, 0.0]]), agent_xy=np.array([0.0, 0.0]))
    a, _ = pl.act(f, np.array([0.0, 0.0, 0.0]))
    assert a in (Action.TURN_LEFT, Action.TURN_RIGHT)
    a, _ = pl.act(f, np.array([0.0, 0.0, math.pi]))
    assert a == Action.MOVE_FORWARD


def test_unknown_is_dearer_than_free():
    occ = OccupancyMap(cell_m=0.05, size_m=8.0)
    occ.explored[:] = False
    occ.free_seen[:] = False
    pl = Planner(unknown_cost=2.0)
    f = pl.field_to(occ, np.array([[1.0, 0.0]]), agent_xy=np.array([0.0, 0.0]))
    assert f.at((0.0, 0.0)) == pytest.approx(2.0, abs=0.25)


def test_field_needs_targets():
    with pytest.raises(ValueError, match="targets_xy"):
        Planner().field_to(known_map(BORDER), np.zeros((0, 2)))
