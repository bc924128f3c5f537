"""The MiniWorld house world: rendering (RGB / depth / ids of one frame), camera, motion."""

from __future__ import annotations

import importlib.util
import math
from dataclasses import replace

import numpy as np
import pytest

# importorskip would import MiniWorld before pyglet's headless switch: only look it up
if importlib.util.find_spec("miniworld") is None:
    pytest.skip("needs MiniWorld: pip install miniworld", allow_module_level=True)

from t2nav.core.contracts import Action  # noqa: E402
from t2nav.core.frames import yaw_to_quaternion  # noqa: E402
from t2nav.worlds.config import WorldConfig  # noqa: E402
from t2nav.worlds.episodes import (  # noqa: E402
    AgentState,
    Dataset,
    Episode,
    ImageGoal,
    InstanceImageGoal,
    ViewPoint,
    save_split,
)
from t2nav.worlds.minihouse import MiniHouseWorld, miniworld_dir  # noqa: E402
from t2nav.worlds.scene import SceneSpec, generate_scene  # noqa: E402

CAM = 0.88


def _box(oid, x, z, s, color, rgb):
    return dict(
        id=oid, category="box", kind="box", mesh=None, position=[x, 0.0, z], yaw_rad=0.0,
        size=[s, s, s], scale=1.0, footprint=[-s / 2, s / 2, -s / 2, s / 2], color=color,
        rgb=rgb, room=0, support=None,
    )  # fmt: skip


def _spec(objects=True, scene_id="tiny"):
    """Room a: x in [0, 4], z in [0, 3]; room b: x in [4, 7]; a door at x = 4, z in [1, 2]."""
    rooms = [
        dict(id=0, name="a", min_x=0.0, max_x=4.0, min_z=0.0, max_z=3.0,
             wall_tex="drywall_1", floor_tex="wood_1", ceil_tex="white_1"),
        dict(id=1, name="b", min_x=4.0, max_x=7.0, min_z=0.0, max_z=3.0,
             wall_tex="brick_wall_1", floor_tex="marble_1", ceil_tex="white_1"),
    ]  # fmt: skip
    doors = [dict(room_a=0, room_b=1, axis="z", at=4.0, min=1.0, max=2.0)]
    objs = [_box(1, 2.0, 1.0, 0.5, "red", [1.0, 0.2, 0.2]),
            _box(2, 5.5, 1.5, 0.4, "blue", [0.2, 0.3, 1.0])] if objects else []  # fmt: skip
    return SceneSpec(scene_id=scene_id, rooms=rooms, doors=doors, objects=objs)


def _episode(pos, yaw, scene_id="tiny", goal_id=1):
    return Episode(
        episode_id="0", scene_id=scene_id, start_position=tuple(pos),
        start_rotation=yaw_to_quaternion(yaw), goal_object_id=goal_id, goal_image_id=0,
        object_category="box", info={"geodesic_distance": 1.0},
    )  # fmt: skip


def _goal(oid=1):
    return InstanceImageGoal(
        position=(2.0, 0.0, 1.0), object_id=oid, object_category="box",
        view_points=[ViewPoint(AgentState((2.0, 0.0, 1.6), yaw_to_quaternion(0.0)), 0.5)],
        image_goals=[ImageGoal((2.0, CAM, 2.4), yaw_to_quaternion(0.0), 79.0, (90, 120))],
    )  # fmt: skip


@pytest.fixture(scope="module")
def world():
    w = MiniHouseWorld(WorldConfig(), dataset={"tiny_1": _goal(), "empty_1": _goal()})
    w.add_scene(_spec())
    w.add_scene(_spec(objects=False, scene_id="empty"))
    yield w
    w.close()


def test_depth_is_metric_along_optical_axis(world):
    world.reset(_episode((1.0, 0.0, 1.5), math.pi / 2))  # looks along -x at the wall x = 0
    rgb, depth, ids = world.render_agent_view((1.0, 0.0, 1.5), math.pi / 2)
    h, w = depth.shape
    assert depth.dtype == np.float32 and depth.shape == (120, 160) and rgb.shape == (120, 160, 3)
    assert depth[h // 2, w // 2] == pytest.approx(1.0, abs=2e-3)
    # along the optical axis, not the ray: the same 1.0 m at the image border
    assert depth[h // 2, 0] == pytest.approx(1.0, abs=2e-3)
    assert depth[h // 2, w - 1] == pytest.approx(1.0, abs=2e-3)
    assert not ids.any()


def test_intrinsics_predict_floor_wall_edge(world):
    """The wall (3 m ahead) meets the floor 0.88 m below the camera: row cy + f * 0.88 / 3."""
    K = world.config.intrinsics()
    _, depth, _ = world.render_agent_view((3.0, 0.0, 2.5), math.pi / 2)
    col = depth[:, depth.shape[1] // 2]
    edge = K[1, 2] + K[1, 1] * CAM / 3.0
    on_wall = np.abs(col - 3.0) < 5e-3
    last_wall_row = np.nonzero(on_wall)[0].max()
    assert abs(last_wall_row - edge) <= 1.0
    # floor pixels: depth from the pinhole model, z = f * 0.88 / (v - cy)
    v = np.arange(int(edge) + 2, depth.shape[0])
    np.testing.assert_allclose(col[v], K[1, 1] * CAM / (v - K[1, 2]), rtol=5e-3)
    # horizontal: the door (z in [1, 2]) seen from the room centre looking +x (yaw -pi/2)
    _, d2, _ = world.render_agent_view((2.0, 0.0, 1.5), -math.pi / 2)
    row = d2[60]
    far = np.nonzero(row > 2.05)[0]  # through the door: farther than the wall at 2 m
    u_pred = K[0, 2] + K[0, 0] * (np.array([1.0, 2.0]) - 1.5) / 2.0
    assert abs(far.min() - u_pred[0]) <= 1.0 and abs(far.max() - u_pred[1]) <= 1.0


def test_yaw_convention_matches_quaternion(world):
    # the red box (id 1) is at z = 1.0, straight ahead along -z of an agent at z = 2.5
    obs = world.reset(_episode((2.0, 0.0, 2.5), 0.0))
    assert (obs.instance_ids[:, 70:90] == 1).any()
    obs = world.reset(_episode((2.0, 0.0, 2.5), math.pi))
    assert not (obs.instance_ids == 1).any()
    # yaw +pi/2 (a left turn from -z) looks along -x: the box at x=2 is visible from x=3.5
    obs = world.reset(_episode((3.5, 0.0, 1.0), math.pi / 2))
    assert (obs.instance_ids[:, 70:90] == 1).any()
    assert miniworld_dir(0.0) == pytest.approx(math.pi / 2)  # MiniWorld looks along +x at 0


def test_ids_line_up_with_depth_and_rgb(world):
    pose = ((2.0, CAM, 2.6), 0.05)
    rgb, depth, ids = world.render_view(*pose)
    rgb0, depth0, ids0 = world.render_view(*pose, scene_id="empty")
    assert not ids0.any()
    obj = ids > 0
    assert obj.sum() > 200 and set(np.unique(ids)) == {0, 1}
    # the object is exactly where the depth (and the colour) differ from the empty house
    changed = np.abs(depth - depth0) > 1e-4
    np.testing.assert_array_equal(changed, obj)
    assert (depth[obj] < depth0[obj]).all()
    np.testing.assert_array_equal(rgb[~obj], rgb0[~obj])
    assert (np.abs(rgb.astype(int) - rgb0.astype(int)).sum(-1)[obj] > 0).mean() > 0.99
    # the box's front face (z = 1.25) is 1.35 m ahead of the camera
    h, w = ids.shape
    front = obj & (np.abs(depth - 1.35) < 0.01)
    assert front.sum() > 0.5 * obj.sum()
    assert ids[h - 1, w // 2] == 0 or depth[h - 1, w // 2] <= 1.36


def test_motion_turns_pose_and_budget(world):
    world.config = WorldConfig(max_steps=6)
    obs = world.reset(_episode((1.0, 0.0, 2.0), 0.0))
    assert np.allclose(obs.pose, 0.0)
    obs = world.step(Action.MOVE_FORWARD)
    np.testing.assert_allclose(world.agent_position(), [1.0, 0.0, 1.75], atol=1e-12)
    np.testing.assert_allclose(obs.pose, [0.25, 0.0, 0.0], atol=1e-12)
    assert not obs.collided and obs.step == 1
    world.step(Action.TURN_LEFT)
    obs = world.step(Action.MOVE_FORWARD)
    a = math.radians(30)
    np.testing.assert_allclose(obs.pose, [0.25 + 0.25 * math.cos(a), 0.25 * math.sin(a), a],
                               atol=1e-12)  # fmt: skip
    assert world.agent_yaw() == pytest.approx(a)
    world.step(Action.TURN_RIGHT)
    obs = world.step(Action.STOP)
    assert world.episode_over and obs.pose[2] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(RuntimeError):
        world.step(Action.MOVE_FORWARD)
    world.reset(_episode((1.0, 0.0, 2.0), 0.0))
    for _ in range(6):
        world.step(Action.TURN_LEFT)
    assert world.episode_over
    world.config = WorldConfig()


def test_collision_stops_at_contact_or_slides(world):
    # facing the wall z = 0 from 0.2 m: contact at z = radius = 0.10
    world.reset(_episode((1.0, 0.0, 0.2), 0.0))
    obs = world.step(Action.MOVE_FORWARD)
    assert obs.collided
    p = world.agent_position()
    assert p[0] == pytest.approx(1.0) and 0.10 <= p[2] <= 0.10 + 0.25 / 256 + 1e-9
    obs = world.step(Action.MOVE_FORWARD)
    assert obs.collided and world.agent_position()[2] == pytest.approx(p[2], abs=1e-3)
    # oblique (yaw 45 deg: heading (-0.707, -0.707)): slide along the wall in -x
    world.reset(_episode((1.0, 0.0, 0.2), math.pi / 4))
    obs = world.step(Action.MOVE_FORWARD)
    q = world.agent_position()
    assert obs.collided and q[2] >= 0.1 - 1e-9 and q[0] < 1.0 - 0.176
    assert q[0] == pytest.approx(1.0 - 0.25 * math.sqrt(0.5), abs=0.25 / 256 + 1e-9)
    world.config = replace(WorldConfig(), allow_sliding=False)
    world.reset(_episode((1.0, 0.0, 0.2), math.pi / 4))
    world.step(Action.MOVE_FORWARD)
    r = world.agent_position()
    assert r[0] - 1.0 == pytest.approx(r[2] - 0.2)  # stayed on the ray
    # no tunnelling through the shared wall x = 4 (door only at z in [1, 2]): from 0.12 m
    world.reset(_episode((3.88, 0.0, 2.5), -math.pi / 2))  # looks along +x
    obs = world.step(Action.MOVE_FORWARD)
    assert obs.collided and 3.88 <= world.agent_position()[0] <= 3.9 + 1e-9
    # through the door it passes
    world.reset(_episode((3.88, 0.0, 1.5), -math.pi / 2))
    obs = world.step(Action.MOVE_FORWARD)
    assert not obs.collided and world.agent_position()[0] == pytest.approx(4.13)
    # blocked by the box footprint (x in [1.75, 2.25], z in [0.75, 1.25]) from the south
    world.config = WorldConfig()
    world.reset(_episode((2.0, 0.0, 1.45), 0.0))
    obs = world.step(Action.MOVE_FORWARD)
    assert obs.collided and world.agent_position()[2] == pytest.approx(1.35, abs=2e-3)


def test_geodesic_distance_and_goal_image(world):
    obs = world.reset(_episode((2.0, 0.0, 2.6), 0.0))
    # view point at (2.0, 1.6): straight free line of 1.0 m
    assert world.geodesic_distance_to_goal() == pytest.approx(1.0, abs=0.03)
    d = world.geodesic_distance_to_goal(np.array([6.0, 0.0, 1.5]))
    assert d >= math.hypot(4.0, 0.1) - 1e-6 and d < 4.0 * 1.05 + 0.1
    assert obs.goal.rgb.shape == (90, 120, 3) and obs.goal.hfov_deg == 79.0
    assert (obs.goal.instance_ids == 1).sum() > 50
    d_obj = obs.goal.depth[obs.goal.instance_ids == 1]  # front face 1.15 m, top face to 1.65 m
    assert d_obj.min() > 1.14 and d_obj.max() < 1.66


def test_rendering_is_deterministic(world):
    a = world.render_view((1.0, CAM, 2.0), 0.3)
    b = world.render_view((1.0, CAM, 2.0), 0.3)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_goal_found_in_split_files_and_generated_house(tmp_path):
    spec = generate_scene(14, n_rooms=3)
    obj = spec.objects[0]
    free, origin, cell = spec.free_space()
    rc = np.argwhere(free)[0]
    x, z = origin + (rc[::-1] + 0.5) * cell
    key = f"{spec.scene_id}_{obj['id']}"
    goal = InstanceImageGoal(
        position=tuple(obj["position"]), object_id=obj["id"], object_category=obj["category"],
        view_points=[ViewPoint(AgentState((x, 0.0, z), yaw_to_quaternion(0.0)), 0.5)],
        image_goals=[ImageGoal((x, CAM, z), yaw_to_quaternion(0.0), 79.0, (120, 160))],
    )  # fmt: skip
    ep = Episode("e0", spec.scene_id, (x, 0.0, z), yaw_to_quaternion(1.0), obj["id"], 0,
                 obj["category"], {"geodesic_distance": 0.0})  # fmt: skip
    save_split(Dataset([ep], {key: goal}), tmp_path / "episodes", "ci")
    spec.save(tmp_path / "scenes" / f"{spec.scene_id}.json")
    w = MiniHouseWorld(scenes_dir=tmp_path / "scenes", episodes_root=tmp_path / "episodes")
    try:
        obs = w.reset(ep)
        assert w.geodesic_distance_to_goal() == pytest.approx(0.0, abs=0.05)
        assert set(np.unique(obs.instance_ids)) <= {0} | {o["id"] for o in spec.objects}
        bad = replace(ep, goal_object_id=999)
        with pytest.raises(ValueError, match="not in the dataset"):
            w.reset(bad)
    finally:
        w.close()


def test_world_protocol_and_threads(world):
    import threading

    from t2nav.core.contracts import World

    assert isinstance(world, World)
    ref = world.render_view((1.0, CAM, 2.0), 0.3)
    out = {}

    def job(k):  # one world per thread, as the evaluation runner's Dask threads do
        w = MiniHouseWorld(WorldConfig())
        w.add_scene(_spec())
        try:
            res = [w.render_view((1.0, CAM, 2.0), 0.3, scene_id="tiny") for _ in range(3)]
            out[k] = all(np.array_equal(a, b) for r in res for a, b in zip(r, ref))
        finally:
            w.close()

    threads = [threading.Thread(target=job, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out == {0: True, 1: True}


def test_gym_wrapper_rewards_geodesic_progress(world):
    from t2nav.worlds.minihouse import MiniHouseGymEnv

    world.config = WorldConfig()
    goal = _goal()
    goal.image_goals[0] = replace(goal.image_goals[0], image_dimensions=(120, 160))
    world.add_goals({"tiny_1": goal})
    env = MiniHouseGymEnv(world, [_episode((2.0, 0.0, 2.6), 0.0)])
    obs, info = env.reset()
    assert env.observation_space.contains(obs)
    assert info["distance_to_goal"] == pytest.approx(1.0, abs=0.03)
    obs, r, term, trunc, info = env.step(int(Action.MOVE_FORWARD))  # 0.25 m closer
    assert r == pytest.approx(0.25, abs=0.02) and not term and not trunc
    for _ in range(3):
        env.step(int(Action.MOVE_FORWARD))
    obs, r, term, trunc, info = env.step(int(Action.STOP))
    assert term and r > 2.5 - 0.05 and info["distance_to_goal"] < 0.05
    world.add_goals({"tiny_1": _goal()})


def test_ids_exact_for_meshes_in_generated_house():
    """Mesh objects too: id pixels are exactly where the depth differs from the empty house."""
    spec = generate_scene(14, n_rooms=3)
    empty = SceneSpec(scene_id="bare", rooms=spec.rooms, doors=spec.doors, objects=[])
    w = MiniHouseWorld()
    w.add_scene(spec)
    w.add_scene(empty)
    free, origin, cell = spec.free_space()
    cells = np.argwhere(free)
    rng = np.random.default_rng(0)
    seen = set()
    try:
        for _ in range(6):
            x, z = origin + (cells[rng.integers(len(cells))][::-1] + 0.5) * cell
            yaw = rng.uniform(-math.pi, math.pi)
            rgb, depth, ids = w.render_view((x, CAM, z), yaw, scene_id=spec.scene_id)
            _, depth0, _ = w.render_view((x, CAM, z), yaw, scene_id="bare")
            np.testing.assert_array_equal(np.abs(depth - depth0) > 1e-4, ids > 0)
            seen |= set(np.unique(ids).tolist())
    finally:
        w.close()
    assert seen - {0} and seen <= {0} | {o["id"] for o in spec.objects}
