"""The seeded house generator behind :func:`t2nav.worlds.scene.generate_scene`.

See :mod:`t2nav.worlds.scene` for the choices (floor plan by recursive splits, doors on a
spanning tree plus loops, habitat-scale objects, same-category instances, no overlaps,
connectivity kept). Only numpy and scipy; one ``default_rng(seed)``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from t2nav.worlds.scene import (
    BALL_COLORS,
    CATEGORIES,
    CEIL_TEXTURES,
    DESK_OPEN_X,
    DESK_SURFACE_Y,
    DOOR_HEIGHT_M,
    FLOOR_TEXTURES,
    MESH_EXTENTS,
    PALETTE,
    ROOM_NAMES,
    SCENE_VERSION,
    WALL_HEIGHT_M,
    WALL_TEXTURES,
    SceneSpec,
    _r,
)

SNAP_M = 0.05
MIN_ROOM_M = 2.4
DOOR_ZONE_M = 0.8
GAP_M = 0.3
GAP_SMALL_M = 0.2
AGENT_R = 0.10
GRID_M = 0.1


def _snap(x: float) -> float:
    return _r(round(x / SNAP_M) * SNAP_M)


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
                a, b = ([x0, cut, z0, z1], [cut, x1, z0, z1]) if along_x else (
                    [x0, x1, z0, cut], [x0, x1, cut, z1])  # fmt: skip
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
                            out.append((i, j, axis, _r(at_a), _r(lo), _r(hi)))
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
                dict(room_a=i, room_b=j, axis=axis, at=at, min=start, max=_r(start + width))
            )
    if len({find(i) for i in range(len(rects))}) != 1:  # pragma: no cover
        raise RuntimeError("floor plan is not connected")
    return sorted(doors, key=lambda d: (d["room_a"], d["room_b"]))


def _make_object(rng, category: str, color: str) -> dict:
    info = CATEGORIES[category]
    h = float(rng.uniform(*info["h"]))
    if info["kind"] == "box":
        sx, sz = rng.uniform(0.35, 0.7, size=2)
        fp, scale, mesh, rgb = [-sx / 2, sx / 2, -sz / 2, sz / 2], 1.0, None, PALETTE[color]
    else:
        x0, x1, ymax, z0, z1 = MESH_EXTENTS[info["mesh"]]
        scale = h / ymax
        fp = [x0 * scale, x1 * scale, z0 * scale, z1 * scale]
        mesh = f"ball_{color}" if category == "ball" else info["mesh"]
        rgb = (1.0, 1.0, 1.0) if category == "ball" else PALETTE[color]
    return dict(
        category=category,
        kind=info["kind"],
        mesh=mesh,
        size=[_r(fp[1] - fp[0]), _r(h), _r(fp[3] - fp[2])],
        scale=_r(scale) if info["kind"] == "box" else round(scale, 6),
        footprint=[_r(v) for v in fp],
        color=color,
        rgb=[_r(v) for v in rgb],
        support=None,
    )


def _colors(rng, category: str, m: int, used: set | None = None) -> list[str]:
    names = list(BALL_COLORS) if category == "ball" else sorted(PALETTE)
    fresh = [c for c in names if c not in (used or ())]
    names = fresh if len(fresh) >= m else names  # distinct colours while the palette lasts
    return [str(c) for c in rng.choice(names, size=m, replace=False)]


def _requests(rng, n_rooms: int) -> list[tuple[str, str, int]]:
    cats = sorted(CATEGORIES)
    n_target = int(round(n_rooms * rng.uniform(3.0, 4.5)))
    k_multi = min(2 + n_rooms // 3, 5)
    reqs, used = [], {}
    for c in rng.choice(cats, size=k_multi, replace=False):
        c = str(c)
        m = 3 if rng.random() < 0.4 else 2
        rooms = rng.permutation(n_rooms)
        for i, col in enumerate(_colors(rng, c, m)):
            reqs.append((c, col, int(rooms[i % n_rooms])))
            used.setdefault(c, set()).add(col)
    weights = np.array([CATEGORIES[c]["w"] for c in cats], dtype=float)
    while len(reqs) < n_target:
        c = str(cats[int(rng.choice(len(cats), p=weights / weights.sum()))])
        col = _colors(rng, c, 1, used.get(c))[0]
        used.setdefault(c, set()).add(col)
        reqs.append((c, col, int(rng.integers(n_rooms))))
    rank = {"table": 0, "furniture": 1, "small": 2}
    return sorted(reqs, key=lambda q: rank.get(q[0], rank[CATEGORIES[q[0]]["place"]]))


def _footprint_points(o: dict, step: float = 0.05) -> np.ndarray:
    x0, x1, z0, z1 = o["footprint"]
    xs = np.linspace(x0, x1, max(2, int(math.ceil((x1 - x0) / step)) + 1))
    zs = np.linspace(z0, z1, max(2, int(math.ceil((z1 - z0) / step)) + 1))
    lx, lz = (a.ravel() for a in np.meshgrid(xs, zs))
    c, s = math.cos(o["yaw_rad"]), math.sin(o["yaw_rad"])
    return np.stack([o["position"][0] + c * lx + s * lz, o["position"][2] - s * lx + c * lz], 1)


class _Placer:
    def __init__(self, spec: SceneSpec) -> None:
        self.spec = spec
        x0, x1, z0, z1 = spec.bounds()
        xs = x0 + (np.arange(int(math.ceil((x1 - x0) / GRID_M))) + 0.5) * GRID_M
        zs = z0 + (np.arange(int(math.ceil((z1 - z0) / GRID_M))) + 0.5) * GRID_M
        self.cells = np.stack(np.meshgrid(xs, zs), axis=-1)
        self.origin = np.array([x0, z0])
        self.free = spec.clearance(self.cells) >= AGENT_R
        self.zones, self.anchors = [], []
        for d in spec.doors:
            mid = 0.5 * (d["min"] + d["max"])
            lo, hi = d["min"] - 0.15, d["max"] + 0.15
            if d["axis"] == "x":
                self.zones.append(
                    dict(
                        position=[mid, 0, d["at"]],
                        yaw_rad=0.0,
                        footprint=[lo - mid, hi - mid, -DOOR_ZONE_M, DOOR_ZONE_M],
                    )
                )
                self.anchors += [(mid, d["at"] - 0.45), (mid, d["at"] + 0.45)]
            else:
                self.zones.append(
                    dict(
                        position=[d["at"], 0, mid],
                        yaw_rad=0.0,
                        footprint=[-DOOR_ZONE_M, DOOR_ZONE_M, lo - mid, hi - mid],
                    )
                )
                self.anchors += [(d["at"] - 0.45, mid), (d["at"] + 0.45, mid)]  # fmt: skip
        self.anchor_idx = [self._cell(a) for a in self.anchors]

    def _cell(self, xz) -> tuple[int, int]:
        c = ((np.asarray(xz) - self.origin) / GRID_M).astype(int)
        return int(c[1]), int(c[0])

    def connected(self, free: np.ndarray) -> bool:
        lab, _ = ndimage.label(free)
        ids = {int(lab[i]) for i in self.anchor_idx}
        return len(ids) == 1 and 0 not in ids

    def try_floor(self, o: dict, room: dict, gap: float) -> bool:
        pts = _footprint_points(o)
        m = 0.03
        if not (
            (pts[:, 0] > room["min_x"] + m).all() and (pts[:, 0] < room["max_x"] - m).all()
            and (pts[:, 1] > room["min_z"] + m).all() and (pts[:, 1] < room["max_z"] - m).all()
        ):  # fmt: skip
            return False
        for z in self.zones:
            if (self.spec.object_distance(pts, z) <= 0.0).any():
                return False
        for p in self.spec.objects:
            if p["support"] is None and (self.spec.object_distance(pts, p) < gap).any():
                return False
        free = self.free & (self.spec.object_distance(self.cells, o) >= AGENT_R)
        if not self.connected(free):
            return False
        self.free = free
        return True


def build_scene(seed: int, n_rooms: int | None, scene_id: str) -> dict:
    """Dict of a generated :class:`~t2nav.worlds.scene.SceneSpec`."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 9)) if n_rooms is None else n_rooms
    rects = _floorplan(rng, n)
    walls = rng.permutation(len(WALL_TEXTURES))[:n]
    floors = rng.permutation(len(FLOOR_TEXTURES))[:n]
    by_area = sorted(range(n), key=lambda i: (-_area(rects[i]), i))
    rooms = []
    for i, (x0, x1, z0, z1) in enumerate(rects):
        rooms.append(dict(
            id=i, name=ROOM_NAMES[by_area.index(i) % len(ROOM_NAMES)],
            min_x=_r(x0), max_x=_r(x1), min_z=_r(z0), max_z=_r(z1),
            wall_tex=WALL_TEXTURES[int(walls[i])], floor_tex=FLOOR_TEXTURES[int(floors[i])],
            ceil_tex=CEIL_TEXTURES[int(rng.integers(len(CEIL_TEXTURES)))],
        ))  # fmt: skip
    spec = SceneSpec(scene_id=scene_id, seed=seed, rooms=rooms, doors=_doors(rng, rects))
    placer = _Placer(spec)
    for category, color, room_id in _requests(rng, n):
        o = _make_object(rng, category, color)
        info = CATEGORIES[category]
        for attempt in range(40):
            room = rooms[room_id if attempt < 25 else int(rng.integers(n))]
            o["room"] = room["id"]
            if info["place"] == "small" and rng.random() < 0.4 and _on_desk(rng, spec, o, room):
                break
            _propose(rng, o, room, against_wall=info["place"] == "furniture" and
                     rng.random() < 0.6)  # fmt: skip
            gap = GAP_SMALL_M if info["place"] == "small" else GAP_M
            if placer.try_floor(o, room, gap):
                break
        else:
            continue
        o["position"] = [_r(v) for v in o["position"]]
        o["yaw_rad"] = _r(o["yaw_rad"])
        spec.objects.append(o)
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
        scene_id=scene_id, seed=seed, version=SCENE_VERSION, wall_height_m=WALL_HEIGHT_M,
        door_height_m=DOOR_HEIGHT_M, rooms=rooms, doors=spec.doors, objects=out,
    )  # fmt: skip


def _propose(rng, o: dict, room: dict, against_wall: bool) -> None:
    x0, x1, z0, z1 = o["footprint"]
    if against_wall:
        k = int(rng.integers(4))
        yaw = k * math.pi / 2
        c, s = round(math.cos(yaw)), round(math.sin(yaw))
        xs = [c * a + s * b for a in (x0, x1) for b in (z0, z1)]
        zs = [-s * a + c * b for a in (x0, x1) for b in (z0, z1)]
        side = int(rng.integers(4))
        ux = rng.uniform(room["min_x"] - min(xs) + 0.05, room["max_x"] - max(xs) - 0.05)
        uz = rng.uniform(room["min_z"] - min(zs) + 0.05, room["max_z"] - max(zs) - 0.05)
        px, pz = {
            0: (room["min_x"] - min(xs) + 0.05, uz),
            1: (room["max_x"] - max(xs) - 0.05, uz),
            2: (ux, room["min_z"] - min(zs) + 0.05),
            3: (ux, room["max_z"] - max(zs) - 0.05),
        }[side]
    else:
        yaw = rng.uniform(-math.pi, math.pi)
        px = rng.uniform(room["min_x"] + 0.3, room["max_x"] - 0.3)
        pz = rng.uniform(room["min_z"] + 0.3, room["max_z"] - 0.3)
    o["position"], o["yaw_rad"], o["support"] = [float(px), 0.0, float(pz)], float(yaw), None


def _on_desk(rng, spec: SceneSpec, o: dict, room: dict) -> bool:
    used = {id(p["support"]) for p in spec.objects if p["support"] is not None}
    desks = [p for p in spec.objects if p["category"] == "table" and p["room"] == room["id"]
             and id(p) not in used]  # fmt: skip
    if not desks:
        return False
    d = desks[int(rng.integers(len(desks)))]
    half = max(abs(o["footprint"][0]), abs(o["footprint"][1]), abs(o["footprint"][2]),
               abs(o["footprint"][3]))  # fmt: skip
    _, _, dz0, dz1 = d["footprint"]
    dx0, dx1 = DESK_OPEN_X[0] * d["scale"], DESK_OPEN_X[1] * d["scale"]
    if dx1 - dx0 < 2 * half + 0.04 or dz1 - dz0 < 2 * half + 0.04:
        return False
    lx = rng.uniform(dx0 + half + 0.02, dx1 - half - 0.02)
    lz = rng.uniform(dz0 + half + 0.02, dz1 - half - 0.02)
    c, s = math.cos(d["yaw_rad"]), math.sin(d["yaw_rad"])
    px = d["position"][0] + c * lx + s * lz
    pz = d["position"][2] - s * lx + c * lz
    o["position"] = [px, DESK_SURFACE_Y * d["scale"], pz]
    o["yaw_rad"] = float(rng.uniform(-math.pi, math.pi))
    o["support"] = d
    return True
