"""The failure breakdown on crafted episodes: every class, its precedence, the tables."""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import pytest

from t2nav.core.frames import world_to_episode
from t2nav.core.record import AgentLog, EpisodeRecord, RunTimings, StepRecord, Verification
from t2nav.evaluation.metrics.failures import (
    FAILURE_CLASSES,
    EpisodeFacts,
    FailureConfig,
    failure_class,
    frames_seen,
)
from t2nav.evaluation.metrics.goal_truth import episode_facts
from t2nav.evaluation.reporting.failures import (
    failures_table,
    plot_failure_breakdown,
    transitions_table,
)
from t2nav.worlds.scene import SceneSpec

matplotlib.use("Agg")

INF = math.inf


def _facts(**kw) -> EpisodeFacts:
    base = dict(
        stop_kind="verified",
        success=False,
        distance_to_goal_m=5.0,
        goal_frames_seen=3,
        targeted=True,
        goal_dropped=False,
        goal_reached=False,
        goal_object_m=6.0,
    )
    return EpisodeFacts(**{**base, **kw})


CASES = [
    ("verified", dict(success=True, distance_to_goal_m=0.3)),
    ("final_guess", dict(stop_kind="final_guess", success=True, distance_to_goal_m=0.3)),
    ("stopped_at_lookalike", dict(lookalike_m=0.4, other_instance_m=1.0)),
    ("stopped_at_other_instance", dict(lookalike_m=3.0, other_instance_m=0.4)),
    ("stopped_near", dict(distance_to_goal_m=1.5, goal_object_m=2.4)),
    ("targeted_rejected", dict(goal_reached=True, goal_dropped=True)),
    ("budget_spent_seen", dict(stop_kind="none")),
    ("budget_spent_unseen", dict(stop_kind="none", goal_frames_seen=0, targeted=False)),
    ("never_seen", dict(goal_frames_seen=0, targeted=False)),
    ("seen_not_targeted", dict(targeted=False)),
    ("stopped_elsewhere", dict()),
]


@pytest.mark.parametrize("expected,kw", CASES)
def test_each_class_from_crafted_facts(expected, kw):
    assert failure_class(_facts(**kw)) == expected


def test_the_cases_cover_every_class():
    assert sorted(c for c, _ in CASES) == sorted(FAILURE_CLASSES)


def test_precedence():
    # a stop at a twin wins over having rejected the goal before
    f = _facts(lookalike_m=0.5, goal_reached=True, goal_dropped=True)
    assert failure_class(f) == "stopped_at_lookalike"
    # an instance farther than the goal's footprint is not where the agent stopped
    assert failure_class(_facts(lookalike_m=1.0, goal_object_m=0.9, distance_to_goal_m=1.2)) == (
        "stopped_near"
    )
    # rejected the goal, then spent the budget: the rejection is the reason
    f = _facts(stop_kind="none", goal_reached=True, goal_dropped=True)
    assert failure_class(f) == "targeted_rejected"
    # dropped without reaching it (approach budget) is not a rejection
    assert failure_class(_facts(goal_dropped=True)) == "stopped_elsewhere"
    # a stop 2 m or more from every view point is not near
    assert failure_class(_facts(distance_to_goal_m=2.0)) == "stopped_elsewhere"
    # instances 2 m or farther away do not count
    assert failure_class(_facts(other_instance_m=2.0)) == "stopped_elsewhere"


def test_bad_facts_and_config():
    with pytest.raises(ValueError, match="stop_kind"):
        failure_class(_facts(stop_kind="stopped"))
    with pytest.raises(ValueError, match="success without STOP"):
        failure_class(_facts(stop_kind="none", success=True))
    with pytest.raises(ValueError, match="seen_fraction"):
        FailureConfig(seen_fraction=0.0)
    with pytest.raises(ValueError, match="near_distance_m"):
        FailureConfig(near_distance_m=1.0)


def test_frames_seen_counts_the_pixel_share():
    # 160 x 120 frames: 0.5% is 96 pixels
    assert frames_seen([0, 95, 96, 400], 160 * 120) == 2
    assert frames_seen([], 0) == 0
    assert frames_seen([10, 20], 100, FailureConfig(seen_fraction=0.2)) == 1
    with pytest.raises(ValueError, match="goal_pixels"):
        frames_seen([-1], 100)


# --- facts from a crafted world and record ----------------------------------------------------

GOAL, TWIN, OTHER, TABLE = 1, 2, 3, 4


def _obj(oid, category, x, z, color="red"):
    fp = [-0.25, 0.25, -0.25, 0.25]
    return {"id": oid, "category": category, "mesh": "m", "color": color,
            "position": [x, 0.0, z], "yaw_rad": 0.0, "footprint": fp}  # fmt: skip


class CraftedWorld:
    """A house of four objects; geodesic distance = footprint distance minus the 1 m view ring."""

    def __init__(self):
        self.scene = SceneSpec(
            "crafted",
            objects=[
                _obj(GOAL, "chair", 0.0, 0.0),
                _obj(TWIN, "chair", 8.0, 0.0),
                _obj(OTHER, "chair", 0.0, 8.0, color="blue"),
                _obj(TABLE, "table", 8.0, 8.0),
            ],
        )

    def geodesic_distance_to_goal(self, position):
        p = np.asarray(position, dtype=float)
        d = float(self.scene.object_distance(p[[0, 2]][None, :], self.scene.object(GOAL))[0])
        return max(d - 1.0, 0.0)


class CraftedEpisode:
    goal_object_id = GOAL
    start_position = (4.0, 0.0, 4.0)
    start_yaw = 0.7


def _record(path_xz, target_xz=None, stop_kind="verified", rejected=(), verifications=()):
    """A record walking ``path_xz`` (world x-z); each step targets node 7 at ``target_xz``."""
    ep = CraftedEpisode()
    pos = [[x, 0.0, z] for x, z in path_xz]
    steps = []
    for t, p in enumerate(pos[:-1]):
        pose = world_to_episode(ep.start_position, ep.start_yaw, p, ep.start_yaw)
        sub = None
        if target_xz is not None:
            q = [target_xz[0], 0.0, target_xz[1]]
            sub = tuple(world_to_episode(ep.start_position, ep.start_yaw, q, 0.0)[:2])
        steps.append(StepRecord(t, tuple(pose), 1, "none", 0.0, None if sub is None else 7,
                                sub, {}, 0, {}))  # fmt: skip
    actions = [1] * (len(pos) - 1)
    if stop_kind != "none":
        actions[-1] = 0
    log = AgentLog({}, 0, {}, steps=steps, rejected=list(rejected),
                   verifications=list(verifications), stop_kind=stop_kind)  # fmt: skip
    return EpisodeRecord("0", actions, pos, log, RunTimings(0, 0, 0, len(actions), None))


def _classify(rec, pixels=None, stop_kind="verified"):
    world = CraftedWorld()
    pixels = [0] * len(rec.positions) if pixels is None else pixels
    dist = world.geodesic_distance_to_goal(rec.positions[-1])
    ok = stop_kind != "none" and dist < 1.0
    f = episode_facts(world, CraftedEpisode(), rec, pixels, 100, stop_kind, ok, dist)
    return failure_class(f), f


def test_facts_from_a_crafted_world():
    seen = [0, 50, 0]
    # stopped beside the twin at (8, 0) without ever seeing the goal
    cls, f = _classify(_record([(4, 4), (6, 2), (7.0, 0.0)]))
    assert cls == "stopped_at_lookalike" and f.goal_frames_seen == 0 and not f.goal_reached
    assert f.lookalike_m == pytest.approx(0.75)
    # beside the blue chair
    assert _classify(_record([(4, 4), (2, 6), (0.0, 7.2)]))[0] == "stopped_at_other_instance"
    # beside the table (other category): elsewhere; goal never seen
    assert _classify(_record([(4, 4), (6, 6), (7.2, 8.0)]))[0] == "never_seen"
    assert _classify(_record([(4, 4), (6, 6), (7.2, 8.0)]), seen)[0] == "seen_not_targeted"
    # targeted the goal (node at its footprint) but stopped at the table
    rec = _record([(4, 4), (6, 6), (7.2, 8.0)], target_xz=(0.1, 0.3))
    cls, f = _classify(rec, seen)
    assert cls == "stopped_elsewhere" and f.targeted
    # a target 0.6 m off the footprint is not the goal
    assert not _classify(_record([(4, 4), (7.2, 8.0)], target_xz=(0.0, 0.85)), seen)[1].targeted
    # 1.5 m from the footprint: 0.5 m from the view ring, a success; 2.5 m: stopped near
    assert _classify(_record([(4, 4), (1.75, 0.0)]), seen)[0] == "verified"
    assert _classify(_record([(4, 4), (2.75, 0.0)]), seen)[0] == "stopped_near"
    # reached the goal, verification rejected node 7, then walked off and spent the budget
    rej = [Verification(1, 7, 0.2, False, False)]
    rec = _record([(4, 4), (1.0, 0.0), (4, 4)], (0.0, 0.3), "none", verifications=rej)
    cls, f = _classify(rec, seen, "none")
    assert cls == "targeted_rejected" and f.goal_reached and f.goal_dropped
    # the same without the rejection: budget spent after seeing the goal
    rec = _record([(4, 4), (1.0, 0.0), (4, 4)], (0.0, 0.3), "none")
    assert _classify(rec, seen, "none")[0] == "budget_spent_seen"
    assert _classify(_record([(4, 4), (5, 5)], stop_kind="none"), None, "none")[0] == (
        "budget_spent_unseen"
    )
    # given up (AgentLog.rejected) counts as dropped too
    rec = _record([(4, 4), (1.0, 0.0), (6, 6), (7.2, 8.0)], (0.0, 0.3), rejected=[7])
    assert _classify(rec, seen)[0] == "targeted_rejected"


# --- tables and the figure ----------------------------------------------------------------------


def _lines(cfg, classes, perception="oracle"):
    return [{"scene_id": "h", "episode_id": str(i), "failure": c, "perception": perception,
             "config": cfg} for i, c in enumerate(classes)]  # fmt: skip


def test_failure_tables_and_transitions():
    runs = {
        "baseline": _lines(
            "baseline", ["verified", "never_seen", "stopped_at_lookalike", "verified"]
        ),
        "term": _lines("term", ["verified", "never_seen", "verified", "stopped_near"]),
    }
    t = failures_table(runs)
    row = {r[1]: r for r in t.rows}["baseline"]
    col = t.columns.index("verified")
    assert row[2] == "4" and row[col] == "2 (50.0%)"
    assert row[t.columns.index("stopped_elsewhere")] == "0 (0.0%)"
    tr = transitions_table(runs)
    got = {(r[2], r[3]): (r[4], r[5]) for r in tr.rows}
    assert got == {
        ("stopped_at_lookalike", "verified"): ("fixed", "1"),
        ("verified", "stopped_near"): ("broken", "1"),
    }
    assert "4 paired episodes, 2 same class, 1 fixed, 1 broken, 0 changed" in tr.notes[-1]
    with pytest.raises(ValueError, match="not a known class"):
        failures_table({"baseline": _lines("baseline", ["lost"])})
    ax = plot_failure_breakdown(runs)
    assert len(ax.patches) == 2 * 4  # 2 bars x 4 classes present
    heights = sorted(
        round(p.get_height(), 6) for p in ax.patches if p.get_x() < 0.5 and p.get_height() > 0
    )
    assert heights == [25.0, 25.0, 50.0]  # baseline: verified 50%, never_seen, lookalike
