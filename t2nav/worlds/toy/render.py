"""The toy world's renderer: one ray per image column through a wall grid and cylinders.

Each pixel gets the first surface its elevation meets (object, wall, floor or ceiling), giving
RGB, metric depth along the optical axis and an exact id image at any size and HFOV, in a few
milliseconds at 160 x 120.

Introduced in notebook 05.
"""

from __future__ import annotations

import numpy as np

from t2nav.core.frames import intrinsics_for

__all__ = ["WALL_H", "raycast"]

#: Wall height in metres.
WALL_H = 2.5


def raycast(walls, objects, cell_m, cfg, x, y, yaw, width=None, height=None, hfov=None):
    """Render a plan pose: (rgb (H, W, 3) uint8, depth (H, W) float32 m, ids (H, W) int32).

    ``walls`` is the (rows, cols) bool wall grid of ``cell_m`` cells (row = y, col = x),
    ``objects`` the :class:`~t2nav.worlds.toy.world.ToyObject` cylinders, ``cfg`` the
    :class:`~t2nav.worlds.config.WorldConfig`; ``(x, y, yaw)`` is the camera's plan pose (m,
    m, rad counter-clockwise from +x); ``width``, ``height`` (px) and ``hfov`` (deg) default
    to the config's.

    Introduced in notebook 05.
    """
    W = int(width or cfg.width_px)
    H = int(height or cfg.height_px)
    f = intrinsics_for(H, W, hfov or cfg.hfov_deg)[0, 0]
    u = np.arange(W)
    lat = (u - (W - 1) / 2.0) / f  # right per unit forward
    ang = yaw - np.arctan(lat)
    dx, dy = np.cos(ang), np.sin(ang)
    s_u = np.sqrt(1.0 + lat**2)  # horizontal distance per unit forward
    # walls: march
    ts = np.arange(0.02, cfg.depth_max_m, 0.02)
    px = x + dx[:, None] * ts[None, :]
    py = y + dy[:, None] * ts[None, :]
    col = np.floor(px / cell_m).astype(int)
    row = np.floor(py / cell_m).astype(int)
    inside = (row >= 0) & (row < walls.shape[0]) & (col >= 0) & (col < walls.shape[1])
    hit = ~inside
    hit[inside] = walls[row[inside], col[inside]]
    first = np.where(hit.any(axis=1), hit.argmax(axis=1), len(ts) - 1)
    r_wall = ts[first]
    # objects: ray-circle intersections per column
    n = len(objects)
    r_obj = np.full((n, W), np.inf)
    for k, o in enumerate(objects):
        ox, oy = o.xy[0] - x, o.xy[1] - y
        b = ox * dx + oy * dy
        c = ox * ox + oy * oy - o.radius**2
        disc = b * b - c
        ok = disc >= 0
        t = np.where(ok, b - np.sqrt(np.maximum(disc, 0)), np.inf)
        t = np.where(t > 0.01, t, np.inf)
        r_obj[k] = t
    v = np.arange(H)
    e = -(v - (H - 1) / 2.0) / f  # height gain per unit forward
    cam = cfg.camera_height_m
    depth = np.zeros((H, W), np.float32)
    ids = np.zeros((H, W), np.int32)
    rgb = np.zeros((H, W, 3), np.uint8)
    # background: wall / floor / ceiling
    fwd_wall = r_wall / s_u
    h_wall = cam + e[:, None] * fwd_wall[None, :]
    with np.errstate(divide="ignore"):
        fwd_floor = np.where(e < 0, cam / -e, np.inf)[:, None] * np.ones((1, W))
        fwd_ceil = np.where(e > 0, (WALL_H - cam) / e, np.inf)[:, None] * np.ones((1, W))
    is_wall = (h_wall >= 0) & (h_wall <= WALL_H)
    d_bg = np.where(is_wall, fwd_wall[None, :], np.minimum(fwd_floor, fwd_ceil))
    depth[:] = d_bg
    stripe = ((np.floor((x + dx * r_wall) * 4) + np.floor((y + dy * r_wall) * 4)) % 2)[None, :]
    wall_col = np.where(stripe > 0, 185, 160).astype(np.uint8)
    rgb[..., 0] = np.where(is_wall, wall_col, np.where(fwd_floor < fwd_ceil, 120, 220))
    rgb[..., 1] = np.where(is_wall, wall_col, np.where(fwd_floor < fwd_ceil, 90, 220))
    rgb[..., 2] = np.where(is_wall, wall_col - 10, np.where(fwd_floor < fwd_ceil, 60, 225))
    # objects, far to near so nearer ones overwrite
    order = np.argsort(-np.where(np.isfinite(r_obj), r_obj, 1e9).min(axis=1)) if n else []
    for k in order:
        o = objects[k]
        fwd = r_obj[k] / s_u
        hh = cam + e[:, None] * fwd[None, :]
        m = (hh >= 0) & (hh <= o.height) & np.isfinite(fwd)[None, :] & (fwd[None, :] < depth)
        depth[m] = np.broadcast_to(fwd[None, :], (H, W))[m]
        ids[m] = o.oid
        shade = np.clip(1.0 - 0.04 * np.broadcast_to(fwd[None, :], (H, W))[m], 0.5, 1.0)
        rgb[m] = (np.array(o.color)[None, :] * shade[:, None]).astype(np.uint8)
    depth = np.where(depth > cfg.depth_max_m, 0.0, depth).astype(np.float32)
    return rgb, depth, ids
