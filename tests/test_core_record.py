"""The typed episode record: JSON round trip and clear errors on bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from t2nav.core.record import (
    RECORD_SCHEMA,
    AgentLog,
    EpisodeRecord,
    LoopEvent,
    RunTimings,
    StepRecord,
    Verification,
)


def _record() -> EpisodeRecord:
    loop = LoopEvent(t=20, matched_step=10, matched_xy=(1.0, -0.5), confidence=0.9, distance=0.2)
    steps = [
        StepRecord(0, (0.0, 0.0, 0.0), 2, "none", 0.0, None, None, {}, 0, {"perception": 1.0}),
        StepRecord(
            1, (0.0, 0.0, 0.5), 1, "partial", 0.5, None, (2.0, 1.0), {"3": 0.4}, 4, {}, loop=loop
        ),  # fmt: skip
        StepRecord(2, (0.25, 0.0, 0.5), 1, "full", 1.0, 3, (2.0, 1.0), {"3": 0.7}, 5, {}),
        StepRecord(3, (0.5, 0.0, 0.5), 0, "full", 1.0, 3, (2.0, 1.0), {"3": 0.8}, 5, {}),
    ]
    log = AgentLog(
        config={"use_term": True},
        seed=0,
        goal_graph={"label": "chair"},
        steps=steps,
        loop_detections=[loop],
        verifications=[Verification(3, 3, 0.8, True, False)],
    )
    return EpisodeRecord(
        episode_id="7",
        actions=[2, 1, 1, 0],
        positions=np.arange(15, dtype=float).reshape(5, 3),
        agent=log,
        timings=RunTimings(0.1, 0.2, 0.05, 4, 13.3),
    )


def test_round_trip_through_json_is_exact():
    rec = _record()
    back = EpisodeRecord.from_dict(json.loads(json.dumps(rec.to_dict())))
    assert back.agent == rec.agent
    assert back.actions == rec.actions and back.timings == rec.timings
    np.testing.assert_array_equal(back.positions, rec.positions)
    assert back.stopped and back.agent.n_steps == 4


def test_frontier_goals_are_untargeted_subgoals_without_repeats():
    goals = _record().agent.frontier_goals()
    np.testing.assert_array_equal(goals, [[2.0, 1.0]])


def test_positions_must_match_the_actions():
    with pytest.raises(ValueError, match=r"positions must be \(T \+ 1, 3\)"):
        EpisodeRecord("e", [1, 1], np.zeros((2, 3)), _record().agent, _record().timings)


def test_other_schema_and_missing_fields_are_refused_with_the_source():
    doc = _record().to_dict()
    with pytest.raises(ValueError, match=r"log\.json: field 'schema' is 99"):
        EpisodeRecord.from_dict({**doc, "schema": 99}, source="log.json")
    del doc["timings"]
    with pytest.raises(ValueError, match="log.json: not an episode record"):
        EpisodeRecord.from_dict(doc, source="log.json")
    assert RECORD_SCHEMA == 3


def test_a_schema_2_record_reads_with_its_steps_mode_unknown():
    from t2nav.core.record import LEGACY_MODE, MODES, StepRecord

    doc = _record().to_dict()
    assert doc["schema"] == 3 and all(s["mode"] in MODES for s in doc["agent"]["steps"])
    old = {**doc, "schema": 2}
    for s in old["agent"]["steps"]:
        del s["mode"]
    back = EpisodeRecord.from_dict(old)
    assert back.schema == 2 and {s.mode for s in back.agent.steps} == {LEGACY_MODE}
    with pytest.raises(ValueError, match="mode"):
        StepRecord(0, (0.0, 0.0, 0.0), 1, "none", 0.0, None, None, {}, 0, {}, mode="lost")
