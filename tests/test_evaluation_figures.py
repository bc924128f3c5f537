"""Figures: frame conversion by hand, frontier extraction, and that the figures draw."""

from __future__ import annotations

import math

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

from t2nav.evaluation import results as R  # noqa: E402
from t2nav.evaluation.episode_run import episode_key, write_log  # noqa: E402
from t2nav.evaluation.figures import (  # noqa: E402
    comparison_figures,
    episode_to_world,
    frontier_goals,
    pick_episodes,
    plot_summary,
    write_gif,
)
from t2nav.evaluation.runner import EvalJob  # noqa: E402


class _Ep:
    def __init__(self, yaw, start=(1.0, 0.0, 2.0)):
        self.start_yaw, self.start_position = yaw, start


def test_episode_to_world_by_hand():
    # yaw 0 looks along -z; left of that is -x (habitat frame, y up)
    got = episode_to_world(_Ep(0.0), [[1.0, 0.0], [0.0, 1.0]])
    assert np.allclose(got, [[1.0, 1.0], [0.0, 2.0]])
    # yaw +90 deg (turned left) looks along -x; left is +z
    got = episode_to_world(_Ep(math.pi / 2), [[1.0, 0.0], [0.0, 1.0]])
    assert np.allclose(got, [[0.0, 2.0], [1.0, 3.0]])


def test_frontier_goals_from_agent_steps():
    log = {"steps": [
        {"subgoal": None, "target": None},
        {"subgoal": [1.0, 2.0], "target": None},
        {"subgoal": [1.0, 2.0], "target": None},
        {"subgoal": [5.0, 5.0], "target": 3},  # approaching a candidate: not a frontier
        {"subgoal": [0.5, -1.0], "target": None},
    ]}  # fmt: skip
    assert np.allclose(frontier_goals(log), [[1.0, 2.0], [0.5, -1.0]])
    assert np.allclose(frontier_goals({"frontier_goals": [[3, 4]]}), [[3, 4]])
    assert frontier_goals({}).shape == (0, 2)


def _line(cfg, eid, scene, path, succ=True):
    return R.make_line(
        episode_id=eid, scene_id=scene, object_category="chair", split="t", config=cfg,
        config_hash="h" + cfg, seed=0, success_1m=succ, spl_1m=0.5 * succ, success_0p1m=False,
        spl_0p1m=0.0, distance_to_goal_m=0.5, path_length_m=path, d0_m=2.0, steps=10,
        stop_called=True, loop_detections=0, distractors=0, data_hash="", wall_time_s=0.1,
        versions={},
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
        yaw_to_quaternion,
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
        with R.ResultWriter(tmp_path / f"{cfg}.jsonl") as w:
            w.write(_line(cfg, "7", spec.scene_id, float(n)))
        pos = np.array(start) + np.linspace(0, 1, n)[:, None] * np.array([1.0, 0.0, 0.5])
        job = EvalJob(config=cfg, agent_config=None, world_config=None)
        write_log(tmp_path / "logs" / cfg, ep, job, pos, [1] * (n - 1),
                   {"frontier_goals": [[0.5, 0.0], [1.0, 0.2]]})  # fmt: skip
    fig6, fig7 = comparison_figures(tmp_path, dataset, lambda sid: spec)
    assert len(fig6.axes) == 2 and len(fig7.axes) == 1
    traj = [ln for ln in fig7.axes[0].lines if len(ln.get_xdata()) > 2]
    assert len(traj) == 2  # both trajectories overlaid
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
    assert len(ax.patches) == 4
