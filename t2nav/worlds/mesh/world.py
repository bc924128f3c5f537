"""MeshWorld: instance-image navigation on HM3D-style GLB meshes, without habitat-sim.

Inputs: a scene's textured ``<scene>.glb`` with its ``<scene>.semantic.glb`` and
``<scene>.semantic.txt`` (HM3D-Semantics, :mod:`t2nav.worlds.mesh.semantic`), and
InstanceImageNav v3 episodes (:mod:`t2nav.worlds.episodes`). ``t2nav worlds export`` writes
the embedded houses in this form (:mod:`t2nav.worlds.mesh.export`).

Renderer: moderngl 5.13 (standalone EGL context, Mesa llvmpipe), :mod:`.render`. Measured
here (2 shared cores, load 5-7 from other jobs), 160 x 120 RGB + depth + id pass of the
exported ci house ``minihouse_1000`` (5.5 k triangles, 10 textures), medians: moderngl
1.5-1.8 ms a frame alone, 10-12 ms in ``bench/mesh_bench.py`` next to MiniWorld (7.6 ms);
pyrender-maintained 1.0.1 + trimesh 5.2.5 (``PYOPENGL_PLATFORM=egl``, a FLAT colour pass and
a FLAT pass of the semantic mesh) 82-146 ms. moderngl is chosen: 10-50x faster than
pyrender, and pyrender-maintained declares ``pyglet>=2``, which breaks MiniWorld
(``pyglet<2``) in the same environment. A whole MeshWorld step (motion + three images)
took 0.4-0.8x MiniHouseWorld's in the same process.

Behaviour (the same contract as :class:`~t2nav.worlds.minihouse.MiniHouseWorld`)
-----------------------------------------------------------------------------------
- Frames: habitat's (y up, yaw about +y, yaw 0 looks along -z); ``pose`` is GPS + compass
  in the episode frame, (0, 0, 0) at reset. The camera is ``camera_height_m`` above the
  agent, no pitch; the goal image is rendered from the episode's ``image_goals`` camera
  (position, full rotation quaternion, hfov, image_dimensions).
- Depth: metres along the optical axis, clipped to ``[depth_min_m, depth_max_m]``, 0 where
  nothing was hit. Ids: the semantic mesh's instance ids, 0 = unannotated;
  ``WorldObservation.categories`` is the semantic.txt table, so it covers every id of every id
  image.
- Motion and navigability: :class:`~t2nav.worlds.mesh.navmap.NavMap` of the visual mesh at
  the start's floor height (one level per episode: no stairs), forward ``forward_step_m``
  unless blocked, sliding along walls with ``allow_sliding``, ``collided`` whenever the full
  move was not made; turns by ``turn_angle_deg`` never collide. STOP or ``max_steps`` ends
  (the agent state and actions are :class:`t2nav.worlds.planar.PlanarAgent`'s, shared with
  MiniHouseWorld). This occupancy derived from the mesh is not habitat's navmesh: on real HM3D
  scenes the two disagree near clutter, stairs and thin gaps, so MeshWorld's HM3D numbers are
  not habitat-sim's.
- Geodesic distance: :class:`t2nav.worlds.geodesic.GeodesicMap` on the NavMap's free cells
  at ``geodesic_cell_m``, to the nearest goal view point. SPL's shortest-path length d0 is the
  episode's own ``info.geodesic_distance`` (the dataset's, as habitat-lab's SPL uses the
  navmesh distance at reset); the metrics read it from the episode, never from this map, so
  MeshWorld and habitat score the same episode against the same d0.

Introduced in notebook 05.
"""

from __future__ import annotations

from collections import OrderedDict
from pathlib import Path
from typing import Any

import numpy as np

from t2nav.core.contracts import WorldGoal, WorldObservation
from t2nav.core.frames import quaternion_to_yaw
from t2nav.worlds.config import MAX_CACHED_SCENES, WorldConfig
from t2nav.worlds.episodes import load_split, scene_basename, split_path
from t2nav.worlds.geodesic import GeodesicMap
from t2nav.worlds.mesh.loader import load_semantic, load_visual, semantic_paths
from t2nav.worlds.mesh.navmap import NAV_CELL_M, STEP_HEIGHT_M, NavMap
from t2nav.worlds.mesh.render import MeshRenderer
from t2nav.worlds.planar import PlanarAgent

__all__ = ["MeshScene", "MeshWorld"]


class MeshScene:
    """One loaded scene: visual parts, semantic mesh, category table, renderer, NavMaps.

    ``levels`` maps a floor height (rounded to 0.1 m) to ``[NavMap, GeodesicMap | None,
    {goal key: distance field}]``. Introduced in notebook 05.
    """

    def __init__(self, glb: Path) -> None:
        sem_glb, sem_txt = semantic_paths(glb)
        for p in (sem_glb, sem_txt):
            if not p.is_file():
                raise ValueError(f"{glb}: scene GLB has no semantic annotation: {p} not found")
        self.glb, self.parts = glb, load_visual(glb)
        self.semantic = load_semantic(sem_glb, sem_txt)
        self.categories = {i: o.category for i, o in self.semantic.objects.items()}
        self.tris = np.concatenate([p.tris for p in self.parts])
        self.renderer = None
        self.levels: dict[float, Any] = {}

    def render(self, *args, **kw):
        """:meth:`MeshRenderer.render` (the renderer is made on first use)."""
        if self.renderer is None:
            self.renderer = MeshRenderer(self.parts, self.semantic)
        return self.renderer.render(*args, **kw)

    def close(self) -> None:
        """Release the renderer."""
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None


class MeshWorld(PlanarAgent):
    """A :class:`~t2nav.core.contracts.World` on GLB meshes (see the module docstring).

    Parameters
    ----------
    config : WorldConfig
    scenes_dir : folder the episodes' ``scene_id`` paths are relative to (habitat's
        ``data/scene_datasets/hm3d``, or the ``--out`` of ``t2nav worlds export``)
    dataset : :class:`~t2nav.worlds.episodes.Dataset` whose goals the episodes use
    episodes_file : str or callable ``episode -> path``, named in errors about an episode
    step_height_m, nav_cell_m : :class:`~t2nav.worlds.mesh.navmap.NavMap` settings (m)
    max_cached_scenes : scenes kept loaded

    Introduced in notebook 05.
    """

    def __init__(
        self,
        config: WorldConfig | None = None,
        scenes_dir: str | Path = ".",
        dataset: Any = None,
        episodes_file: Any = None,
        step_height_m: float = STEP_HEIGHT_M,
        nav_cell_m: float = NAV_CELL_M,
        max_cached_scenes: int = MAX_CACHED_SCENES,
    ) -> None:
        self.config = config if config is not None else WorldConfig()
        self.scenes_dir = Path(scenes_dir)
        self._goals = dict(getattr(dataset, "goals", dataset or {}))
        self.episodes_file = episodes_file
        self.step_height_m, self.nav_cell_m = float(step_height_m), float(nav_cell_m)
        self.max_cached_scenes = int(max_cached_scenes)
        self._scenes: OrderedDict[str, MeshScene] = OrderedDict()
        self._scene: MeshScene | None = None
        self.episode = self.goal = self._goal_image = None

    @classmethod
    def from_split(
        cls,
        root: str | Path,
        split: str,
        scenes_dir: str | Path | None = None,
        config: WorldConfig | None = None,
        **kw,
    ) -> tuple[MeshWorld, Any]:
        """``(world, dataset)`` for the split ``{root}/{split}``; every start and view point
        is checked for navigability in its mesh (errors name the episode file and id).
        ``scenes_dir`` defaults to ``root``'s parent (the export layout)."""
        folder = split_path(split, root)
        world = cls(config, Path(root).parent if scenes_dir is None else scenes_dir, **kw)
        world.episodes_file = lambda e: folder / "content" / f"{scene_basename(e.scene_id)}.json.gz"
        ds = load_split(root, split, navigable=world.navigable)
        world._goals.update(ds.goals)
        return world, ds

    # --- scenes ----------------------------------------------------------------------------
    def scene_path(self, scene_id: str) -> Path:
        """The textured GLB of ``scene_id`` (a ``.basis.glb`` id maps to its ``.glb``)."""
        p = Path(scene_id)
        p = p if p.is_absolute() else self.scenes_dir / p
        if p.name.endswith(".basis.glb"):
            p = p.with_name(p.name[: -len(".basis.glb")] + ".glb")
        if p.is_file():
            return p
        hits = sorted(self.scenes_dir.glob(f"**/{scene_basename(scene_id)}.glb"))
        if hits:
            return hits[0]
        raise ValueError(f"scene_id {scene_id!r}: no scene GLB at {p} nor under {self.scenes_dir}")

    def _load(self, scene_id: str) -> MeshScene:
        glb = self.scene_path(scene_id)
        key = str(glb)
        if key not in self._scenes:
            self._scenes[key] = MeshScene(glb)
            while len(self._scenes) > max(1, self.max_cached_scenes):
                old = next(iter(self._scenes))
                if self._scenes[old] is self._scene:
                    self._scenes.move_to_end(old)
                    continue
                self._scenes.pop(old).close()
        self._scenes.move_to_end(key)
        return self._scenes[key]

    def _level(self, sc: MeshScene, y: float):
        key = round(float(y), 1)
        if key not in sc.levels:
            cfg = self.config
            try:
                nav = NavMap(
                    sc.tris,
                    y,
                    cfg.agent_radius_m,
                    cfg.agent_height_m,
                    self.step_height_m,
                    self.nav_cell_m,
                )
            except ValueError as exc:
                raise ValueError(f"{sc.glb}: {exc}") from None
            sc.levels[key] = [nav, None, {}]
        return sc.levels[key]

    def navigable(self, scene_id: str, xyz) -> bool:
        """True if the agent can stand at ``xyz`` (3,) m in the scene's mesh (``load_split``'s
        ``navigable`` callable)."""
        p = np.asarray(xyz, dtype=float)
        nav = self._level(self._load(scene_id), p[1])[0]
        return bool(nav.navigable(p[[0, 2]]))

    def categories(self) -> dict[int, str]:
        """The current scene's id -> category table (semantic.txt; the frames' categories)."""
        if self._scene is None:
            raise RuntimeError("no scene loaded: call reset(episode) first")
        return dict(self._scene.categories)

    # --- World interface -------------------------------------------------------------------
    def reset(self, episode, dataset: Any = None) -> WorldObservation:
        """Start ``episode`` (its goal from ``dataset`` or the constructor's)."""
        if dataset is not None:
            self._goals.update(getattr(dataset, "goals", dataset))
        src = self.episodes_file(episode) if callable(self.episodes_file) else self.episodes_file
        where = f"{src}: " if src else ""
        where += f"episode {episode.episode_id!r}"
        if episode.goal_key not in self._goals:
            raise ValueError(f"{where}: goal {episode.goal_key!r} not in the world's dataset")
        sc = self._load(episode.scene_id)
        p = np.asarray(episode.start_position, dtype=float)
        if not self._level(sc, p[1])[0].navigable(p[[0, 2]]):
            raise ValueError(
                f"{where}: field 'start_position' {p.tolist()} is not navigable in "
                f"the mesh {sc.glb}"
            )
        self._scene, self.episode, self.goal = sc, episode, self._goals[episode.goal_key]
        self.place(p, quaternion_to_yaw(episode.start_rotation))
        if not np.isfinite(self.geodesic_distance_to_goal()):
            self._over = True
            raise ValueError(
                f"{where}: field 'start_position' {p.tolist()} has no path to any "
                f"view point of its goal in the mesh {sc.glb}"
            )
        ig = self.goal.image_goals[int(episode.goal_image_id)]
        rgb, depth, ids = self.render_view(ig.position, ig.rotation, ig.hfov, ig.image_dimensions)
        self._goal_image = WorldGoal(rgb=rgb, depth=depth, instance_ids=ids, hfov_deg=ig.hfov)
        return self._observe()

    def step(self, action: int) -> WorldObservation:
        """Apply one :class:`~t2nav.core.contracts.Action` and observe."""
        if self._scene is None:
            raise RuntimeError("episode is over (or not started): call reset(episode)")
        nav = self._level(self._scene, self._floor_y)[0]
        self.apply(action, lambda p, d: nav.move(p, d, self.config.allow_sliding))
        return self._observe()

    def geodesic_distance_to_goal(self, position: np.ndarray | None = None) -> float:
        """Geodesic distance (m) on the mesh's free map to the nearest goal view point."""
        if self._scene is None:
            raise RuntimeError("no episode: call reset(episode) first")
        level = self._level(self._scene, self._floor_y)
        if level[1] is None:
            level[1] = GeodesicMap(*level[0].free_grid(self.config.geodesic_cell_m))
        key = self.episode.goal_key
        if key not in level[2]:
            vps = np.array([v.agent_state.position for v in self.goal.view_points], dtype=float)
            level[2][key] = level[1].field_to(vps[:, [0, 2]])
        pos = self.agent_position() if position is None else np.asarray(position, dtype=float)
        xz = pos[[0, 2]] if pos.shape[-1] == 3 else pos
        return float(level[1].distance(level[2][key], xz))

    def close(self) -> None:
        """Release the renderers."""
        for sc in self._scenes.values():
            sc.close()
        self._scenes.clear()
        self._scene = None

    # --- rendering -------------------------------------------------------------------------
    def render_view(
        self,
        position_xyz,
        rotation,
        hfov_deg: float | None = None,
        size: tuple[int, int] | None = None,
        scene_id: str | None = None,
    ):
        """Render from a camera pose: ``rotation`` a quaternion [x, y, z, w] or a yaw (rad).

        Returns rgb (H, W, 3) uint8, depth (H, W) float32 m (clipped, 0 = no return),
        ids (H, W) int32.
        """
        sc = self._load(scene_id) if scene_id is not None else self._scene
        if sc is None:
            raise RuntimeError("render_view: no scene (pass scene_id or reset an episode)")
        cfg = self.config
        size = (cfg.height_px, cfg.width_px) if size is None else size
        hfov = cfg.hfov_deg if hfov_deg is None else float(hfov_deg)
        rgb, depth, ids = sc.render(position_xyz, rotation, hfov, size)
        depth = np.where(depth > 0, np.clip(depth, cfg.depth_min_m, cfg.depth_max_m), 0.0)
        return rgb, depth.astype(np.float32), ids

    def _observe(self) -> WorldObservation:
        rgb, depth, ids = self.render_view(self.camera_position(), self._yaw)
        return WorldObservation(
            rgb=rgb,
            depth=depth,
            instance_ids=ids,
            pose=self.pose(),
            goal=self._goal_image,
            collided=bool(self._collided),
            step=self._steps,
            categories=dict(self._scene.categories),
            info={"episode_id": self.episode.episode_id, "scene_id": self.episode.scene_id},
        )
