"""Scene graph (merging, relations, feature cache), goal graph and staged matching."""

from __future__ import annotations

import math

import numpy as np
import pytest

from t2nav.core.contracts import GoalImage
from t2nav.core.frames import intrinsics_for
from t2nav.graphs.goal_graph import GoalGraph, GoalNode, build_goal_graph
from t2nav.graphs.matching import match
from t2nav.graphs.relations import line_of_sight, viewer_relation
from t2nav.graphs.scene_graph import ObjectNode, SceneGraph
from t2nav.graphs.scores import context_agreement, feature_score
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.perception.detectors import OracleDetector
from t2nav.perception.encoders import HistogramEncoder
from t2nav.perception.types import Detection

H, W = 60, 80
K = intrinsics_for(H, W, 90.0)  # f = 40


def det_at(u0, u1, v0, v1, label):
    m = np.zeros((H, W), bool)
    m[v0:v1, u0:u1] = True
    return Detection(m, label)


def test_detection_positions_and_merging():
    sg = SceneGraph(merge_radius_m=0.8)
    depth = np.full((H, W), 3.0, np.float32)
    pose = np.zeros(3)
    # a box straight ahead at 3 m (columns around the centre 39.5)
    out = sg.update([det_at(35, 45, 25, 35, "chair")], depth, K, pose, 0.88, step=0)
    assert len(out) == 1 and len(sg.nodes) == 1
    p = sg.nodes[out[0][0]].position
    np.testing.assert_allclose(p[:2], [3.0, 0.0], atol=0.05)
    # the same chair seen again 0.2 m off merges; a second chair 2 m to the left does not
    depth2 = np.full((H, W), 3.0, np.float32)
    pose2 = np.array([0.2, 0.0, 0.0])
    dets = [det_at(35, 45, 25, 35, "chair"), det_at(0, 8, 25, 35, "chair")]
    sg.update(dets, depth2, K, pose2, 0.88, step=1)
    assert len(sg.nodes) == 2
    assert sg.nodes[0].n_obs == 2
    # two same-label detections in one frame never collapse into one node
    sg2 = SceneGraph(merge_radius_m=5.0)
    sg2.update(
        [det_at(30, 34, 25, 35, "cup"), det_at(45, 49, 25, 35, "cup")], depth, K, pose, 0.88, step=0
    )
    assert len(sg2.nodes) == 2


def test_relations():
    sg = SceneGraph()
    a = ObjectNode(0, "table", np.array([2.0, 0.0, 0.4]))
    b = ObjectNode(1, "cup", np.array([2.1, 0.1, 0.8]))
    c = ObjectNode(2, "chair", np.array([2.0, 1.0, 0.45]))
    d = ObjectNode(3, "bed", np.array([6.0, 0.0, 0.3]))
    for n in (a, b, c, d):
        sg.nodes[n.node_id] = n
    assert "on" in sg.relations(a, b) and "near" in sg.relations(a, b)
    view = np.array([0.0, 0.0, 0.0])  # looking along +x: +y is left
    assert "left_of" in sg.relations(a, c, view_pose=view)
    assert viewer_relation(view, a.position, np.array([1.0, 0.0, 0.0])) == "in_front_of"
    assert sg.relations(a, d) == set()  # beyond relation_radius_m
    occ = OccupancyMap(size_m=10.0)
    assert "same_room" in sg.relations(a, c, occ=occ)
    r, col = occ.to_cell((2.0, 0.5))
    occ.obstacle[r, col - 3 : col + 4] = True  # a wall between a and c
    assert not line_of_sight(occ, a.position[:2], c.position[:2])
    assert any(e[:2] == (0, 1) for e in sg.edges())


def test_feature_cache_reencodes_only_on_growth():
    rgb = np.full((H, W, 3), 100, np.uint8)
    sg = SceneGraph(reencode_growth=1.5, min_encode_area=20)
    enc = HistogramEncoder()
    depth = np.full((H, W), 3.0, np.float32)
    kw = dict(rgb=rgb, encoder=enc, encode_labels=("chair",))
    sg.update([det_at(35, 45, 25, 35, "chair")], depth, K, np.zeros(3), 0.88, 0, **kw)
    assert sg.n_encoded == 1
    sg.update([det_at(35, 46, 25, 35, "chair")], depth, K, np.zeros(3), 0.88, 1, **kw)
    assert sg.n_encoded == 1  # 110 px < 1.5 x 100 px: cached
    sg.update([det_at(33, 47, 23, 37, "chair")], depth, K, np.zeros(3), 0.88, 2, **kw)
    assert sg.n_encoded == 2  # 196 px: re-encoded
    sg.update([det_at(10, 20, 25, 35, "table")], depth, K, np.zeros(3), 0.88, 3, **kw)
    assert sg.n_encoded == 2  # not a label of interest


def goal_image():
    ids = np.zeros((H, W), np.int32)
    ids[20:45, 30:50] = 5  # central chair
    ids[25:45, 5:20] = 6  # table to its left
    ids[10:18, 60:70] = 7  # lamp, right and above
    rgb = np.full((H, W, 3), 150, np.uint8)
    rgb[ids == 5] = (30, 60, 200)
    return GoalImage(rgb, 90.0), ids


def test_goal_graph_from_image():
    det = OracleDetector({5: "chair", 6: "table", 7: "lamp"})
    goal, ids = goal_image()
    gg = build_goal_graph(goal, det, HistogramEncoder(), instance_ids=ids)
    assert gg.label == "chair"
    assert gg.feature is not None and gg.feature.shape == (24,)
    rel = {c.label: c.relations for c in gg.context}
    assert "left_of" in rel["table"] and "near" in rel["table"]
    assert "right_of" in rel["lamp"]
    assert ("table", "left_of", "chair") in gg.edges()
    empty = build_goal_graph(goal, det, instance_ids=np.zeros((H, W), np.int32))
    assert empty.central is None and empty.label is None


def hand_goal(feature):
    cen = GoalNode("chair", (40, 30), 500, (20, 30, 45, 50))
    ctx = [GoalNode("table", (12, 35), 300, (25, 5, 45, 20), ["left_of", "near"])]
    return GoalGraph(cen, feature, ctx, (H, W))


def add(sg, nid, label, xy, feature=None):
    sg.nodes[nid] = ObjectNode(nid, label, np.array([xy[0], xy[1], 0.4]), feature=feature)


def test_three_stages_are_reachable():
    f = np.array([1.0, 0.0])
    gg = hand_goal(f)
    view = np.array([0.0, 0.0, 0.0])
    # none: nothing of the goal graph in the scene
    sg = SceneGraph()
    add(sg, 0, "bed", (2.0, 0.0))
    m = match(gg, sg, view_pose=view)
    assert m.stage == "none" and m.overlap == 0.0 and m.best is None
    # partial: the table (context) is seen, no chair yet
    add(sg, 1, "table", (3.0, 1.0))
    m = match(gg, sg, view_pose=view)
    assert m.stage == "partial" and 0 < m.overlap < 1 and not m.scores
    assert len(m.evidence_xy) == 1
    # partial: a chair that looks different and has no table nearby
    add(sg, 2, "chair", (3.0, -4.0), feature=np.array([0.0, 1.0]))
    m = match(gg, sg, view_pose=view)
    assert m.stage == "partial" and m.scores[2] < 0.6
    # full: a chair that looks like the goal with the table to its left (seen from the agent)
    add(sg, 3, "chair", (3.0, 0.0), feature=np.array([1.0, 0.0]))
    m = match(gg, sg, view_pose=view)
    assert m.stage == "full" and m.best == 3
    assert m.scores[3] == pytest.approx(1.0)
    assert m.overlap == pytest.approx(1.0)
    # rejected candidates do not count
    m = match(gg, sg, view_pose=view, rejected={3})
    assert m.stage == "partial" and 3 not in m.scores


def test_context_agreement_and_feature_score():
    gg = hand_goal(np.array([1.0, 0.0]))  # table: left_of + near
    sg = SceneGraph()
    add(sg, 0, "chair", (3.0, 0.0))
    add(sg, 1, "table", (3.0, -1.0))  # right of the chair, seen from the origin; near
    s, used = context_agreement(gg, sg, sg.nodes[0], view_pose=np.zeros(3))
    assert s == pytest.approx(0.4 + 0.6 * 0.5) and used == [1]
    s, _ = context_agreement(gg, sg, sg.nodes[0], view_pose=np.array([6.0, 0.0, math.pi]))
    assert s == pytest.approx(1.0)  # from the other side the table is on the left
    assert feature_score(np.array([1.0, 0.0]), None) == 0.5
    assert feature_score(
        np.array([1.0, 0.0]), np.array([0.7, math.sqrt(1 - 0.49)]), 0.5, 0.9
    ) == pytest.approx(0.5)


def test_support_contradiction_halves_the_score():
    cen = GoalNode("duckie", (40, 30), 300, (20, 30, 40, 50))
    ctx = [GoalNode("table", (40, 50), 900, (40, 20, 60, 60), ["under", "near"])]
    gg = GoalGraph(cen, np.array([1.0, 0.0]), ctx, (H, W))
    sg = SceneGraph()
    sg.nodes[0] = ObjectNode(0, "duckie", np.array([3.0, 0.0, 0.85]), feature=np.array([1.0, 0]))
    sg.nodes[1] = ObjectNode(1, "table", np.array([3.1, 0.1, 0.40]))
    sg.nodes[2] = ObjectNode(2, "duckie", np.array([3.0, 5.0, 0.15]), feature=np.array([1.0, 0]))
    sg.nodes[3] = ObjectNode(3, "table", np.array([3.5, 5.0, 0.40]))  # beside it, 0.5 m
    s0, _, bad0 = context_agreement(gg, sg, sg.nodes[0], return_contradiction=True)
    s2, _, bad2 = context_agreement(gg, sg, sg.nodes[2], return_contradiction=True)
    assert s0 == pytest.approx(1.0) and not bad0
    assert bad2 and s2 == pytest.approx(0.4 + 0.6 * 0.5)
    m = match(gg, sg)
    assert m.best == 0 and m.scores[2] < 0.5 * m.scores[0] + 1e-9


def test_context_neighbours_at_the_radius_by_hand():
    # radius 2.5 m (MatchingConfig.context_radius_m): a table exactly 2.5 m east of the chair
    # counts, one 2.5 * (1 + 1e-7) m away does not (inside the pre-filter's 1e-6 margin, so
    # decided by the exact test), one 2.6 m away does not (left out by the pre-filter)
    gg = hand_goal(np.array([1.0, 0.0]))
    for dx, found in ((2.5, True), (2.5 * (1 + 1e-7), False), (2.6, False)):
        sg = SceneGraph()
        add(sg, 0, "chair", (1.0, 0.0))
        add(sg, 1, "table", (1.0 + dx, 0.0))
        s, used = context_agreement(gg, sg, sg.nodes[0], view_pose=np.zeros(3))
        assert (used == [1]) is found
        # found: 0.4 + 0.6 * (left_of false, near false) = 0.4; else nothing earned
        assert s == pytest.approx(0.4 if found else 0.0)
    # the same numbers through the matcher, which shares the nodes' positions between
    # candidates: two chairs, the table 2.5 m from the first and 3.5 m from the second
    sg = SceneGraph()
    add(sg, 0, "chair", (1.0, 0.0), feature=np.array([1.0, 0.0]))
    add(sg, 1, "table", (3.5, 0.0))
    add(sg, 2, "chair", (0.0, 0.0), feature=np.array([1.0, 0.0]))
    m = match(gg, sg, view_pose=np.zeros(3))
    assert m.ctx == {0: pytest.approx(0.4), 2: pytest.approx(0.0)}
