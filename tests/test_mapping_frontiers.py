"""Frontiers: extraction on hand-made grids, scoring, goal evidence and the TSLC blacklist."""

from __future__ import annotations

import numpy as np
from fakes import room_with_two_openings

from t2nav.mapping.frontiers import Blacklist, find_frontiers, score_frontiers
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.navigation.planner import Planner


def test_two_openings_give_two_frontiers():
    occ = room_with_two_openings()
    fr = find_frontiers(occ, min_size=4)
    assert len(fr) == 2
    xs = sorted(float(f.xy[0]) for f in fr)
    assert abs(xs[0] + 2.0) < 0.1 and abs(xs[1] - 2.0) < 0.1
    for f in fr:
        assert abs(f.xy[1]) <= 0.55
        assert f.size >= 15  # about 1 m of cells


def test_no_frontier_in_closed_room():
    occ = room_with_two_openings()
    r0, c0 = occ.to_cell((-2.0, -2.0))
    r1, c1 = occ.to_cell((2.0, 2.0))
    occ.obstacle[r0 : r1 + 1, c0] = occ.obstacle[r0 : r1 + 1, c1] = True
    assert find_frontiers(occ, min_size=4) == []


def scored(occ, agent_xy, **kw):
    pl = Planner()
    fr = find_frontiers(occ, min_size=4)
    fld = pl.field_from(occ, np.asarray(agent_xy), extra_xy=np.vstack([f.cells_xy for f in fr]))
    return score_frontiers(fr, occ, fld, **kw)


def test_nearer_frontier_wins_and_distance_is_geodesic():
    occ = room_with_two_openings()
    fr = scored(occ, (1.0, 0.0))
    assert fr[0].xy[0] > 0  # east opening, 1 m away, beats the west one at 3 m
    assert 0.8 < fr[0].dist_m < 1.3
    assert 2.7 < fr[1].dist_m < 3.4


def test_goal_evidence_pulls_to_the_far_frontier():
    occ = room_with_two_openings()
    fr = scored(
        occ,
        (1.0, 0.0),
        evidence_points=np.array([[-3.0, 0.0]]),
        evidence_weights=np.array([1.0]),
        w_goal=1.0,
    )
    assert fr[0].xy[0] < 0
    assert fr[0].evidence > fr[1].evidence


def test_blacklist_changes_the_chosen_frontier():
    occ = room_with_two_openings()
    bl = Blacklist()
    bl.add((2.0, 0.0), radius_m=1.0, until_step=50)
    fr = scored(occ, (1.0, 0.0), blacklist=bl, step=10)
    assert fr[0].xy[0] < 0 and fr[1].blacklisted
    # expired: the near frontier wins again
    fr = scored(occ, (1.0, 0.0), blacklist=bl, step=60)
    assert fr[0].xy[0] > 0 and len(bl) == 0


def test_frontier_cells_are_free_cells_next_to_unknown_ones():
    """The frontier cells of random maps against scipy's 4-neighbour dilation of unknown."""
    from scipy import ndimage

    rng = np.random.default_rng(5)
    four = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)
    for _ in range(5):
        occ = OccupancyMap(cell_m=0.05, size_m=3.0)
        occ.explored[:] = rng.random(occ.explored.shape) < 0.6
        occ.free_seen[:] = occ.explored & (rng.random(occ.explored.shape) < 0.8)
        occ.obstacle[:] = occ.explored & ~occ.free_seen
        win = (slice(0, occ.n), slice(0, occ.n))
        got = np.vstack([f.cells_xy for f in find_frontiers(occ, win, min_size=1)])
        front = occ.free & ndimage.binary_dilation(~occ.explored, structure=four)
        want = occ.to_xy(np.argwhere(front))
        assert sorted(map(tuple, got)) == sorted(map(tuple, want))
