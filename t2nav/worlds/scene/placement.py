"""Object placement in a generated house: requests, sizes, poses, on-desk placement, checks.

No overlaps: footprints keep a gap (:data:`GAP_M`, :data:`GAP_SMALL_M` for small objects)
from each other and stay out of a zone on both sides of every doorway; a placement is
rejected when the free space (eroded by the agent radius) no longer connects both sides of
every door. See :mod:`t2nav.worlds.scene` for the generator's choices.

Introduced in notebook 05.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from t2nav.worlds.config import WorldConfig
from t2nav.worlds.scene.catalog import (
    BALL_COLORS,
    CATEGORIES,
    DESK_OPEN_X,
    DESK_SURFACE_Y,
    GOAL_CATEGORIES,
    MESH_EXTENTS,
    PALETTE,
    round_mm,
)
from t2nav.worlds.scene.geometry import object_to_world
from t2nav.worlds.scene.spec import SceneSpec

__all__ = [
    "GAP_M",
    "GAP_SMALL_M",
    "TWIN_GROUPS",
    "Placer",
    "make_object",
    "object_requests",
    "on_desk",
    "propose",
]

DOOR_ZONE_M = 0.8
GAP_M = 0.3
GAP_SMALL_M = 0.2
GRID_M = 0.1
#: Twin groups per house (two same-category, same-mesh, same-colour goal-category objects).
TWIN_GROUPS = 2


def make_object(rng, category: str, color: str) -> dict:
    """A new object of ``category`` and ``color``: size, mesh scale, footprint (no pose yet).

    Introduced in notebook 05.
    """
    info = CATEGORIES[category]
    h = float(rng.uniform(*info["h"]))
    if info["kind"] == "box":
        sx, sz = float(rng.uniform(*info["sx"])), float(rng.uniform(*info["sz"]))
        fp, scale, mesh = [-sx / 2, sx / 2, -sz / 2, sz / 2], 1.0, None
    else:
        x0, x1, ymax, z0, z1 = MESH_EXTENTS[info["mesh"]]
        scale = h / ymax
        fp = [x0 * scale, x1 * scale, z0 * scale, z1 * scale]
        mesh = f"ball_{color}" if category == "ball" else info["mesh"]
    rgb = PALETTE[color]
    return dict(
        category=category,
        kind=info["kind"],
        mesh=mesh,
        size=[round_mm(fp[1] - fp[0]), round_mm(h), round_mm(fp[3] - fp[2])],
        scale=round_mm(scale) if info["kind"] == "box" else round(scale, 6),
        footprint=[round_mm(v) for v in fp],
        color=color,
        rgb=[round_mm(v) for v in rgb],
        support=None,
    )


def _colors(rng, category: str, m: int, used: set | None = None) -> list[str]:
    names = list(BALL_COLORS) if category == "ball" else sorted(PALETTE)
    fresh = [c for c in names if c not in (used or ())]
    names = fresh if len(fresh) >= m else names  # distinct colours while the palette lasts
    return [str(c) for c in rng.choice(names, size=m, replace=False)]


def object_requests(rng, n_rooms: int) -> list[tuple[str, str, int, int]]:
    """(category, colour, room, twin group or -1) of the objects to place.

    First :data:`TWIN_GROUPS` twin groups: a goal category with two instances of the same
    colour (the placement copies the first one's size, so they differ by pose and
    surroundings only), in different rooms where possible. Then same-category groups of
    distinct colours (goal categories first), then a weighted draw over all categories;
    desks first, then furniture, then small objects.

    Introduced in notebook 05.
    """
    cats = sorted(CATEGORIES)
    goal_cats = sorted(GOAL_CATEGORIES)
    n_target = int(round(n_rooms * rng.uniform(3.0, 4.5)))
    k_multi = min(1 + n_rooms // 3, 4)
    reqs, used = [], {}
    twin_cats = [str(c) for c in rng.choice(goal_cats, size=TWIN_GROUPS, replace=False)]
    for g, c in enumerate(twin_cats):
        col = _colors(rng, c, 1)[0]
        rooms = rng.permutation(n_rooms)
        for i in range(2):
            reqs.append((c, col, int(rooms[i % n_rooms]), g))
        used.setdefault(c, set()).add(col)
    rest = [c for c in goal_cats if c not in twin_cats]
    multi = [str(c) for c in rng.permutation(rest)[: max(1, k_multi - 1)]]
    multi += [str(c) for c in rng.choice([c for c in cats if c not in goal_cats], size=1)]
    for c in multi:
        m = 3 if rng.random() < 0.4 else 2
        rooms = rng.permutation(n_rooms)
        for i, col in enumerate(_colors(rng, c, m, used.get(c))):
            reqs.append((c, col, int(rooms[i % n_rooms]), -1))
            used.setdefault(c, set()).add(col)
    weights = np.array([CATEGORIES[c]["w"] for c in cats], dtype=float)
    while len(reqs) < n_target:
        c = str(cats[int(rng.choice(len(cats), p=weights / weights.sum()))])
        col = _colors(rng, c, 1, used.get(c))[0]
        used.setdefault(c, set()).add(col)
        reqs.append((c, col, int(rng.integers(n_rooms)), -1))
    rank = {"table": 0, "wall": 1, "furniture": 2, "small": 3}
    return sorted(reqs, key=lambda q: rank.get(q[0], rank[CATEGORIES[q[0]]["place"]]))


def _footprint_points(o: dict, step: float = 0.05) -> np.ndarray:
    x0, x1, z0, z1 = o["footprint"]
    xs = np.linspace(x0, x1, max(2, int(math.ceil((x1 - x0) / step)) + 1))
    zs = np.linspace(z0, z1, max(2, int(math.ceil((z1 - z0) / step)) + 1))
    lx, lz = (a.ravel() for a in np.meshgrid(xs, zs))
    return np.stack(object_to_world(o, lx, lz), 1)


class Placer:
    """Places objects one by one, keeping door zones clear and every door reachable.

    Introduced in notebook 05.
    """

    def __init__(self, spec: SceneSpec) -> None:
        self.spec = spec
        x0, x1, z0, z1 = spec.bounds()
        xs = x0 + (np.arange(int(math.ceil((x1 - x0) / GRID_M))) + 0.5) * GRID_M
        zs = z0 + (np.arange(int(math.ceil((z1 - z0) / GRID_M))) + 0.5) * GRID_M
        self.cells = np.stack(np.meshgrid(xs, zs), axis=-1)
        self.origin = np.array([x0, z0])
        self.free = spec.clearance(self.cells) >= WorldConfig.agent_radius_m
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
                self.anchors += [(d["at"] - 0.45, mid), (d["at"] + 0.45, mid)]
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
            (pts[:, 0] > room["min_x"] + m).all()
            and (pts[:, 0] < room["max_x"] - m).all()
            and (pts[:, 1] > room["min_z"] + m).all()
            and (pts[:, 1] < room["max_z"] - m).all()
        ):
            return False
        for z in self.zones:
            if (self.spec.object_distance(pts, z) <= 0.0).any():
                return False
        for p in self.spec.objects:
            if p["support"] is None and (self.spec.object_distance(pts, p) < gap).any():
                return False
        free = self.free & (self.spec.object_distance(self.cells, o) >= WorldConfig.agent_radius_m)
        if not self.connected(free):
            return False
        self.free = free
        return True


def propose(rng, o: dict, room: dict, against_wall: bool, back_to_wall: bool = False) -> None:
    """Draw a floor pose for ``o`` in ``room`` (against a wall, or anywhere and turned).

    ``back_to_wall`` turns the object's local -z side (its back) to the chosen wall.

    Introduced in notebook 05.
    """
    x0, x1, z0, z1 = o["footprint"]
    if against_wall:
        k = int(rng.integers(4))
        side = int(rng.integers(4))
        if back_to_wall:  # local -z maps to world (-sin yaw, -cos yaw)
            k = {0: 1, 1: 3, 2: 0, 3: 2}[side]
        yaw = k * math.pi / 2
        c, s = round(math.cos(yaw)), round(math.sin(yaw))
        xs = [c * a + s * b for a in (x0, x1) for b in (z0, z1)]
        zs = [-s * a + c * b for a in (x0, x1) for b in (z0, z1)]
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


def on_desk(rng, spec: SceneSpec, o: dict, room: dict) -> bool:
    """Put small object ``o`` on a free desk of ``room`` if one fits; False otherwise.

    Introduced in notebook 05.
    """
    used = {id(p["support"]) for p in spec.objects if p["support"] is not None}
    desks = [
        p
        for p in spec.objects
        if p["category"] == "table" and p["room"] == room["id"] and id(p) not in used
    ]
    if not desks:
        return False
    d = desks[int(rng.integers(len(desks)))]
    half = max(abs(v) for v in o["footprint"])
    _, _, dz0, dz1 = d["footprint"]
    dx0, dx1 = DESK_OPEN_X[0] * d["scale"], DESK_OPEN_X[1] * d["scale"]
    if dx1 - dx0 < 2 * half + 0.04 or dz1 - dz0 < 2 * half + 0.04:
        return False
    lx = rng.uniform(dx0 + half + 0.02, dx1 - half - 0.02)
    lz = rng.uniform(dz0 + half + 0.02, dz1 - half - 0.02)
    px, pz = object_to_world(d, lx, lz)
    o["position"] = [px, DESK_SURFACE_Y * d["scale"], pz]
    o["yaw_rad"] = float(rng.uniform(-math.pi, math.pi))
    o["support"] = d
    return True
