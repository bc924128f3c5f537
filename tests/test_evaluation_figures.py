"""Figures: frame conversion by hand, frontier extraction, and that the figures draw."""

from __future__ import annotations

import gzip
import math

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

from t2nav.core.frames import episode_to_world, yaw_to_quaternion  # noqa: E402
from t2nav.core.record import (  # noqa: E402
    AgentLog,
    EpisodeRecord,
    LoopEvent,
    RunTimings,
    StepRecord,
)
from t2nav.evaluation.reporting.animation import write_gif  # noqa: E402
from t2nav.evaluation.reporting.figures import comparison_figures, pick_episodes, plot_summary  # noqa: E402
from t2nav.evaluation.runs import files as RF  # noqa: E402
from t2nav.evaluation.runs import lines as R  # noqa: E402
from t2nav.evaluation.runs.datasets import episode_key  # noqa: E402
from t2nav.evaluation.runs.logs import log_path, read_log, write_log  # noqa: E402


def test_episode_to_world_by_hand():
    # yaw 0 looks along -z; left of that is -x (habitat frame, y up)
    start = (1.0, 0.0, 2.0)
    got = episode_to_world(start, 0.0, [[1.0, 0.0], [0.0, 1.0]])
    assert np.allclose(got, [[1.0, 1.0], [0.0, 2.0]])
    # yaw +90 deg (turned left) looks along -x; left is +z
    got = episode_to_world(start, math.pi / 2, [[1.0, 0.0], [0.0, 1.0]])
    assert np.allclose(got, [[0.0, 2.0], [1.0, 3.0]])


def _step(t, subgoal, target=None):
    return StepRecord(t, (0.1 * t, 0.0, 0.0), 1, "none", 0.0, target, subgoal,
                      {"3": 0.5}, 4, {"perception": 1.0})  # fmt: skip


def _record(n, subgoals, targets=None, eid="7", pos=None):
    """An n-action record whose steps carry ``subgoals`` in turn (in equal consecutive blocks)
    and whose world positions lie on a line."""
    targets = targets or [None] * len(subgoals)
    block = [t * len(subgoals) // n for t in range(n)]
    steps = [_step(t, subgoals[b], targets[b]) for t, b in enumerate(block)]
    loops = [LoopEvent(10, 0, (0.0, 0.0), 0.9, 0.1)]
    agent = AgentLog(config={"use_tslc": True}, seed=0, goal_graph={}, steps=steps,
                     loop_detections=loops, scene_graph={"nodes": []})  # fmt: skip
    if pos is None:
        pos = np.array([0.3, 0.0, 0.4]) + np.linspace(0, 1, n + 1)[:, None] * [1.0, 0.0, 0.5]
    return EpisodeRecord(eid, [1] * n, pos, agent, RunTimings(1.0, 2.0, 0.1, n, n / 3.0))


def test_frontier_goals_from_agent_steps():
    steps = [
        _step(0, None),
        _step(1, (1.0, 2.0)),
        _step(2, (1.0, 2.0)),
        _step(3, (5.0, 5.0), target=3),  # approaching a candidate: not a frontier
        _step(4, (0.5, -1.0)),
    ]
    log = AgentLog(config={}, seed=0, goal_graph={}, steps=steps)
    assert np.allclose(log.frontier_goals(), [[1.0, 2.0], [0.5, -1.0]])
    assert AgentLog(config={}, seed=0, goal_graph={}).frontier_goals().shape == (0, 2)


def test_log_round_trip_keeps_what_figures_read(tmp_path):
    rec = _record(5, [(1.0, 2.0), (0.5, -1.0)])
    rec.positions[1, 0] += 1.23456789e-3
    path = write_log(tmp_path / "logs", "house_0/7", rec)
    assert path == log_path(tmp_path / "logs", "house_0/7") and path.name == "house_0__7.json.gz"
    back = read_log(path)
    assert isinstance(back, EpisodeRecord) and back.actions == rec.actions
    assert np.allclose(back.positions, rec.positions, atol=1e-4)
    assert back.positions[1, 0] == round(rec.positions[1, 0], 4)  # slimmed to 0.1 mm
    assert np.allclose(back.agent.frontier_goals(), rec.agent.frontier_goals())
    # JSON keeps values, not tuple types: compare the records' JSON forms
    assert back.to_dict()["agent"]["loop_detections"] == rec.to_dict()["agent"]["loop_detections"]
    assert [s.subgoal and tuple(s.subgoal) for s in back.agent.steps] == [
        s.subgoal for s in rec.agent.steps
    ]
    assert back.agent.steps[0].beliefs == {} and back.agent.scene_graph is None  # slimmed
    assert back.timings == rec.timings
    path.write_bytes(gzip.compress(b'{"positions": []}'))
    with pytest.raises(ValueError, match="schema"):
        read_log(path)


def _line(cfg, eid, scene, path, succ=True):
    return R.make_line(
        episode_id=eid, scene_id=scene, object_category="chair", split="t", config=cfg,
        perception="oracle", config_hash="h" + cfg, seed=0, success_1m=succ, spl_1m=0.5 * succ,
        success_0p1m=False, spl_0p1m=0.0, distance_to_goal_m=0.5, path_length_m=path, d0_m=2.0,
        success_0p2m=False, spl_0p2m=0.0, failure="verified" if succ else "stopped_near",
        goal_frames_seen=1, goal_reached=succ,
        steps=10, stop_called=True, stop_kind="verified", loop_detections=0,
        loop_detections_true=0, loop_true_events=0, loop_events_detected=0, distractors=0,
        lookalike=False, data_hash="", git_commit=None, tree_clean=None, wall_time_s=0.1,
        versions={},
        recognition="detector", loops="off", loop_true_events_exploring=0,
        loop_events_detected_exploring=0, loop_detections_true_strict=0,
        loop_true_events_by_mode={},
        redundant_share_30=None, revisit_steps_exploring=None, area_seen_m2_at=None,
        new_area_per_m=None, coverage_curve_m2=None,
        loop_detections_previous=0, loop_detections_zero=0,
    )  # fmt: skip


def test_pick_episodes_by_path_difference():
    a = [_line("baseline", str(i), "s", p) for i, p in enumerate([5.0, 9.0, 3.0])]
    b = [_line("full", str(i), "s", p) for i, p in enumerate([5.5, 4.0, 6.0])]
    assert pick_episodes(a, b, 2) == ["s/1", "s/2"]


def test_comparison_figures_draw_on_a_generated_house(tmp_path):
    from t2nav.worlds.episodes import (
        AgentState,
        Dataset,
        Episode,
        ImageGoal,
        InstanceImageGoal,
        ViewPoint,
    )  # fmt: skip
    from t2nav.worlds.scene import generate_scene

    spec = generate_scene(0)
    obj = spec.objects[0]
    free, origin, cell = spec.free_space(cell_m=0.1)
    rows, cols = np.nonzero(free)
    start = (origin[0] + (cols[0] + 0.5) * cell, 0.0, origin[1] + (rows[0] + 0.5) * cell)
    q = yaw_to_quaternion(0.3)
    goal = InstanceImageGoal(
        position=tuple(obj["position"]), object_id=obj["id"], object_category=obj["category"],
        view_points=[ViewPoint(AgentState(start, q), 0.5)],
        image_goals=[ImageGoal(start, q, 79.0, (120, 160))],
    )  # fmt: skip
    ep = Episode("7", spec.scene_id, start, q, obj["id"], 0, obj["category"],
                 {"geodesic_distance": 3.0})  # fmt: skip
    dataset = Dataset([ep], {ep.goal_key: goal})
    key = episode_key(ep)
    for cfg, n in (("baseline", 30), ("full", 12)):
        with RF.ResultWriter(tmp_path / f"{cfg}.jsonl") as w:
            w.write(_line(cfg, "7", spec.scene_id, float(n)))
        pos = np.array(start) + np.linspace(0, 1, n)[:, None] * np.array([1.0, 0.0, 0.5])
        write_log(tmp_path / "logs" / cfg, key, _record(n - 1, [(0.5, 0.0), (1.0, 0.2)], pos=pos))
    fig6, fig7 = comparison_figures(tmp_path, dataset, lambda sid: spec)
    assert len(fig6.axes) == 2 and len(fig7.axes) == 1
    traj = [ln for ln in fig7.axes[0].lines if len(ln.get_xdata()) > 2]
    assert len(traj) == 2  # both trajectories overlaid
    # the two frontier goals of each run, mapped to world x-z, drawn last on each panel
    want = episode_to_world(ep.start_position, ep.start_yaw, [(0.5, 0.0), (1.0, 0.2)])
    for ax in fig6.axes:
        assert np.allclose(ax.collections[-1].get_offsets(), want)
    assert key in fig7.axes[0].get_title()
    with pytest.raises(ValueError, match="no episode has logs"):
        comparison_figures(tmp_path, dataset, lambda sid: spec, keys=["nope/1"])


def test_write_gif_frames(tmp_path):
    iio = pytest.importorskip("imageio.v3")
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 255, size=(5, 6, 8, 3), dtype=np.uint8)
    path = write_gif(frames, tmp_path / "a.gif", goal_rgb=frames[0], scale=2)
    back = iio.imread(path, index=None)
    assert back.shape[0] == 5 and back.shape[1:3] == (12, 16 + 4 + 16)  # view, 4 px gap, goal


def test_plot_summary_returns_axes():
    runs = {"baseline": [_line("baseline", str(i), "s", 3.0, i % 2 == 0) for i in range(6)]}
    ax = plot_summary(runs, n_resamples=100)
    assert ax.get_ylabel() == "percent"
    assert len(ax.patches) == 6  # SR and SPL at 1.0, 0.2 and 0.1 m
