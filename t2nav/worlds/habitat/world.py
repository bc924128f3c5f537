"""habitat-sim backend: HM3D scenes with habitat-lab InstanceImageNav v3 episodes.

:class:`HabitatWorld` implements :class:`t2nav.core.contracts.World` on habitat-sim's public API
(``habitat_sim.Simulator``, ``CameraSensorSpec``, ``AgentConfiguration``, ``ActionSpec``,
``PathFinder`` and ``MultiGoalShortestPath``). It reads episodes with the same loader as the
embedded split (:func:`t2nav.worlds.episodes.load_split`), so the agent, runner and metrics
do not change between backends. habitat-sim is imported lazily, in the constructor, so this
module imports everywhere.

habitat-sim does not install on the kit's machines (no Linux wheel on PyPI, see
``environment.yml``); where conda works::

    conda env create -f environment.yml   # Python 3.9, habitat-sim 0.3.3 headless

Choices
-------
- Profile: the config is an embodiment profile (:mod:`t2nav.worlds.config`); default
  :data:`~t2nav.worlds.config.UNIGOAL`, the paper's baseline, which ``t2nav reproduce
  --dataset hm3d`` uses (T^2-Nav's Table I runs on UniGoal's embodiment);
  :data:`~t2nav.worlds.config.HABITAT_IIN` is habitat-lab's benchmark. Sliding
  (``allow_sliding``) and the depth range follow the profile.
- Sensors: RGB, depth (metres, unnormalised, clipped to ``[depth_min_m, depth_max_m]``, 0 =
  no return) and semantic cameras at ``camera_height_m`` with the profile's HFOV and size.
- Instance ids: HM3D's semantic sensor returns per-pixel ``semantic_id`` values, the same
  numbering as InstanceImageNav's ``goal_object_id``; they are passed through as int32 with
  0 = nothing (HM3D's 0 is unannotated). ``WorldObservation.categories`` is the scene's id ->
  category table (:func:`~t2nav.worlds.habitat.categories.semantic_categories`, HM3D names
  mapped to the goal categories), every step.
- Goal images are rendered from each image goal's own camera (position, rotation, hfov,
  image_dimensions) by temporary sensors that are removed right after
  (:func:`~t2nav.worlds.habitat.sensors.render_with_temporary_sensors`), as habitat-lab's
  ``InstanceImageGoalSensor`` does.
- Geodesic distance: ``MultiGoalShortestPath`` from the agent to all view points of the goal
  (habitat-lab's ``DistanceToGoal`` with ``distance_to: VIEW_POINTS``).
- No GPU (no ``/dev/nvidiactl``): ``gpu_device_id = -1`` and ``HSIM_DISABLE_CUDA_DEVICE=1``,
  so habitat-sim renders through Mesa EGL on the CPU instead of failing on the CUDA device.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from t2nav.core.contracts import Action, WorldGoal, WorldObservation
from t2nav.core.frames import quaternion_to_yaw, world_to_episode
from t2nav.worlds.config import UNIGOAL, WorldConfig
from t2nav.worlds.habitat.categories import semantic_categories
from t2nav.worlds.habitat.install import has_gpu, import_habitat_sim
from t2nav.worlds.habitat.sensors import GOAL_SENSOR_UUIDS, render_with_temporary_sensors

__all__ = ["HabitatWorld"]


class HabitatWorld:
    """An instance-image-navigation world on habitat-sim.

    Parameters
    ----------
    dataset : :class:`t2nav.worlds.episodes.Dataset` of the episodes to run (its goals).
    scenes_dir : folder the episodes' ``scene_id`` paths are relative to
        (habitat-lab's ``data/scene_datasets``).
    scene_dataset_config : scene dataset config (``hm3d_annotated_basis.scene_dataset_config
        .json``); default: each episode's ``scene_dataset_config`` relative to ``scenes_dir``.
    config : sensors, motion and step budget; default :data:`~t2nav.worlds.config.UNIGOAL`.

    Introduced in notebook 05 (shown, not run, without habitat-sim).
    """

    def __init__(
        self,
        dataset,
        scenes_dir: str | Path = "data/scene_datasets",
        scene_dataset_config: str | Path | None = None,
        config: WorldConfig | None = None,
    ) -> None:
        self._hs = import_habitat_sim()
        self.dataset = dataset
        self.scenes_dir = Path(scenes_dir)
        self.scene_dataset_config = scene_dataset_config
        self.config = config if config is not None else UNIGOAL
        self._sim = None
        self._scene = None
        self._episode = None
        self._goal = None
        self._goal_image = None
        self._steps = 0
        self._stopped = False
        self._categories: dict[int, str] = {}

    # --- simulator ---------------------------------------------------------------------
    def _scene_path(self, scene_id: str) -> str:
        p = Path(scene_id)
        return str(p if p.is_absolute() else self.scenes_dir / p)

    def _dataset_config(self, episode) -> str:
        cfg = self.scene_dataset_config or episode.extra.get("scene_dataset_config") or "default"
        if cfg == "default" or Path(cfg).is_absolute() or Path(cfg).exists():
            return str(cfg)
        # habitat-lab writes './data/scene_datasets/...'; resolve against scenes_dir
        name = str(cfg).split("scene_datasets/", 1)[-1]
        return str(self.scenes_dir / name)

    def _camera(self, uuid: str, kind, hw: tuple[int, int], hfov: float):
        hs = self._hs
        spec = hs.CameraSensorSpec()
        spec.uuid = uuid
        spec.sensor_type = kind
        spec.sensor_subtype = hs.SensorSubType.PINHOLE
        spec.resolution = [int(hw[0]), int(hw[1])]
        spec.hfov = float(hfov)
        spec.position = [0.0, self.config.camera_height_m, 0.0]
        return spec

    def _make_sim(self, episode) -> None:
        hs, c = self._hs, self.config
        if self._sim is not None:
            self._sim.close()
        sim_cfg = hs.SimulatorConfiguration()
        sim_cfg.scene_id = self._scene_path(episode.scene_id)
        sim_cfg.scene_dataset_config_file = self._dataset_config(episode)
        sim_cfg.gpu_device_id = 0 if has_gpu() else -1
        sim_cfg.enable_physics = False
        sim_cfg.allow_sliding = bool(c.allow_sliding)  # unigoal: on, habitat: off
        hw = (c.height_px, c.width_px)
        st = hs.SensorType
        agent_cfg = hs.agent.AgentConfiguration(
            height=c.agent_height_m,
            radius=c.agent_radius_m,
            sensor_specifications=[
                self._camera("rgb", st.COLOR, hw, c.hfov_deg),
                self._camera("depth", st.DEPTH, hw, c.hfov_deg),
                self._camera("semantic", st.SEMANTIC, hw, c.hfov_deg),
            ],
            action_space={
                "move_forward": hs.agent.ActionSpec(
                    "move_forward", hs.agent.ActuationSpec(amount=c.forward_step_m)
                ),
                "turn_left": hs.agent.ActionSpec(
                    "turn_left", hs.agent.ActuationSpec(amount=c.turn_angle_deg)
                ),
                "turn_right": hs.agent.ActionSpec(
                    "turn_right", hs.agent.ActuationSpec(amount=c.turn_angle_deg)
                ),
            },
        )
        self._sim = hs.Simulator(hs.Configuration(sim_cfg, [agent_cfg]))
        self._scene = episode.scene_id
        self._categories = semantic_categories(self._sim)

    def _depth(self, depth) -> np.ndarray:
        d = np.asarray(depth, dtype=np.float32)
        c = self.config
        return np.where(d > 0, np.clip(d, c.depth_min_m, c.depth_max_m), 0.0).astype(np.float32)

    def render_image_goal(self, params) -> WorldGoal:
        """Render image goal ``params`` (an ``ImageGoal``) from its own camera, temporarily."""
        from habitat_sim.agent import SixDOFPose
        from habitat_sim.utils.common import quat_from_coeffs

        st = self._hs.SensorType
        hw, hfov = params.image_dimensions, params.hfov
        specs = [
            self._camera(u, k, hw, hfov)
            for u, k in zip(GOAL_SENSOR_UUIDS, (st.COLOR, st.DEPTH, st.SEMANTIC))
        ]
        pose = SixDOFPose(
            position=np.asarray(params.position, dtype=np.float32),
            rotation=quat_from_coeffs(np.asarray(params.rotation, dtype=np.float64)),
        )
        obs = render_with_temporary_sensors(self._hs, self._sim, specs, pose)
        rgb, depth, sem = (obs[u] for u in GOAL_SENSOR_UUIDS)
        return WorldGoal(
            rgb=np.ascontiguousarray(np.asarray(rgb)[..., :3], dtype=np.uint8),
            depth=self._depth(depth),
            instance_ids=np.asarray(sem).astype(np.int32),
            hfov_deg=float(params.hfov),
        )

    # --- World interface ---------------------------------------------------------------
    def _observe(self, obs: dict, collided: bool) -> WorldObservation:
        st = self._sim.get_agent(0).get_state()
        rot = st.rotation
        yaw = quaternion_to_yaw([rot.x, rot.y, rot.z, rot.w])
        ep = self._episode
        return WorldObservation(
            rgb=np.ascontiguousarray(obs["rgb"][..., :3], dtype=np.uint8),
            depth=self._depth(obs["depth"]),
            instance_ids=np.asarray(obs["semantic"]).astype(np.int32),
            pose=world_to_episode(ep.start_position, ep.start_yaw, st.position, yaw),
            goal=self._goal_image,
            collided=bool(collided),
            step=self._steps,
            categories=dict(self._categories),
            info={"episode_id": ep.episode_id, "scene_id": ep.scene_id},
        )

    def reset(self, episode) -> WorldObservation:
        """Load the episode's scene if needed, place the agent, render the goal image."""
        from habitat_sim.agent import AgentState
        from habitat_sim.utils.common import quat_from_coeffs

        if self._sim is None or episode.scene_id != self._scene:
            self._make_sim(episode)
        self._episode = episode
        self._goal = self.dataset.goal_of(episode)
        self._steps = 0
        self._stopped = False
        agent = self._sim.get_agent(0)
        agent.set_state(
            AgentState(
                np.asarray(episode.start_position, dtype=np.float32),
                quat_from_coeffs(np.asarray(episode.start_rotation, dtype=np.float64)),
            )
        )
        self._goal_image = self.render_image_goal(self._goal.image_goals[episode.goal_image_id])
        return self._observe(self._sim.get_sensor_observations(), False)

    def step(self, action: int) -> WorldObservation:
        """Apply one :class:`~t2nav.core.contracts.Action`."""
        if self._episode is None:
            raise RuntimeError("step: call reset(episode) first")
        if self.episode_over:
            raise RuntimeError("step: the episode is over (STOP called or step budget spent)")
        a = Action(int(action))
        self._steps += 1
        if a == Action.STOP:
            self._stopped = True
            return self._observe(self._sim.get_sensor_observations(), False)
        name = {Action.MOVE_FORWARD: "move_forward", Action.TURN_LEFT: "turn_left"}.get(
            a, "turn_right"
        )
        obs = self._sim.step(name)
        return self._observe(obs, bool(obs.get("collided", False)))

    @property
    def episode_over(self) -> bool:
        """True after STOP or when ``config.max_steps`` actions were taken."""
        return self._stopped or self._steps >= self.config.max_steps

    def agent_position(self) -> np.ndarray:
        """World position (3,) in metres."""
        return np.asarray(self._sim.get_agent(0).get_state().position, dtype=float)

    def geodesic_distance_to_goal(self, position: np.ndarray | None = None) -> float:
        """Navmesh geodesic distance (m) to the nearest view point of the goal; inf if none."""
        path = self._hs.MultiGoalShortestPath()
        start = self.agent_position() if position is None else np.asarray(position, float)
        path.requested_start = np.asarray(start, dtype=np.float32)
        path.requested_ends = [
            np.asarray(v.agent_state.position, dtype=np.float32) for v in self._goal.view_points
        ]
        found = self._sim.pathfinder.find_path(path)
        return float(path.geodesic_distance) if found else float("inf")

    def is_navigable(self, position) -> bool:
        """The navmesh's verdict on a world position (3,)."""
        return bool(self._sim.pathfinder.is_navigable(np.asarray(position, dtype=np.float32)))

    def close(self) -> None:
        """Release the simulator."""
        if self._sim is not None:
            self._sim.close()
            self._sim = None
