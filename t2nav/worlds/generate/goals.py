"""Goal pieces of the generator: which objects, their view points and goal-image cameras.

Introduced in notebook 05.
"""

from __future__ import annotations

import math

import numpy as np

from t2nav.core.frames import (
    quaternion_to_pitch,
    quaternion_to_yaw,
    wrap_angle,
    yaw_pitch_to_quaternion,
    yaw_to_quaternion,
)
from t2nav.worlds.episodes import AgentState, ImageGoal, ViewPoint
from t2nav.worlds.generate.views import line_of_sight, object_centre, project_box_iou
from t2nav.worlds.scene import GOAL_CATEGORIES, box_corners

__all__ = [
    "aim",
    "coverages",
    "goal_camera",
    "image_goals",
    "lookalikes",
    "min_frame_coverage",
    "pick_goals",
    "ring_positions",
    "surface_area_m2",
    "view_points",
]


def view_points(spec, gm, main, obj, world_cfg, cfg) -> list[ViewPoint]:
    """habitat's ``view_points`` of ``obj``: lattice cells of ``main`` near it that see it.

    Introduced in notebook 05.
    """
    step = max(1, int(round(cfg.view_spacing_m / gm.cell_m)))
    cells = np.argwhere(main)
    cells = cells[(cells[:, 0] % step == 0) & (cells[:, 1] % step == 0)]
    xz = gm.to_xz(cells)
    near = spec.object_distance(xz, obj) <= cfg.view_radius_m
    xz = xz[near]
    centre = object_centre(obj)
    xz = xz[line_of_sight(spec.wall_segments(), xz, centre[[0, 2]])]
    f = world_cfg.intrinsics()[0, 0]
    corners = box_corners(obj)
    out = []
    for x, z in xz:
        yaw = math.atan2(-(centre[0] - x), -(centre[2] - z))
        cam = np.array([x, world_cfg.camera_height_m, z])
        iou = project_box_iou(cam, yaw, corners, world_cfg.width_px, world_cfg.height_px, f)
        if iou > 0.0:
            out.append(ViewPoint(AgentState((x, 0.0, z), yaw_to_quaternion(yaw)), iou))
    return out


def lookalikes(spec, obj: dict) -> list[dict]:
    """The other objects of ``spec`` with ``obj``'s category, mesh and colour (its twins).

    Introduced in notebook 05.
    """
    key = (obj["category"], obj.get("mesh"), obj["color"])
    out = []
    for o in spec.objects:
        if o["id"] != obj["id"] and (o["category"], o.get("mesh"), o["color"]) == key:
            out.append(o)
    return out


def goal_camera(rng, cfg) -> tuple[float, int]:
    """One goal camera's (height m, hfov deg): height uniform in ``cfg.goal_camera_height_m``,
    hfov a whole number of degrees uniform in ``cfg.goal_hfov_deg`` (GOAT-bench's rules).

    Introduced in notebook 05.
    """
    height = round(float(rng.uniform(*cfg.goal_camera_height_m)), 5)
    hfov = int(rng.integers(cfg.goal_hfov_deg[0], cfg.goal_hfov_deg[1] + 1))
    return height, hfov


def surface_area_m2(obj: dict) -> float:
    """Surface area (m^2) of ``obj``'s 3-D box without its floor face (the rule's area).

    Introduced in notebook 05.
    """
    w, h, d = (float(v) for v in obj["size"])
    return w * d + 2.0 * h * (w + d)


def min_frame_coverage(obj: dict, cfg) -> float:
    """GOAT-bench's frame-coverage bar ``a * area + b`` of ``obj`` (``cfg.frame_coverage_line``).

    Introduced in notebook 05.
    """
    a, b = cfg.frame_coverage_line
    return a * surface_area_m2(obj) + b


def ring_positions(spec, gm, main, obj, cfg) -> np.ndarray:
    """(n, 2) camera x-z (m) on rings around ``obj``'s box centre that lie in free space.

    Radii ``cfg.goal_ring_radii_m``, one position every ``cfg.goal_ring_step_deg``; a position
    is kept when its cell of the reachable free space ``main`` (eroded by the agent radius,
    so never inside a wall or an object) is free. Ring by ring, angle by angle.

    Introduced in notebook 05.
    """
    centre = object_centre(obj)[[0, 2]]
    n = int(round(360.0 / cfg.goal_ring_step_deg))
    ang = np.radians(cfg.goal_ring_step_deg) * np.arange(n)
    xz = np.concatenate(
        [centre + r * np.stack([np.cos(ang), np.sin(ang)], axis=1) for r in cfg.goal_ring_radii_m]
    )
    rc = gm.to_cell(xz)
    inside = (rc >= 0).all(axis=1) & (rc[:, 0] < main.shape[0]) & (rc[:, 1] < main.shape[1])
    ok = np.zeros(len(xz), bool)
    ok[inside] = main[rc[inside, 0], rc[inside, 1]]
    return xz[ok]


def aim(cam, centre, rng, cfg) -> tuple[float, float]:
    """(yaw, pitch) rad from camera ``cam`` (3,) at ``centre`` (3,), each with uniform jitter
    of +-``cfg.goal_aim_jitter_deg``. Introduced in notebook 05."""
    d = np.asarray(centre, float) - np.asarray(cam, float)
    jit = np.radians(cfg.goal_aim_jitter_deg) * rng.uniform(-1.0, 1.0, size=2)
    yaw = math.atan2(-d[0], -d[2]) + float(jit[0])
    pitch = math.atan2(d[1], math.hypot(d[0], d[2])) + float(jit[1])
    return round(float(wrap_angle(yaw, include_pi=True)), 5), round(pitch, 5)


def coverages(render, obj_id: int, cam, yaw, pitch, side: int, hfov: float, k: int, bars=(0, 0)):
    """(object coverage, frame coverage, ids (side, side) or None) of one goal camera.

    The object drawn alone in a ``k`` times wider render of the same focal length is its full
    projection; object coverage = its visible pixels in the goal frame / that projection,
    frame coverage = its visible pixels / frame pixels. A projection touching the wide
    render's border cannot be measured: (0, 0, None). When the unoccluded object already
    fails a bar of ``bars`` = (object, frame) coverage, the scene is not rendered: the
    returned coverages are then the unoccluded ones (upper bounds) and ids is None.

    Introduced in notebook 05.
    """
    f = 0.5 * side / math.tan(math.radians(hfov) / 2)
    wide = k * side
    wide_hfov = math.degrees(2 * math.atan(0.5 * wide / f))
    alone = render(cam, yaw, wide, wide, wide_hfov, pitch=pitch, only=obj_id)
    total = int(alone.sum())
    border = alone[0].any() or alone[-1].any() or alone[:, 0].any() or alone[:, -1].any()
    if total == 0 or border:
        return 0.0, 0.0, None
    o = (k - 1) * side // 2
    framed = int(alone[o : o + side, o : o + side].sum())
    if framed / total <= bars[0] or framed / float(side * side) <= bars[1]:
        return framed / total, framed / float(side * side), None
    ids, _ = render(cam, yaw, side, side, float(hfov), pitch=pitch)
    inside = int((ids == obj_id).sum())
    return inside / float(total), inside / float(side * side), ids


def image_goals(spec, gm, main, obj, render, rng, world_cfg, cfg) -> list[ImageGoal]:
    """Up to ``cfg.image_goals_per_object`` accepted goal-image cameras of ``obj``.

    GOAT-bench's InstanceImageNav rules: ring positions (:func:`ring_positions`) in a seeded
    random order, each with its own camera (:func:`goal_camera`), aimed at the box centre
    with jitter (:func:`aim`). A candidate is kept when object coverage >
    ``cfg.min_object_coverage``, frame coverage > :func:`min_frame_coverage` and a neighbour
    (an instance other than the goal and its look-alikes) covers at least
    ``cfg.min_neighbour_fraction`` of the image. An empty list (no candidate passes) makes
    the caller skip the object as a goal. ``world_cfg`` (the agent's camera) is not used.

    ``render(cam, yaw, w, h, hfov, pitch=0.0, only=None)`` returns (ids, depth), or the
    (h, w) bool mask of object ``only`` drawn alone.

    Introduced in notebook 05.
    """
    del world_cfg  # goal cameras are independent of the agent's
    xz = ring_positions(spec, gm, main, obj, cfg)
    if len(xz) == 0:
        return []
    centre = object_centre(obj)
    oid = int(obj["id"])
    same = {oid} | {int(o["id"]) for o in lookalikes(spec, obj)}
    bar = min_frame_coverage(obj, cfg)
    side = int(cfg.goal_image_side_px)
    out: list[ImageGoal] = []
    for k in rng.permutation(len(xz)):
        height, hfov = goal_camera(rng, cfg)
        cam = (round(float(xz[k, 0]), 5), height, round(float(xz[k, 1]), 5))
        rot = tuple(round(v, 5) + 0.0 for v in yaw_pitch_to_quaternion(*aim(cam, centre, rng, cfg)))
        yaw, pitch = quaternion_to_yaw(rot), quaternion_to_pitch(rot)  # as stored and read back
        obj_cov, frame_cov, ids = coverages(
            render,
            oid,
            cam,
            yaw,
            pitch,
            side,
            hfov,
            cfg.coverage_render_scale,
            bars=(cfg.min_object_coverage, bar),
        )
        if not (obj_cov > cfg.min_object_coverage and frame_cov > bar):
            continue
        counts = np.bincount(ids.ravel())
        counts[0] = 0
        counts[[i for i in same if i < len(counts)]] = 0
        if counts.max() < cfg.min_neighbour_fraction * side * side:
            continue
        out.append(
            ImageGoal(
                position=cam,
                rotation=rot,
                hfov=float(hfov),
                image_dimensions=(side, side),
                frame_coverage=round(frame_cov, 5),
                object_coverage=round(obj_cov, 5),
            )
        )
        if len(out) >= cfg.image_goals_per_object:
            break
    return out


def pick_goals(spec, rng, cfg) -> list[dict]:
    """Goal candidates of :data:`~t2nav.worlds.scene.GOAL_CATEGORIES`: objects with a
    look-alike first, then multi-instance categories, round-robin over categories.

    Introduced in notebook 05.
    """
    cats = {c: ids for c, ids in spec.categories().items() if c in GOAL_CATEGORIES}
    twins = [int(i) for c in sorted(cats) for i in cats[c] if lookalikes(spec, spec.object(int(i)))]
    out = [spec.object(int(i)) for i in rng.permutation(twins)] if twins else []
    rest = {c: [int(i) for i in ids if int(i) not in twins] for c, ids in cats.items()}
    multi = [c for c in sorted(rest) if len(cats[c]) >= 2 and rest[c]]
    single = [c for c in sorted(rest) if len(cats[c]) == 1 and rest[c]]
    order = list(rng.permutation(multi)) + list(rng.permutation(single))
    queues = {c: list(rng.permutation(rest[c])) for c in order}
    while any(queues.values()):
        for c in order:
            if queues[c]:
                out.append(spec.object(int(queues[c].pop(0))))
    return out
