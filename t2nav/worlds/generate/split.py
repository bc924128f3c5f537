"""Episodes of one house and whole splits: starts spread in geodesic distance, files written.

Introduced in notebook 05.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from t2nav.core.frames import yaw_to_quaternion
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.episodes import (
    Dataset,
    Episode,
    InstanceImageGoal,
    save_split,
    scene_basename,
    split_path,
)
from t2nav.worlds.generate.config import SALT, SPLITS, GenerateConfig
from t2nav.worlds.generate.goals import image_goals, lookalikes, pick_goals, view_points
from t2nav.worlds.generate.starts import roomy_start_cells
from t2nav.worlds.generate.views import main_component, object_centre
from t2nav.worlds.geodesic import GeodesicMap
from t2nav.worlds.minihouse import MiniHouseWorld
from t2nav.worlds.scene import generate_scene, load_scene, scenes_dir

__all__ = ["default_renderer", "generate_split", "navigability_checker", "scene_episodes"]


def navigability_checker(
    folder: str | Path | None = None,
    cfg: GenerateConfig | None = None,
    maps: dict | None = None,
):
    """``navigable(scene_id, xyz) -> bool`` on the scenes' geodesic grids (for the loader).

    ``maps`` (scene basename -> :class:`GeodesicMap`) is filled as scenes are met, so a
    caller can reuse the grids.

    Introduced in notebook 05.
    """
    cfg = cfg or GenerateConfig()
    maps = {} if maps is None else maps

    def navigable(scene_id: str, xyz) -> bool:
        key = scene_basename(scene_id)
        if key not in maps:
            spec = load_scene(key, folder)
            maps[key] = GeodesicMap.from_scene(spec, cfg.cell_m, cfg.agent_radius_m)
        return maps[key].is_navigable(xyz)

    return navigable


def scene_episodes(spec, n_episodes: int, render, world_cfg=None, cfg=None):
    """Goals and ``n_episodes`` episodes of one house.

    Parameters
    ----------
    spec : SceneSpec.
    n_episodes : episodes wanted (fewer if the house offers too few valid goals).
    render : ``render(cam_xyz, yaw_rad, width, height, hfov_deg, pitch=0.0, only=None) ->
        (ids, depth)``, (H, W) int instance ids and float metric depth; with ``only`` an
        object id, the (H, W) bool mask of that object drawn alone (:func:`default_renderer`).
    world_cfg, cfg : :class:`~t2nav.worlds.config.WorldConfig`, :class:`GenerateConfig`.

    Returns
    -------
    (episodes, goals): list of :class:`Episode` (ids "0", "1", ... per house, renumbered by
    :func:`generate_split`), dict of :class:`InstanceImageGoal` keyed ``"<scene>_<id>"``.

    Introduced in notebook 05.
    """
    world_cfg = world_cfg or WorldConfig()
    cfg = cfg or GenerateConfig()
    rng = np.random.default_rng((int(spec.seed), SALT))
    gm = GeodesicMap.from_scene(spec, cfg.cell_m, cfg.agent_radius_m)
    main = main_component(gm.free)
    cells = np.argwhere(main)
    goals: dict[str, InstanceImageGoal] = {}
    fields = {}
    twins: dict[str, list[int]] = {}
    for obj in pick_goals(spec, rng, cfg):
        if len(goals) >= cfg.goals_per_scene:
            break
        look = sorted(int(o["id"]) for o in lookalikes(spec, obj))
        if look and sum(bool(t) for t in twins.values()) >= cfg.lookalike_goals:
            continue
        vps = view_points(spec, gm, main, obj, world_cfg, cfg)
        if len(vps) < cfg.min_view_points:
            continue
        igs = image_goals(spec, gm, main, obj, render, rng, world_cfg, cfg)
        if not igs:
            continue
        field = gm.field_to(np.array([v.agent_state.position for v in vps]))
        if np.nanmax(np.where(np.isfinite(field), field, np.nan)) < cfg.min_start_distance_m:
            continue
        key = f"{spec.scene_id}_{obj['id']}"
        goals[key] = InstanceImageGoal(
            position=tuple(round(float(v), 5) for v in object_centre(obj)),
            object_id=int(obj["id"]),
            object_category=obj["category"],
            view_points=vps,
            image_goals=igs,
            extra={
                "object_name": f"{obj['color']} {obj['category']}",
                "room_id": obj["room"],
                "lookalike_ids": look,
            },
        )
        fields[key] = field
        twins[key] = look
    episodes: list[Episode] = []
    keys = list(goals)
    n_same = {c: len(v) for c, v in spec.categories().items()}
    roomy = np.ones(len(cells), dtype=bool)
    if cfg.avoid_cramped_starts:
        roomy = roomy_start_cells(spec, cfg.cell_m)[cells[:, 0], cells[:, 1]]
    for i in range(n_episodes if keys else 0):
        key = keys[i % len(keys)]
        g = goals[key]
        d = fields[key][cells[:, 0], cells[:, 1]]
        lo, hi = cfg.min_start_distance_m, min(cfg.max_start_distance_m, float(d.max()))
        target = float(rng.uniform(lo, hi))
        in_range = (d >= lo) & (d <= hi)
        valid = np.flatnonzero(in_range & roomy if (in_range & roomy).any() else in_range)
        k = valid[np.argmin(np.abs(d[valid] - target))]
        x, z = (float(v) for v in gm.to_xz(cells[k]))
        yaw = float(rng.uniform(-math.pi, math.pi))
        vp = np.array([v.agent_state.position for v in g.view_points])
        euclid = float(np.min(np.hypot(vp[:, 0] - x, vp[:, 2] - z)))
        episodes.append(
            Episode(
                episode_id=str(i),
                scene_id=spec.scene_id,
                start_position=(x, 0.0, z),
                start_rotation=yaw_to_quaternion(yaw),
                goal_object_id=g.object_id,
                goal_image_id=int(rng.integers(len(g.image_goals))),
                object_category=g.object_category,
                info={
                    "geodesic_distance": float(d[k]),
                    "euclidean_distance": euclid,
                    "closest_goal_object_id": g.object_id,
                    "same_category_instances": n_same[g.object_category],
                    "lookalike": bool(twins[key]),
                    "scene_version": int(spec.version),
                },
            )
        )
    return episodes, {k: goals[k] for k in sorted({e.goal_key for e in episodes})}


def default_renderer(spec, world_cfg=None):
    """Introduced in notebook 05.

    ``render(cam, yaw, w, h, hfov, pitch=0.0, only=None) -> (ids, depth)`` through
    :meth:`t2nav.worlds.minihouse.MiniHouseWorld.render_view`, the path that renders goal
    images at run time; with ``only`` = an object id, the (h, w) bool mask of that object
    drawn alone (:meth:`~t2nav.worlds.minihouse.MiniHouseWorld.render_object_mask`).
    MiniWorld is imported when the first scene is rendered."""
    world = MiniHouseWorld(world_cfg)
    world.add_scene(spec)

    def render(cam, yaw, w, h, hfov_deg, pitch=0.0, only=None):
        if only is not None:
            return world.render_object_mask(
                only, cam, yaw, hfov_deg, (h, w), pitch_rad=pitch, scene_id=spec.scene_id
            )
        _, depth, ids = world.render_view(
            cam, yaw, hfov_deg=hfov_deg, size=(h, w), scene_id=spec.scene_id, pitch_rad=pitch
        )
        return ids, depth

    render.close = world.close
    return render


def generate_split(
    split: str,
    root: str | Path | None = None,
    scenes_folder: str | Path | None = None,
    seeds: tuple[int, ...] | None = None,
    episodes_per_scene: int | None = None,
    progress: bool = False,
) -> list[Path]:
    """Generate houses and episodes of ``split`` and write them; returns the written files.

    Scene specs go to ``scenes_folder/<scene_id>.json`` (default :func:`scenes_dir`), episodes
    to ``root/<split>/`` (default the shipped episodes folder). ``seeds`` and
    ``episodes_per_scene`` default to :data:`SPLITS`. Introduced in notebook 05.
    """
    if split not in SPLITS and seeds is None:
        raise ValueError(f"split {split!r} unknown (known: {sorted(SPLITS)}); give seeds")
    base = SPLITS.get(split)
    seeds = tuple(seeds if seeds is not None else base.seeds)
    per = int(episodes_per_scene if episodes_per_scene is not None else base.episodes_per_scene)
    folder = Path(scenes_folder) if scenes_folder is not None else scenes_dir()
    root = split_path(split, root).parent
    all_eps: list[Episode] = []
    all_goals: dict[str, InstanceImageGoal] = {}
    written = []
    for n, seed in enumerate(seeds):
        spec = generate_scene(int(seed))
        written.append(spec.save(folder / f"{spec.scene_id}.json"))
        render = default_renderer(spec)
        try:
            eps, goals = scene_episodes(spec, per, render)
        finally:
            render.close()
        for e in eps:
            e.episode_id = str(len(all_eps))
            all_eps.append(e)
        all_goals.update(goals)
        if progress:
            print(
                f"[{n + 1}/{len(seeds)}] {spec.scene_id}: {len(eps)} episodes, {len(goals)} goals"
            )
    written += save_split(Dataset(all_eps, all_goals), root, split)
    return written
