"""Scene geometry: object frames, wall segments and vectorised clearance to walls and objects.

An object's ``yaw_rad`` is a right-handed rotation about +y (OpenGL's ``glRotatef(deg, 0, 1,
0)``): local ``(x, z)`` maps to world ``(c x + s z, -s x + c z)`` plus its position.

Introduced in notebook 05.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "SceneGeometry",
    "box_corners",
    "object_distance",
    "object_to_world",
    "wall_segments",
]


def object_to_world(obj: dict, lx, lz):
    """World ``(x, z)`` in m of local object coordinates ``lx``, ``lz`` (floats or arrays).

    Introduced in notebook 05.
    """
    c, s = math.cos(obj["yaw_rad"]), math.sin(obj["yaw_rad"])
    return c * lx + s * lz + obj["position"][0], -s * lx + c * lz + obj["position"][2]


def box_corners(obj: dict) -> np.ndarray:
    """(8, 3) world corners in m of an object's 3-D box (footprint x height).

    Introduced in notebook 05.
    """
    x0, x1, z0, z1 = obj["footprint"]
    py = obj["position"][1]
    out = []
    for lx in (x0, x1):
        for lz in (z0, z1):
            x, z = object_to_world(obj, lx, lz)
            for y in (py, py + obj["size"][1]):
                out.append((x, y, z))
    return np.array(out)


def object_distance(xz: np.ndarray, obj: dict) -> np.ndarray:
    """Distance (m) from points ``xz`` (..., 2) to ``obj``'s footprint rectangle.

    Introduced in notebook 05.
    """
    xz = np.asarray(xz, dtype=float)
    c, s = math.cos(obj["yaw_rad"]), math.sin(obj["yaw_rad"])
    dx = xz[..., 0] - obj["position"][0]
    dz = xz[..., 1] - obj["position"][2]
    lx, lz = c * dx - s * dz, s * dx + c * dz
    x0, x1, z0, z1 = obj["footprint"]
    ex = np.maximum(np.maximum(x0 - lx, lx - x1), 0.0)
    ez = np.maximum(np.maximum(z0 - lz, lz - z1), 0.0)
    return np.hypot(ex, ez)


class SceneGeometry:
    """Walls, room boxes and floor-standing footprints as arrays, for vectorised clearance.

    Introduced in notebook 05.
    """

    def __init__(self, spec) -> None:
        segs = spec.wall_segments()
        self.a = segs[:, 0]
        self.ab = segs[:, 1] - segs[:, 0]
        self.ab2 = np.maximum((self.ab**2).sum(-1), 1e-12)
        self.rooms = np.array(
            [[r["min_x"], r["max_x"], r["min_z"], r["max_z"]] for r in spec.rooms], dtype=float
        )
        objs = [o for o in spec.objects if o.get("support") is None]
        self.op = np.array([[o["position"][0], o["position"][2]] for o in objs]).reshape(-1, 2)
        self.cs = np.array([[math.cos(o["yaw_rad"]), math.sin(o["yaw_rad"])] for o in objs])
        self.cs = self.cs.reshape(-1, 2)
        self.fp = np.array([o["footprint"] for o in objs], dtype=float).reshape(-1, 4)

    def clearance(self, xz: np.ndarray) -> np.ndarray:
        """(n,) distances for points (n, 2)."""
        rel = xz[:, None, :] - self.a[None]
        t = np.clip((rel * self.ab[None]).sum(-1) / self.ab2[None], 0.0, 1.0)
        d = np.linalg.norm(rel - t[..., None] * self.ab[None], axis=-1).min(axis=1)
        if len(self.op):
            dx = xz[:, None, 0] - self.op[None, :, 0]
            dz = xz[:, None, 1] - self.op[None, :, 1]
            c, s = self.cs[None, :, 0], self.cs[None, :, 1]
            lx, lz = c * dx - s * dz, s * dx + c * dz
            ex = np.maximum(np.maximum(self.fp[None, :, 0] - lx, lx - self.fp[None, :, 1]), 0.0)
            ez = np.maximum(np.maximum(self.fp[None, :, 2] - lz, lz - self.fp[None, :, 3]), 0.0)
            d = np.minimum(d, np.hypot(ex, ez).min(axis=1))
        r = self.rooms
        inside = (
            (xz[:, None, 0] >= r[None, :, 0])
            & (xz[:, None, 0] <= r[None, :, 1])
            & (xz[:, None, 1] >= r[None, :, 2])
            & (xz[:, None, 1] <= r[None, :, 3])
        ).any(axis=1)
        return np.where(inside, d, 0.0)


def wall_segments(rooms: list[dict], doors: list[dict]) -> np.ndarray:
    """(n, 2, 2) wall segments ``[[x0, z0], [x1, z1]]`` (m) of room outlines minus doors.

    Introduced in notebook 05.
    """
    segs = []
    for r in rooms:
        x0, x1, z0, z1 = r["min_x"], r["max_x"], r["min_z"], r["max_z"]
        # (axis along which the wall runs, fixed coordinate, lo, hi)
        for axis, at, lo, hi in (
            ("z", x0, z0, z1),
            ("z", x1, z0, z1),
            ("x", z0, x0, x1),
            ("x", z1, x0, x1),
        ):
            cuts = sorted(
                (d["min"], d["max"])
                for d in doors
                if d["axis"] == axis
                and abs(d["at"] - at) < 1e-6
                and r["id"] in (d["room_a"], d["room_b"])
            )
            pieces, cur = [], lo
            for a, b in cuts:
                if a > cur:
                    pieces.append((cur, a))
                cur = max(cur, b)
            if hi > cur:
                pieces.append((cur, hi))
            for a, b in pieces:
                if axis == "z":
                    segs.append([[at, a], [at, b]])
                else:
                    segs.append([[a, at], [b, at]])
    return np.array(segs, dtype=float).reshape(-1, 2, 2)
