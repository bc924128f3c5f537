"""The embedded backend: instance-image navigation in MiniWorld houses.

:class:`MiniHouseWorld` implements :class:`t2nav.core.contracts.World` on
:class:`~t2nav.worlds.scene.SceneSpec` houses and habitat-format
:class:`~t2nav.worlds.episodes.Episode` s. Rendering (RGB, metric depth, exact instance
ids from one frame) is in :mod:`t2nav.worlds.minihouse.render`; it runs headless on Mesa
EGL (pyglet's headless mode is switched on before MiniWorld is imported; no X server).

Conventions and choices
-----------------------
- Frame: habitat's. Positions [x, y, z] m, y up, floor at y = 0; the agent's heading ``yaw``
  is a rotation about +y and it looks along ``(-sin yaw, 0, -cos yaw)``, so ``yaw = 0`` looks
  along -z and ``turn_left`` adds ``turn_angle_deg``. Quaternions [x, y, z, w] convert with
  :func:`t2nav.core.frames.yaw_to_quaternion` / ``quaternion_to_yaw``. MiniWorld's own
  ``Agent.dir`` (looking along ``(cos dir, 0, -sin dir)``) would be ``dir = yaw + pi / 2``
  (:func:`miniworld_dir`); we place the camera ourselves, so it is never used.
- Camera: at the agent position plus ``camera_height_m`` (0.88 m), no pitch; vertical FOV
  ``WorldConfig.vfov_deg`` from the 79 deg HFOV and the aspect ratio, so
  ``WorldConfig.intrinsics()`` is the pinhole matrix of every frame.
- Depth: metres along the optical axis (z-buffer linearised), clipped to
  ``[depth_min_m, depth_max_m]`` as habitat's depth sensor does; 0 where nothing was hit.
- Motion: deterministic, no noise. ``move_forward`` moves ``forward_step_m`` along the
  heading unless the agent disk (``agent_radius_m``) would touch a wall or a floor-standing
  object footprint; blocked moves advance to the contact and slide
  (:mod:`t2nav.worlds.motion`). ``collided`` is True whenever the full move was not
  made. Turns never collide.
- Episode end: STOP, or ``max_steps`` actions. Stepping after the end raises RuntimeError.
- Bad episodes: ``reset`` raises ValueError naming the episode file (when it lies under
  ``episodes_root``) and the episode if the start is not navigable or has no path to a
  view point (instead of an infinite start distance at scoring time).
- Goals: an episode's :class:`~t2nav.worlds.episodes.InstanceImageGoal` comes from the
  ``dataset`` (a :class:`~t2nav.worlds.episodes.Dataset` or a goals mapping) given to the
  constructor or to :meth:`reset`; failing that, from the shipped split whose content file
  holds the scene (``{episodes_root}/*/content/<scene>.json.gz``,
  :func:`t2nav.worlds.episodes.find_goal`). The goal image is
  rendered from ``image_goals[goal_image_id]`` (camera position, rotation with its yaw and
  pitch, hfov, size).
- Geodesic distance: :class:`t2nav.worlds.geodesic.GeodesicMap` on
  ``SceneSpec.free_space(geodesic_cell_m, agent_radius_m)``, to the goal's view points; one
  field per goal, cached.
- Scenes are loaded from ``{scenes_dir}/<scene basename>.json`` (default
  ``DATA_DIR / "scenes"``) or registered in memory with :meth:`add_scene`; the renderers of
  the last ``max_cached_scenes`` scenes are kept (:mod:`t2nav.worlds.minihouse.scenes`).
- Categories: ``WorldObservation.categories`` is the scene's id -> category table.
- Ids: with ``render_ids=False`` the id pass is skipped (``instance_ids`` None in
  observations and the goal image); RGB and depth are the same as with it (tested).
- Scorer ids: ``score_ids=True`` renders the id pass of every agent frame for the evaluation
  only. The frame's id image is kept for :meth:`scorer_ids` (read by
  :class:`t2nav.evaluation.runs.visibility.GoalVisibility`) and never put in an
  :class:`~t2nav.core.contracts.WorldObservation` unless ``render_ids`` is True too.

Introduced in notebook 05.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from t2nav.core.contracts import WorldGoal, WorldObservation
from t2nav.core.frames import quaternion_to_pitch, quaternion_to_yaw, vertical_fov_deg, wrap_angle
from t2nav.worlds.config import MAX_CACHED_SCENES, WorldConfig
from t2nav.worlds.episodes import episode_origin, episodes_root, find_goal, scene_basename
from t2nav.worlds.minihouse.render import SceneRenderer
from t2nav.worlds.minihouse.scenes import SceneCache, SceneState
from t2nav.worlds.motion import disk_free, move_forward
from t2nav.worlds.planar import PlanarAgent
from t2nav.worlds.scene import SceneSpec

__all__ = ["MiniHouseWorld", "miniworld_dir"]


def miniworld_dir(yaw_rad: float) -> float:
    """MiniWorld's ``Agent.dir`` (rad) for a habitat heading ``yaw_rad``: ``yaw + pi / 2``.

    Introduced in notebook 05.
    """
    return float(wrap_angle(float(yaw_rad) + 0.5 * math.pi, include_pi=True))


class MiniHouseWorld(PlanarAgent):
    """A :class:`~t2nav.core.contracts.World` in embedded MiniWorld houses.

    Parameters
    ----------
    config : WorldConfig (sensor, motion, step budget).
    scenes_dir : folder of ``<scene>.json`` specs; default ``DATA_DIR / "scenes"``.
    dataset : optional :class:`~t2nav.worlds.episodes.Dataset` (or mapping goal key ->
        InstanceImageGoal) supplying the episodes' goals.
    episodes_root : folder of split folders searched for goals when ``dataset`` lacks one;
        default the shipped ``DATA_DIR / "episodes/instance_imagenav"``.
    max_cached_scenes : renderers kept alive.
    render_ids : render the instance-id pass. With False the id pass is never drawn:
        ``WorldObservation.instance_ids`` and ``WorldGoal.instance_ids`` are None (learned
        perception does not need it: the agent never receives the truth of a frame);
        ``WorldObservation.categories`` stays filled.
    score_ids : render each agent frame's id pass for the scorer only (:meth:`scorer_ids`),
        whatever ``render_ids`` says; observations are unchanged by it.

    Introduced in notebook 05.
    """

    def __init__(
        self,
        config: WorldConfig | None = None,
        scenes_dir: str | Path | None = None,
        dataset: Any = None,
        episodes_root: str | Path | None = None,
        max_cached_scenes: int = MAX_CACHED_SCENES,
        render_ids: bool = True,
        score_ids: bool = False,
    ) -> None:
        self.config = config if config is not None else WorldConfig()
        self.render_ids = bool(render_ids)
        self.score_ids = bool(score_ids)
        self._scorer_ids: np.ndarray | None = None
        self.episodes_root = episodes_root
        self._goals: dict = {}
        if dataset is not None:
            self.add_goals(dataset)
        self._scenes = SceneCache(scenes_dir, max_cached_scenes)
        self._state: SceneState | None = None
        self.episode = None
        self.goal = None
        self._goal_image: WorldGoal | None = None
        self._categories: dict[int, str] = {}

    # --- scenes and goals ------------------------------------------------------------------
    def add_scene(self, spec: SceneSpec) -> None:
        """Register an in-memory scene (used instead of ``scenes_dir`` for its id)."""
        self._scenes.add(spec)

    def load_scene(self, scene_id: str) -> SceneSpec:
        """The spec of ``scene_id`` (registered, else read from ``scenes_dir``)."""
        return self._scenes.spec(scene_id)

    def add_goals(self, goals: Any) -> None:
        """Register goals: a :class:`~t2nav.worlds.episodes.Dataset` or a mapping goal key ->
        :class:`~t2nav.worlds.episodes.InstanceImageGoal` (replacing goals of the same key)."""
        self._goals.update(getattr(goals, "goals", goals))

    @property
    def scene(self) -> SceneSpec:
        """Spec of the current episode's scene."""
        if self._state is None:
            raise RuntimeError("no scene loaded: call reset(episode) first")
        return self._state.spec

    @property
    def renderer(self) -> SceneRenderer:
        """The renderer of the current episode's scene (for benchmarks)."""
        if self._state is None:
            raise RuntimeError("no scene loaded: call reset(episode) first")
        return self._state.renderer

    def categories(self) -> dict[int, str]:
        """The current scene's id -> category table (``WorldObservation.categories``)."""
        return {int(o["id"]): str(o["category"]) for o in self.scene.objects}

    def _find_goal(self, episode) -> Any:
        key = episode.goal_key
        if key not in self._goals:
            goal = find_goal(episode, self.episodes_root)
            if goal is None:
                raise ValueError(
                    f"episode {episode.episode_id!r}: goal {key!r} not in the dataset given to "
                    f"MiniHouseWorld nor in {episodes_root(self.episodes_root)}/*/content/"
                    f"{scene_basename(episode.scene_id)}.json.gz"
                )
            self._goals[key] = goal
        return self._goals[key]

    # --- World interface -------------------------------------------------------------------
    def reset(self, episode, dataset: Any = None) -> WorldObservation:
        """Start ``episode``; ``dataset`` (Dataset or goals mapping) may supply its goal."""
        if dataset is not None:
            self.add_goals(dataset)
        st = self._scenes.state(episode.scene_id, in_use=self._state)
        goal = self._find_goal(episode)
        if not 0 <= int(episode.goal_image_id) < len(goal.image_goals):
            raise ValueError(
                f"episode {episode.episode_id!r}: field 'goal_image_id' = "
                f"{episode.goal_image_id} not an index into {len(goal.image_goals)} image_goals"
            )
        self._state, self.episode, self.goal = st, episode, goal
        self._categories = self.categories()
        self.place(episode.start_position, episode.start_yaw)
        self._check_start(episode)
        ig = goal.image_goals[int(episode.goal_image_id)]
        rgb, depth, ids = self.render_image_goal(ig, ids=self.render_ids)
        self._goal_image = WorldGoal(rgb=rgb, depth=depth, instance_ids=ids, hfov_deg=ig.hfov)
        return self._observe()

    def render_image_goal(self, ig, scene_id: str | None = None, ids: bool = False):
        """The goal image of ``ig`` (an ``ImageGoal``): its camera's position, yaw, pitch, HFOV
        and size, as :meth:`reset` shows it to the agent.

        Returns
        -------
        (rgb (h, w, 3) uint8, depth (h, w) float32 m, ids (h, w) int32 or None)

        Introduced in notebook 05.
        """
        h, w = (int(v) for v in ig.image_dimensions)
        return self.render_view(
            ig.position,
            quaternion_to_yaw(ig.rotation),
            hfov_deg=ig.hfov,
            size=(h, w),
            scene_id=scene_id,
            ids=ids,
            pitch_rad=quaternion_to_pitch(ig.rotation),
        )

    def _check_start(self, episode) -> None:
        """ValueError naming the episode file and episode if the start is off the free map."""
        start, r = list(episode.start_position), self.config.agent_radius_m
        why = None
        if not self.scene.navigable(start, r):
            why = f"field 'start_position' {start} is not navigable (agent radius {r} m)"
        elif not np.isfinite(self.geodesic_distance_to_goal()):
            why = f"field 'start_position' {start} has no path to any view point of its goal"
        if why is not None:
            self._over = True
            where = episode_origin(episode, self.episodes_root)
            raise ValueError(f"{where}: {why} in scene {episode.scene_id!r}")

    def step(self, action: int) -> WorldObservation:
        """Apply one :class:`~t2nav.core.contracts.Action` and observe."""
        if self._state is None:
            raise RuntimeError("episode is over (or not started): call reset(episode)")
        cfg = self.config
        is_free = disk_free(self._state.spec, cfg.agent_radius_m)
        self.apply(action, lambda p, d: move_forward(is_free, p, d, cfg.allow_sliding))
        return self._observe()

    def geodesic_distance_to_goal(self, position: np.ndarray | None = None) -> float:
        """Geodesic distance (m) to the nearest view point of the goal; ``inf`` if none."""
        if self._state is None or self.goal is None:
            raise RuntimeError("no episode: call reset(episode) first")
        st = self._state
        gm = st.geodesic_map(self.config.geodesic_cell_m, self.config.agent_radius_m)
        key = self.episode.goal_key
        if key not in st.fields:
            vps = np.array([v.agent_state.position for v in self.goal.view_points], dtype=float)
            st.fields[key] = gm.field_to(vps[:, [0, 2]])
        pos = self.agent_position() if position is None else np.asarray(position, dtype=float)
        xz = pos[[0, 2]] if pos.shape[-1] == 3 else pos
        return float(gm.distance(st.fields[key], xz))

    def close(self) -> None:
        """Release the renderers."""
        self._scenes.close()
        self._state = None

    # --- rendering -------------------------------------------------------------------------
    def render_view(
        self,
        position_xyz,
        yaw_rad: float,
        hfov_deg: float | None = None,
        size: tuple[int, int] | None = None,
        scene_id: str | None = None,
        ids: bool = True,
        pitch_rad: float = 0.0,
    ):
        """Render from a *camera* pose (for goal images and view checks).

        Parameters
        ----------
        position_xyz : (3,) camera position in m (an agent at ``p`` has its camera at
            ``p + [0, camera_height_m, 0]``, see :meth:`render_agent_view`).
        yaw_rad : heading about +y (0 looks along -z).
        hfov_deg : horizontal FOV; default ``config.hfov_deg``.
        size : (H, W) px; default the config's.
        scene_id : scene to render; default the current episode's.
        ids : render the instance-id pass (else ids is None).
        pitch_rad : camera tilt, up positive (goal images; the agent's camera is level).

        Returns
        -------
        rgb (H, W, 3) uint8, depth (H, W) float32 m along the optical axis, ids (H, W) int32
        or None.
        """
        st = self._scenes.state(scene_id, self._state) if scene_id is not None else self._state
        if st is None:
            raise RuntimeError("render_view: no scene (pass scene_id or reset an episode)")
        cfg = self.config
        h, w = (cfg.height_px, cfg.width_px) if size is None else (int(size[0]), int(size[1]))
        hfov = cfg.hfov_deg if hfov_deg is None else float(hfov_deg)
        vfov = vertical_fov_deg(hfov, h, w)
        rgb, depth, ids = st.renderer.render(
            position_xyz, float(yaw_rad), vfov, w, h, ids=ids, pitch_rad=float(pitch_rad)
        )
        valid = depth > 0
        depth = np.where(valid, np.clip(depth, cfg.depth_min_m, cfg.depth_max_m), 0.0)
        return rgb, depth.astype(np.float32), ids

    def render_object_mask(
        self,
        obj_id: int,
        position_xyz,
        yaw_rad: float,
        hfov_deg: float,
        size,
        pitch_rad=0.0,
        scene_id: str | None = None,
    ) -> np.ndarray:
        """(H, W) bool: object ``obj_id`` drawn alone from a camera pose (its full projection).

        Same camera arguments as :meth:`render_view`; used for goal images' object coverage.
        """
        st = self._scenes.state(scene_id, self._state) if scene_id is not None else self._state
        if st is None:
            raise RuntimeError("render_object_mask: no scene (pass scene_id or reset an episode)")
        h, w = int(size[0]), int(size[1])
        vfov = vertical_fov_deg(float(hfov_deg), h, w)
        return st.renderer.render_object(
            obj_id, position_xyz, float(yaw_rad), vfov, w, h, pitch_rad
        )

    def render_agent_view(
        self, position_xyz, yaw_rad: float, scene_id: str | None = None, ids: bool = True
    ):
        """Render what an agent standing at ``position_xyz`` (floor) with ``yaw_rad`` sees."""
        p = np.asarray(position_xyz, dtype=float) + np.array([0.0, self.config.camera_height_m, 0])
        return self.render_view(p, yaw_rad, scene_id=scene_id, ids=ids)

    def scorer_ids(self) -> np.ndarray:
        """The last agent frame's id image (H, W) int32, for the scorer only.

        Raises
        ------
        RuntimeError
            Without ``score_ids`` or before the first observation.
        """
        if not self.score_ids or self._scorer_ids is None:
            raise RuntimeError(
                "MiniHouseWorld.scorer_ids: construct the world with score_ids=True and reset "
                "an episode first"
            )
        return self._scorer_ids

    def _observe(self) -> WorldObservation:
        rgb, depth, ids = self.render_agent_view(
            self.agent_position(), self._yaw, ids=self.render_ids or self.score_ids
        )
        self._scorer_ids = ids if self.score_ids else None
        return WorldObservation(
            rgb=rgb,
            depth=depth,
            instance_ids=ids if self.render_ids else None,
            pose=self.pose(),
            goal=self._goal_image,
            collided=bool(self._collided),
            step=self._steps,
            categories=dict(self._categories),
            info={"episode_id": self.episode.episode_id, "scene_id": self.episode.scene_id},
        )
