"""MiniWorld geometry of a scene spec: rooms with door openings, and box primitives.

Introduced in notebook 05.
"""

from __future__ import annotations

import os

import numpy as np

from t2nav.worlds.scene import object_parts

__all__ = ["build_rooms", "draw_box"]


def draw_box(o: dict, rgb=None) -> None:
    """Draw a box-kind object's parts (:func:`~t2nav.worlds.scene.object_parts`) in local
    coordinates; with ``rgb`` (3,) each part gets ``glColor3f(rgb x part shade)``.

    Introduced in notebook 05.
    """
    from miniworld.opengl import drawBox
    from pyglet import gl

    for x0, x1, y0, y1, z0, z1, shade in object_parts(o):
        if rgb is not None:
            gl.glColor3f(*(float(c) * shade for c in rgb))
        drawBox(x_min=x0, x_max=x1, y_min=y0, y_max=y1, z_min=z0, z_max=z1)


def build_rooms(spec) -> list:
    """MiniWorld ``Room`` s (static data generated) of ``spec``'s rooms and doors.

    Introduced in notebook 05.
    """
    from miniworld.miniworld import Room
    from miniworld.opengl import Texture
    from miniworld.utils import get_file_path

    by_id = {}
    rooms = []
    for r in spec.rooms:
        for name in (r["wall_tex"], r["floor_tex"], r.get("ceil_tex", "ceiling_tiles_1")):
            if name not in Texture.tex_paths:
                path = get_file_path("textures", name, "png")
                if not os.path.exists(path):
                    raise ValueError(
                        f"scene {spec.scene_id!r}: room {r['id']}: no texture {name!r}"
                    )
                Texture.tex_paths[name] = [path]
        outline = np.array(
            [
                [r["max_x"], r["max_z"]],
                [r["max_x"], r["min_z"]],
                [r["min_x"], r["min_z"]],
                [r["min_x"], r["max_z"]],
            ],
            dtype=float,
        )
        room = Room(
            outline,
            wall_height=spec.wall_height_m,
            floor_tex=r["floor_tex"],
            wall_tex=r["wall_tex"],
            ceil_tex=r.get("ceil_tex", "ceiling_tiles_1"),
        )
        by_id[r["id"]] = (room, r)
        rooms.append(room)
    for d in spec.doors:
        for rid in (d["room_a"], d["room_b"]):
            room, r = by_id[rid]
            if d["axis"] == "z":  # wall at x = at, outline edge 0 (max_x) or 2 (min_x)
                edge = 0 if abs(r["max_x"] - d["at"]) < 1e-6 else 2
                room.add_portal(edge, min_z=d["min"], max_z=d["max"], max_y=spec.door_height_m)
            else:  # wall at z = at, edge 1 (min_z) or 3 (max_z)
                edge = 1 if abs(r["min_z"] - d["at"]) < 1e-6 else 3
                room.add_portal(edge, min_x=d["min"], max_x=d["max"], max_y=spec.door_height_m)
    for room in rooms:
        room._gen_static_data(None, None)
    return rooms
