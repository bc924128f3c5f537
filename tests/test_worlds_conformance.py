"""The World conformance suite: what every :class:`t2nav.core.contracts.World` must do.

One parametrised module; each test runs on every world:

- ``minihouse``: MiniHouseWorld on the shipped ci split (needs MiniWorld);
- ``mesh``: MeshWorld on the ci houses exported to GLB in a temporary folder (needs trimesh,
  moderngl and MiniWorld's assets for the export);
- ``habitat``: HabitatWorld on HM3D, wherever habitat-sim imports and ``T2NAV_HM3D_EPISODES``
  (folder of the InstanceImageNav v3 splits) and ``T2NAV_HM3D_SCENES``
  (``data/scene_datasets``) are set; skipped otherwise, naming the conda command.

All worlds run one test profile (the embedded defaults with a visible depth range and a
short budget), so the expected numbers are the profile's own.
"""

from __future__ import annotations

import importlib.util
import math
import os
from dataclasses import dataclass, replace
from typing import Any, Callable

import numpy as np
import pytest

from t2nav.core.contracts import Action, World
from t2nav.core.frames import quaternion_to_pitch, quaternion_to_yaw, wrap_angle
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.episodes import load_split

CONFIG = WorldConfig(depth_min_m=0.3, depth_max_m=4.0, max_steps=60)
CONDA = "conda install habitat-sim=0.3.3 withbullet headless -c conda-forge -c aihabitat"


@dataclass
class Case:
    name: str
    world: Any
    episodes: list
    goals: Callable  # episode -> InstanceImageGoal
    render_goal: Callable  # ImageGoal -> (rgb, depth, ids) from the goal camera
    exact_position: bool = True  # the navmesh may snap the start's height


def _need(*modules: str) -> None:
    for m in modules:
        if importlib.util.find_spec(m) is None:
            pytest.skip(f"needs {m}: ./setup.sh installs it")


def _minihouse(tmp_path_factory) -> Case:
    _need("miniworld")
    from t2nav.worlds.minihouse import MiniHouseWorld

    ds = load_split(None, "ci")
    w = MiniHouseWorld(CONFIG, dataset=ds)

    def render(ig):
        yaw, pitch = quaternion_to_yaw(ig.rotation), quaternion_to_pitch(ig.rotation)
        return w.render_view(
            ig.position, yaw, hfov_deg=ig.hfov, size=ig.image_dimensions, pitch_rad=pitch
        )

    return Case("minihouse", w, list(ds.episodes), ds.goal_of, render)


def _mesh(tmp_path_factory) -> Case:
    _need("trimesh", "moderngl", "miniworld")
    from t2nav.worlds.mesh import MeshWorld, export_split

    out = tmp_path_factory.mktemp("conformance_mesh")
    export_split("ci", out)
    w, ds = MeshWorld.from_split(out / "instance_imagenav", "ci", config=CONFIG)

    def render(ig):
        return w.render_view(ig.position, ig.rotation, ig.hfov, ig.image_dimensions)

    return Case("mesh", w, list(ds.episodes), ds.goal_of, render)


def _habitat(tmp_path_factory) -> Case:  # pragma: no cover - needs habitat-sim and HM3D
    if importlib.util.find_spec("habitat_sim") is None:
        pytest.skip(f"habitat-sim is not installed (no Linux wheel on PyPI): {CONDA}")
    root, scenes = os.environ.get("T2NAV_HM3D_EPISODES"), os.environ.get("T2NAV_HM3D_SCENES")
    if not (root and scenes):
        pytest.skip("set T2NAV_HM3D_EPISODES and T2NAV_HM3D_SCENES to run HabitatWorld here")
    from t2nav.worlds.habitat import HabitatWorld

    ds = load_split(root, "val")
    w = HabitatWorld(ds, scenes_dir=scenes, config=CONFIG)

    def render(ig):
        g = w.render_image_goal(ig)
        return g.rgb, g.depth, g.instance_ids

    return Case("habitat", w, list(ds.episodes[:6]), ds.goal_of, render, exact_position=False)


@pytest.fixture(scope="module", params=["minihouse", "mesh", "habitat"])
def case(request, tmp_path_factory):
    make = {"minihouse": _minihouse, "mesh": _mesh, "habitat": _habitat}[request.param]
    c = make(tmp_path_factory)
    yield c
    c.world.close()


def _moved(world, before) -> float:
    return float(np.linalg.norm((world.agent_position() - before)[[0, 2]]))


def test_is_a_world_and_resets_at_the_episode_origin(case):
    assert isinstance(case.world, World)
    for ep in case.episodes[:4]:
        obs = case.world.reset(ep)
        np.testing.assert_allclose(obs.pose, 0.0, atol=1e-6)
        assert obs.step == 0 and not obs.collided and not case.world.episode_over
        got, want = case.world.agent_position(), np.asarray(ep.start_position)
        np.testing.assert_allclose(got[[0, 2]], want[[0, 2]], atol=1e-6)
        if case.exact_position:
            assert got[1] == pytest.approx(want[1], abs=1e-6)


def test_turns_turn_by_the_profile_angle(case):
    turn = math.radians(CONFIG.turn_angle_deg)
    case.world.reset(case.episodes[0])
    start = case.world.agent_position()
    theta = 0.0
    for a, sign in ((Action.TURN_LEFT, 1), (Action.TURN_LEFT, 1), (Action.TURN_RIGHT, -1)):
        obs = case.world.step(a)
        theta = float(wrap_angle(theta + sign * turn, include_pi=True))
        assert obs.pose[2] == pytest.approx(theta, abs=1e-5) and not obs.collided
        np.testing.assert_allclose(case.world.agent_position(), start, atol=1e-6)


def test_forward_moves_the_step_along_the_heading_unless_blocked(case):
    step = CONFIG.forward_step_m
    free = blocked = 0
    for ep in case.episodes[:3]:
        case.world.reset(ep)
        for _ in range(40):
            before = case.world.agent_position()
            obs = case.world.step(Action.MOVE_FORWARD)
            moved = _moved(case.world, before)
            if obs.collided:  # a blocked move is flagged and falls short of the step
                assert moved < step - 1e-6
                blocked += 1
                break
            assert moved == pytest.approx(step, abs=1e-5)
            assert obs.pose[1] == pytest.approx(0.0, abs=1e-5)  # along the start heading
            assert obs.pose[2] == pytest.approx(0.0, abs=1e-6)
            free += 1
    assert free > 0 and blocked > 0, (free, blocked)


def test_depth_is_metric_and_in_the_profile_range(case):
    h, w = CONFIG.height_px, CONFIG.width_px
    checked = 0
    for ep in case.episodes:
        obs = case.world.reset(ep)
        for _ in range(12):
            d = obs.depth
            assert d.dtype == np.float32 and d.shape == (h, w)
            valid = d > 0
            assert np.all(d[valid] >= CONFIG.depth_min_m - 1e-6)
            assert np.all(d[valid] <= CONFIG.depth_max_m + 1e-6)
            # metric: stepping 0.25 m along the optical axis shortens the axis depth by 0.25 m
            c0 = float(d[h // 2 - 1 : h // 2 + 1, w // 2 - 1 : w // 2 + 1].mean())
            i0 = set(np.unique(obs.instance_ids[h // 2 - 1 : h // 2 + 1, w // 2 - 1 : w // 2 + 1]))
            obs = case.world.step(Action.MOVE_FORWARD)
            if case.world.episode_over:
                break
            d1 = obs.depth[h // 2 - 1 : h // 2 + 1, w // 2 - 1 : w // 2 + 1]
            ids1 = obs.instance_ids[h // 2 - 1 : h // 2 + 1, w // 2 - 1 : w // 2 + 1]
            lo, hi = CONFIG.depth_min_m + 0.3, CONFIG.depth_max_m - 0.3
            if not obs.collided and lo < c0 < hi and i0 == {0} and set(np.unique(ids1)) == {0}:
                assert c0 - float(d1.mean()) == pytest.approx(CONFIG.forward_step_m, abs=0.03)
                checked += 1
            if obs.collided:
                obs = case.world.step(Action.TURN_LEFT)
        if checked >= 3:
            break
    assert checked >= 1


def test_goal_image_is_a_render_from_the_goal_camera(case):
    for ep in case.episodes[::3]:
        obs = case.world.reset(ep)
        ig = case.goals(ep).image_goals[int(ep.goal_image_id)]
        rgb, depth, ids = case.render_goal(ig)
        assert obs.goal.rgb.shape == (*ig.image_dimensions, 3)
        np.testing.assert_array_equal(obs.goal.rgb, rgb)
        np.testing.assert_array_equal(obs.goal.depth, depth)
        np.testing.assert_array_equal(obs.goal.instance_ids, ids)
        assert obs.goal.hfov_deg == pytest.approx(ig.hfov)
        assert int(ep.goal_object_id) in set(np.unique(ids))  # the goal is in its image


def test_category_table_covers_every_id(case):
    for ep in case.episodes[::2]:
        obs = case.world.reset(ep)
        table = obs.categories
        assert table and all(isinstance(v, str) and v for v in table.values())
        assert 0 not in table or table[0]  # 0 = nothing, never needed
        assert set(np.unique(obs.goal.instance_ids)) - {0} <= set(table)
        assert table[int(ep.goal_object_id)]
        for a in (Action.TURN_LEFT, Action.MOVE_FORWARD, Action.TURN_LEFT, Action.TURN_LEFT):
            obs = case.world.step(a)
            assert set(np.unique(obs.instance_ids)) - {0} <= set(obs.categories)
            assert obs.categories == table


def test_episode_ends_at_stop_or_at_max_steps(case):
    ep = case.episodes[0]
    case.world.reset(ep)
    case.world.step(Action.TURN_LEFT)
    obs = case.world.step(Action.STOP)
    assert case.world.episode_over and obs.step == 2
    with pytest.raises(RuntimeError):
        case.world.step(Action.TURN_LEFT)
    case.world.reset(ep)
    for k in range(1, CONFIG.max_steps + 1):
        assert not case.world.episode_over
        obs = case.world.step(Action.TURN_LEFT if k % 2 else Action.TURN_RIGHT)
        assert obs.step == k
    assert case.world.episode_over


def test_test_profile_is_the_embedded_one_but_for_depth_and_budget():
    diff = {k for k in WorldConfig.__dataclass_fields__ if getattr(CONFIG, k) != getattr(
        WorldConfig(), k)}  # fmt: skip
    assert diff == {"depth_min_m", "depth_max_m", "max_steps"}
    assert replace(CONFIG, depth_min_m=0.0, depth_max_m=10.0, max_steps=500) == WorldConfig()
