"""The seeded house generator: floor plan by recursive splits, doors, then objects.

See :mod:`t2nav.worlds.scene` for the choices (floor plan by recursive splits, doors on a
spanning tree plus loops, habitat-scale objects, same-category instances, no overlaps,
connectivity kept; :mod:`t2nav.worlds.scene.placement` places the objects). Only numpy and
scipy; one ``default_rng(seed)``.

Introduced in notebook 05.
"""

from __future__ import annotations

import json
import math

import numpy as np
from scipy import ndimage

from t2nav.worlds.scene.catalog import (
    CATEGORIES,
    CEIL_TEXTURES,
    DOOR_HEIGHT_M,
    FLOOR_TEXTURES,
    ROOM_NAMES,
    SCENE_VERSION,
    WALL_HEIGHT_M,
    WALL_TEXTURES,
    round_mm,
)
from t2nav.worlds.scene.placement import (
    GAP_M,
    GAP_SMALL_M,
    Placer,
    make_object,
    object_requests,
    on_desk,
    propose,
)
from t2nav.worlds.scene.spec import SceneSpec

__all__ = ["build_scene", "generate_scene"]

SNAP_M = 0.05
MIN_ROOM_M = 2.4


def _snap(x: float) -> float:
    return round_mm(round(x / SNAP_M) * SNAP_M)


def _floorplan(rng: np.random.Generator, n: int) -> list[list[float]]:
    for _ in range(50):
        area = n * rng.uniform(11.0, 18.0)
        aspect = rng.uniform(1.0, 1.6)
        w = _snap(math.sqrt(area * aspect))
        d = _snap(area / w)
        rects = [[0.0, w, 0.0, d]]
        while len(rects) < n:
            order = sorted(range(len(rects)), key=lambda i: -_area(rects[i]))
            for i in order:
                x0, x1, z0, z1 = rects[i]
                along_x = (x1 - x0) >= (z1 - z0)
                lo, hi = (x0, x1) if along_x else (z0, z1)
                if hi - lo < 2 * MIN_ROOM_M:
                    continue
                cut = _snap(lo + rng.uniform(0.38, 0.62) * (hi - lo))
                cut = min(max(cut, _snap(lo + MIN_ROOM_M)), _snap(hi - MIN_ROOM_M))
                a, b = (
                    ([x0, cut, z0, z1], [cut, x1, z0, z1])
                    if along_x
                    else ([x0, x1, z0, cut], [x0, x1, cut, z1])
                )
                rects[i] = a
                rects.append(b)
                break
            else:
                break
        if len(rects) == n:
            return rects
    raise RuntimeError(f"floor plan with {n} rooms not found")  # pragma: no cover


def _area(r) -> float:
    return (r[1] - r[0]) * (r[3] - r[2])


def _adjacencies(rects) -> list[tuple[int, int, str, float, float, float]]:
    """(i, j, axis, at, lo, hi): rooms i, j share a wall on ``other = at`` over [lo, hi]."""
    out = []
    for i in range(len(rects)):
        for j in range(i + 1, len(rects)):
            a, b = rects[i], rects[j]
            for k0, k1, axis, o0, o1 in ((0, 1, "z", 2, 3), (2, 3, "x", 0, 1)):
                for at_a, at_b in ((a[k1], b[k0]), (a[k0], b[k1])):
                    if abs(at_a - at_b) < 1e-6:
                        lo, hi = max(a[o0], b[o0]), min(a[o1], b[o1])
                        if hi - lo >= 0.9 + 0.6 + 0.2:
                            out.append((i, j, axis, round_mm(at_a), round_mm(lo), round_mm(hi)))
    return out


def _doors(rng, rects) -> list[dict]:
    adj = _adjacencies(rects)
    parent = list(range(len(rects)))

    def find(i):
        while parent[i] != i:
            i = parent[i]
        return i

    doors = []
    for k in rng.permutation(len(adj)):
        i, j, axis, at, lo, hi = adj[int(k)]
        tree = find(i) != find(j)
        if tree:
            parent[find(i)] = find(j)
        if tree or rng.random() < 0.35:
            width = _snap(rng.uniform(0.9, 1.1))
            start = _snap(rng.uniform(lo + 0.3, hi - 0.3 - width))
            doors.append(
                dict(room_a=i, room_b=j, axis=axis, at=at, min=start, max=round_mm(start + width))
            )
    if len({find(i) for i in range(len(rects))}) != 1:  # pragma: no cover
        raise RuntimeError("floor plan is not connected")
    return sorted(doors, key=lambda d: (d["room_a"], d["room_b"]))


def build_scene(seed: int, n_rooms: int | None, scene_id: str) -> dict:
    """Dict of a generated :class:`~t2nav.worlds.scene.SceneSpec`.

    Introduced in notebook 05.
    """
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 9)) if n_rooms is None else n_rooms
    rects = _floorplan(rng, n)
    walls = rng.permutation(len(WALL_TEXTURES))[:n]
    floors = rng.permutation(len(FLOOR_TEXTURES))[:n]
    by_area = sorted(range(n), key=lambda i: (-_area(rects[i]), i))
    rooms = []
    for i, (x0, x1, z0, z1) in enumerate(rects):
        rooms.append(
            dict(
                id=i,
                name=ROOM_NAMES[by_area.index(i) % len(ROOM_NAMES)],
                min_x=round_mm(x0),
                max_x=round_mm(x1),
                min_z=round_mm(z0),
                max_z=round_mm(z1),
                wall_tex=WALL_TEXTURES[int(walls[i])],
                floor_tex=FLOOR_TEXTURES[int(floors[i])],
                ceil_tex=CEIL_TEXTURES[int(rng.integers(len(CEIL_TEXTURES)))],
            )
        )
    spec = SceneSpec(scene_id=scene_id, seed=seed, rooms=rooms, doors=_doors(rng, rects))
    placer = Placer(spec)
    twins: dict[int, dict] = {}
    for category, color, room_id, twin in object_requests(rng, n):
        o = make_object(rng, category, color)
        if twin in twins:  # a twin copies its group's size (same mesh, colour and size)
            o.update({k: twins[twin][k] for k in ("size", "scale", "footprint")})
        info = CATEGORIES[category]
        wall = info["place"] == "wall"
        for attempt in range(40):
            room = rooms[room_id if attempt < 25 else int(rng.integers(n))]
            o["room"] = room["id"]
            if info["place"] == "small" and rng.random() < 0.4 and on_desk(rng, spec, o, room):
                break
            propose(
                rng,
                o,
                room,
                against_wall=wall or (info["place"] == "furniture" and rng.random() < 0.6),
                back_to_wall=wall,
            )
            gap = GAP_SMALL_M if info["place"] == "small" else GAP_M
            if placer.try_floor(o, room, gap):
                break
        else:
            continue
        o["position"] = [round_mm(v) for v in o["position"]]
        o["yaw_rad"] = round_mm(o["yaw_rad"])
        spec.objects.append(o)
        if twin >= 0:
            twins.setdefault(twin, o)
    # drop objects with no reachable cell within 0.9 m (view points need one within 1 m)
    lab, _ = ndimage.label(placer.free)
    main = lab == lab[placer.anchor_idx[0]] if placer.anchor_idx else placer.free
    kept = []
    for o in spec.objects:
        near = spec.object_distance(placer.cells, o) < 0.9
        if (near & main).any():
            kept.append(o)
    ids = {id(o): k + 1 for k, o in enumerate(kept)}
    out = []
    for o in kept:
        sup = o["support"]
        if sup is not None and id(sup) not in ids:
            continue
        d = {k: v for k, v in o.items() if k != "support"}
        d["id"] = ids[id(o)]
        d["support"] = None if sup is None else ids[id(sup)]
        out.append(d)
    return dict(
        scene_id=scene_id,
        seed=seed,
        version=SCENE_VERSION,
        wall_height_m=WALL_HEIGHT_M,
        door_height_m=DOOR_HEIGHT_M,
        rooms=rooms,
        doors=spec.doors,
        objects=out,
    )


def generate_scene(seed: int, n_rooms: int | None = None, scene_id: str | None = None) -> SceneSpec:
    """Draw a house from ``seed`` (3-8 rooms unless ``n_rooms`` is given).

    Deterministic: the same arguments give the same spec (a fresh ``default_rng(seed)``).
    ``scene_id`` defaults to ``"minihouse_{seed:04d}"``. Introduced in notebook 05.
    """
    if n_rooms is not None and not 3 <= int(n_rooms) <= 8:
        raise ValueError(f"generate_scene: n_rooms must be in [3, 8], got {n_rooms!r}")
    if int(seed) < 0:
        raise ValueError(f"generate_scene: seed must be >= 0, got {seed!r}")
    sid = scene_id if scene_id is not None else f"minihouse_{int(seed):04d}"
    d = build_scene(int(seed), None if n_rooms is None else int(n_rooms), sid)
    return SceneSpec.from_dict(json.loads(json.dumps(d)), source=f"generate_scene({seed})")
