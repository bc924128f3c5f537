"""The habitat-sim adapter: gated on habitat-sim, which cannot be installed on these machines.

The HM3D check runs only where habitat-sim imports. The rest runs the adapter against a
stand-in module that tests its glue only (see the comment above ``_fake_habitat_sim``): it is
not habitat-sim. The shared loader is tested on real-format (HM3D v3 style) files in
test_worlds_episodes.py.
"""

from __future__ import annotations

import importlib.util
import math
import os
import sys
import types

import numpy as np
import pytest
from test_worlds_episodes import split_content, write_split

from t2nav.core.contracts import Action
from t2nav.core.frames import yaw_to_quaternion
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.episodes import load_split
from t2nav.worlds.habitat import INSTALL_HINT, HabitatWorld, habitat_available

HAVE_HABITAT = importlib.util.find_spec("habitat_sim") is not None
SKIP_REASON = (
    "habitat-sim is not installed (no Linux wheel on PyPI); "
    "install it with `conda env create -f environment.yml`"
)


def test_install_hint_names_conda_env():
    assert "conda env create -f environment.yml" in INSTALL_HINT
    ok, text = habitat_available()
    assert ok == HAVE_HABITAT
    if not ok:
        assert "conda env create -f environment.yml" in text


@pytest.mark.skipif(HAVE_HABITAT, reason="habitat-sim is installed here")
def test_constructor_without_habitat_sim_says_how_to_install():
    with pytest.raises(ImportError, match="conda env create -f environment.yml"):
        HabitatWorld(dataset=None)


@pytest.mark.skipif(not HAVE_HABITAT, reason=SKIP_REASON)
def test_habitat_world_on_hm3d_episode():  # pragma: no cover - needs habitat-sim and HM3D
    root = os.environ.get("T2NAV_HM3D_EPISODES")
    scenes = os.environ.get("T2NAV_HM3D_SCENES")
    if not (root and scenes):
        pytest.skip(
            "set T2NAV_HM3D_EPISODES (folder of instance_imagenav/hm3d/v3 splits) and "
            "T2NAV_HM3D_SCENES (data/scene_datasets) to run the HM3D check"
        )
    ds = load_split(root, "val")
    world = HabitatWorld(ds, scenes_dir=scenes)
    try:
        ep = ds.episodes[0]
        obs = world.reset(ep)
        assert obs.rgb.dtype == np.uint8 and obs.depth.dtype == np.float32
        assert obs.pose == pytest.approx([0.0, 0.0, 0.0], abs=1e-4)
        d0 = world.geodesic_distance_to_goal()
        assert d0 == pytest.approx(ep.geodesic_distance, rel=0.05)
        assert ds.goal_of(ep).object_id in np.unique(obs.goal.instance_ids)
        q = yaw_to_quaternion(0.0)
        assert len(q) == 4
    finally:
        world.close()


# --- the adapter's glue against a stand-in for habitat-sim's public API ------------------
# NOT a simulator and not habitat-sim: a point agent that moves freely inside a disk of
# WALL_M around where it was placed (moves leaving it are blocked), constant images, a
# two-object semantic scene. It checks only the adapter's glue (sensor specs, profile
# settings passed through, the temporary goal sensors, the category table, depth clipping,
# the episode-frame pose, STOP and the budget); it cannot catch a wrong use of the real API.
# The real checks are test_habitat_world_on_hm3d_episode above and the conformance suite
# (tests/test_worlds_conformance.py), both run where habitat-sim imports.

WALL_M = 0.3


def _fake_habitat_sim():
    hs = types.ModuleType("habitat_sim")
    agent_mod = types.ModuleType("habitat_sim.agent")
    utils_mod = types.ModuleType("habitat_sim.utils")
    common_mod = types.ModuleType("habitat_sim.utils.common")

    class Quat:
        def __init__(self, x, y, z, w):
            self.x, self.y, self.z, self.w = x, y, z, w

    def quat_from_coeffs(c):
        return Quat(*[float(v) for v in c])

    class Spec:
        def __init__(self, *a, **kw):
            self.__dict__.update(kw)
            self.args = a

    class AgentState:
        def __init__(self, position=None, rotation=None, sensor_states=None):
            self.position = np.asarray(position, dtype=float)
            self.rotation = rotation
            self.sensor_states = dict(sensor_states or {})

    class Sensor:
        def __init__(self, spec):
            self.spec, self.drawn = spec, 0

        def draw_observation(self):
            self.drawn += 1

        def get_observation(self):
            h, w = self.spec.resolution
            kind = self.spec.sensor_type
            if kind == "COLOR":
                return np.full((h, w, 4), 7, np.uint8)
            if kind == "DEPTH":  # 0 (no return), 0.2 m, 3 m and 40 m: clipping is visible
                return np.resize(np.array([0.0, 0.2, 3.0, 40.0], np.float32), (h, w))
            return np.resize(np.array([42, 43, 0], np.uint32), (h, w))

    class Agent:
        def __init__(self, cfg):
            self.state = AgentState([0, 0, 0], Quat(0, 0, 0, 1))
            self.agent_config, self.scene_node = cfg, object()
            self._sensors = {}

        def get_state(self):
            return self.state

        def set_state(self, state, infer_sensor_states=True):
            if infer_sensor_states:  # a placement (not a goal-sensor pose)
                self.origin = np.asarray(state.position, dtype=float)
            self.state = state

    class Simulator:
        def __init__(self, cfg):
            self.cfg = cfg
            self.agent = Agent(cfg.agents[0])
            self._sensors = {}
            for spec in cfg.agents[0].sensor_specifications:
                self.add_sensor(spec, 0)
            self.pathfinder = types.SimpleNamespace(
                find_path=self._find_path, is_navigable=lambda p: True
            )

            def obj(i, name):
                return types.SimpleNamespace(semantic_id=i, category=Spec(name=lambda: name))

            self.semantic_scene = types.SimpleNamespace(
                objects=[obj(42, "Armchair"), obj(43, "couch"), obj(0, "wall"), None]
            )

        def _find_path(self, path):
            ends = np.array(path.requested_ends, dtype=float)
            d = np.linalg.norm(ends - np.asarray(path.requested_start, dtype=float), axis=1)
            path.geodesic_distance = float(d.min())
            return True

        def get_agent(self, i):
            return self.agent

        def add_sensor(self, spec, agent_id=None):
            self._sensors[spec.uuid] = Sensor(spec)
            self.agent._sensors[spec.uuid] = self._sensors[spec.uuid]
            if spec not in self.agent.agent_config.sensor_specifications:
                self.agent.agent_config.sensor_specifications.append(spec)

        def get_sensor_observations(self):
            return {u: s.get_observation() for u, s in self._sensors.items()}

        def step(self, name):
            st = self.agent.state
            q = st.rotation
            yaw = 2 * math.atan2(q.y, q.w)
            amount = self.agent.agent_config.action_space[name].args[1].amount
            collided = False
            if name == "move_forward":
                new = st.position + amount * np.array([-math.sin(yaw), 0, -math.cos(yaw)])
                collided = bool(np.linalg.norm(new - self.agent.origin) > WALL_M)
                st.position = st.position if collided else new
            else:
                yaw += math.radians(amount) * (1 if name == "turn_left" else -1)
                st.rotation = Quat(0, math.sin(yaw / 2), 0, math.cos(yaw / 2))
            obs = self.get_sensor_observations()
            obs["collided"] = collided
            return obs

        def close(self):
            pass

    def delete_subtree_sensor(node, uuid):
        assert node is not None

    def configuration(sim_cfg, agents):
        return types.SimpleNamespace(sim_cfg=sim_cfg, agents=agents)

    def agent_configuration(**kw):
        kw["sensor_specifications"] = list(kw["sensor_specifications"])
        return Spec(**kw)

    hs.SimulatorConfiguration = Spec
    hs.CameraSensorSpec = Spec
    hs.SensorSubType = types.SimpleNamespace(PINHOLE="PINHOLE")
    hs.SensorType = types.SimpleNamespace(COLOR="COLOR", DEPTH="DEPTH", SEMANTIC="SEMANTIC")
    hs.Configuration = configuration
    hs.Simulator = Simulator
    hs.MultiGoalShortestPath = Spec
    hs.bindings = types.SimpleNamespace(
        SensorFactory=types.SimpleNamespace(delete_subtree_sensor=delete_subtree_sensor)
    )
    agent_mod.AgentConfiguration = agent_configuration
    agent_mod.ActionSpec = Spec
    agent_mod.ActuationSpec = Spec
    agent_mod.AgentState = AgentState
    agent_mod.SixDOFPose = Spec
    common_mod.quat_from_coeffs = quat_from_coeffs
    hs.agent, hs.utils, utils_mod.common = agent_mod, utils_mod, common_mod
    return {
        "habitat_sim": hs,
        "habitat_sim.agent": agent_mod,
        "habitat_sim.utils": utils_mod,
        "habitat_sim.utils.common": common_mod,
    }


@pytest.fixture
def stand_in(tmp_path, monkeypatch):
    """``(make_world(config), dataset)`` on the stand-in module (glue only, see above)."""
    for name, mod in _fake_habitat_sim().items():
        monkeypatch.setitem(sys.modules, name, mod)
    write_split(tmp_path, split_content())
    ds = load_split(tmp_path, "val")

    def make(config=None):
        return HabitatWorld(ds, scenes_dir=tmp_path / "scene_datasets", config=config)

    return make, ds, tmp_path


def test_stand_in_scene_paths_pose_budget(stand_in):
    make, ds, tmp_path = stand_in
    world = make(WorldConfig(max_steps=3))
    ep = ds.episodes[0]
    obs = world.reset(ep)
    sim = world._sim
    assert sim.cfg.sim_cfg.scene_id == str(tmp_path / "scene_datasets" / ep.scene_id)
    assert sim.cfg.sim_cfg.scene_dataset_config_file.endswith(
        "scene_datasets/hm3d_v0.2/hm3d_annotated_basis.scene_dataset_config.json"
    )
    assert obs.rgb.shape == (120, 160, 3) and obs.instance_ids.dtype == np.int32
    assert obs.pose == pytest.approx([0.0, 0.0, 0.0], abs=1e-6)
    assert obs.info == {"episode_id": ep.episode_id, "scene_id": ep.scene_id}
    obs = world.step(Action.MOVE_FORWARD)
    assert obs.pose == pytest.approx([0.25, 0.0, 0.0], abs=1e-6)
    obs = world.step(Action.TURN_LEFT)
    assert obs.pose == pytest.approx([0.25, 0.0, math.radians(30)], abs=1e-6)
    vp = np.array([v.agent_state.position for v in ds.goal_of(ep).view_points])
    want = float(np.min(np.linalg.norm(vp - world.agent_position(), axis=1)))
    assert world.geodesic_distance_to_goal() == pytest.approx(want, rel=1e-6)
    world.step(Action.STOP)
    assert world.episode_over
    with pytest.raises(RuntimeError, match="episode is over"):
        world.step(Action.MOVE_FORWARD)
    world.close()


def test_stand_in_category_table_every_step(stand_in):
    make, ds, _ = stand_in
    world = make()
    obs = world.reset(ds.episodes[0])
    # HM3D names mapped to the goal categories; id 0 (unannotated) left out
    assert obs.categories == {42: "chair", 43: "sofa"}
    assert set(np.unique(obs.instance_ids)) - {0} <= set(obs.categories)
    for a in (Action.TURN_LEFT, Action.MOVE_FORWARD, Action.STOP):
        obs = world.step(a)
        assert obs.categories == {42: "chair", 43: "sofa"}


def test_stand_in_goal_sensor_is_temporary(stand_in):
    make, ds, _ = stand_in
    world = make()
    for ep in ds.episodes[:2] + ds.episodes[:1]:
        obs = world.reset(ep)
        g = ds.goal_of(ep).image_goals[ep.goal_image_id]
        assert obs.goal.rgb.shape == (*g.image_dimensions, 3) and obs.goal.hfov_deg == g.hfov
        assert set(np.unique(obs.goal.instance_ids)) == {0, 42, 43}
        sim = world._sim
        # only the agent's own three sensors remain, in the simulator and the agent config
        assert set(sim._sensors) == set(sim.agent._sensors) == {"rgb", "depth", "semantic"}
        assert [s.uuid for s in sim.agent.agent_config.sensor_specifications] == [
            "rgb", "depth", "semantic"
        ]  # fmt: skip
        assert sim.agent.state.sensor_states == {}  # agent restored, sensors re-inferred


def test_stand_in_profile_sliding_and_depth(stand_in):
    make, ds, _ = stand_in
    for name in ("habitat", "unigoal"):
        prof = WorldConfig.profile(name)
        world = make(prof)
        obs = world.reset(ds.episodes[0])
        sim_cfg = world._sim.cfg.sim_cfg
        assert sim_cfg.allow_sliding is prof.allow_sliding is (name == "unigoal")
        agent_cfg = world._sim.agent.agent_config
        assert agent_cfg.radius == prof.agent_radius_m
        assert agent_cfg.action_space["turn_left"].args[1].amount == prof.turn_angle_deg
        rgb_spec = next(s for s in agent_cfg.sensor_specifications if s.uuid == "rgb")
        assert rgb_spec.resolution == [prof.height_px, prof.width_px]
        assert obs.rgb.shape == (prof.height_px, prof.width_px, 3)
        # raw 0 / 0.2 / 3 / 40 m: no return stays 0, the rest clipped to the profile's range
        want = {0.0, max(0.2, prof.depth_min_m), 3.0, min(40.0, prof.depth_max_m)}
        np.testing.assert_allclose(np.unique(obs.depth), sorted(want), rtol=1e-6)
        np.testing.assert_allclose(np.unique(obs.goal.depth), sorted(want), rtol=1e-6)
    slide = make(WorldConfig(allow_sliding=True))
    slide.reset(ds.episodes[0])
    assert slide._sim.cfg.sim_cfg.allow_sliding is True


def test_stand_in_collision_flag_passes_through(stand_in):
    make, ds, _ = stand_in
    world = make()
    world.reset(ds.episodes[0])
    hits = [world.step(Action.MOVE_FORWARD).collided for _ in range(2)]
    assert hits == [False, True]  # the stand-in blocks moves beyond WALL_M
    assert world.step(Action.MOVE_FORWARD).pose == pytest.approx([0.25, 0.0, 0.0], abs=1e-6)


def test_default_profile_is_unigoal():
    from t2nav.worlds.config import HABITAT_IIN, UNIGOAL

    assert (
        WorldConfig.profile("unigoal") is UNIGOAL and WorldConfig.profile("habitat") is HABITAT_IIN
    )
    assert (HABITAT_IIN.width_px, HABITAT_IIN.height_px, HABITAT_IIN.agent_radius_m) == (
        640,
        480,
        0.18,
    )
    assert (HABITAT_IIN.depth_min_m, HABITAT_IIN.depth_max_m, HABITAT_IIN.max_steps) == (
        0.5,
        5.0,
        1000,
    )
    assert (UNIGOAL.agent_radius_m, UNIGOAL.turn_angle_deg, UNIGOAL.depth_max_m) == (
        0.10,
        15.0,
        30.0,
    )
    assert WorldConfig.profile("embedded") == WorldConfig()
    with pytest.raises(ValueError, match="profile: name must be one of"):
        WorldConfig.profile("hm3d")


def test_doctor_reports_both_hm3d_routes():
    """In a subprocess: the doctor imports torch, which must not follow a GL context here."""
    import subprocess

    from t2nav import doctor

    proc = subprocess.run([sys.executable, "-m", "t2nav", "doctor", "--no-render"],
                          capture_output=True, text=True, timeout=300)  # fmt: skip
    report = proc.stdout
    for name in ("habitat-sim", "trimesh", "moderngl", "HM3D data"):
        assert name in report
    assert "HM3D path, route 1: habitat-sim (conda, navmesh)" in report
    assert "HM3D path, route 2: MeshWorld (pip, mesh-derived occupancy)" in report
    if not HAVE_HABITAT:
        assert "conda install habitat-sim=0.3.3 withbullet headless" in report
    if importlib.util.find_spec("trimesh") and importlib.util.find_spec("moderngl"):
        mesh = doctor.check_meshworld()  # renders in its own subprocess
        assert mesh.ok, mesh.version  # EGL renders RGB, metric depth and ids of a triangle


def test_profiles_leave_the_hashed_embedded_config_alone():
    """Profiles are values: WorldConfig's fields (hashed into shipped result lines) and its
    defaults are those the shipped results were computed with."""
    from dataclasses import astuple, fields

    names = [f.name for f in fields(WorldConfig)]
    assert names == [
        "width_px", "height_px", "hfov_deg", "camera_height_m", "forward_step_m",
        "turn_angle_deg", "agent_radius_m", "agent_height_m", "depth_min_m", "depth_max_m",
        "max_steps", "success_distance_m", "allow_sliding", "geodesic_cell_m",
    ]  # fmt: skip
    assert astuple(WorldConfig()) == (160, 120, 79.0, 0.88, 0.25, 30.0, 0.10, 0.88, 0.0, 10.0,
                                      500, 1.0, True, 0.05)  # fmt: skip
