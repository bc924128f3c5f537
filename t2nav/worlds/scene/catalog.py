"""The catalogue of the embedded houses: object categories, meshes, colours, textures, sizes.

Version 2 (:data:`SCENE_VERSION`) adds household furniture built from box primitives (beds,
couches, TVs: :mod:`t2nav.worlds.scene.primitives`), restricts goals to
:data:`GOAL_CATEGORIES` (HM3D's InstanceImageNav goal categories) and tints ball meshes by
the palette like every other object. Version 3 keeps version 2's houses (the same layout for
the same seed) and changes only the goal images: GOAT-bench's InstanceImageNav rules, with pitch
(:mod:`t2nav.worlds.generate`).

Mesh extents are tabulated (:data:`MESH_EXTENTS`, as MiniWorld 2.1 centres the OBJ files) so
that generation does not need MiniWorld; a test checks the table against the files.

Introduced in notebook 05.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "BALL_COLORS",
    "CATEGORIES",
    "CEIL_TEXTURES",
    "DESK_OPEN_X",
    "DESK_SURFACE_Y",
    "DOOR_HEIGHT_M",
    "FLOOR_TEXTURES",
    "GOAL_CATEGORIES",
    "MESH_EXTENTS",
    "PALETTE",
    "ROOM_NAMES",
    "SCENE_VERSION",
    "WALL_HEIGHT_M",
    "WALL_TEXTURES",
    "round_mm",
]

SCENE_VERSION = 3

#: Local extents ``(xmin, xmax, ymax, zmin, zmax)`` of MiniWorld 2.1's OBJ meshes after its
#: own centring (``ObjMesh``: y from 0, x/z about the centre of min and a face-wise max).
MESH_EXTENTS: dict[str, tuple[float, float, float, float, float]] = {
    "office_chair": (-14.3288, 14.5444, 47.3146, -13.73, 13.73),
    "office_desk": (-33.458, 33.458, 63.6329, -16.4513, 16.4513),
    "barrel": (-0.3054, 0.3054, 0.8823, -0.3054, 0.3054),
    "cone": (-10.0, 10.0, 31.5229, -10.0, 10.0),
    "duckie": (-0.8245, 0.8303, 1.5184, -0.5622, 0.5881),
    "potion": (-0.64, 0.64, 2.5138, -0.64, 0.64),
    "medkit": (-28.1319, 28.1319, 51.0648, -15.6242, 15.6242),
    "ball": (-1.2846, 1.2846, 2.5644, -1.2835, 1.285),
    "tree": (-13.9906, 13.9906, 26.5417, -10.4009, 10.4009),
}

#: The office desk's work surface in mesh units: height and the open x range (a shelf unit
#: stands on x < -17.0 up to the full height). At 1.5 m total height the surface is at 0.75 m.
DESK_SURFACE_Y = 31.9
DESK_OPEN_X = (-16.9986, 33.458)

#: Object categories: kind ("mesh" or "box": box primitives, one box or the parts of
#: :func:`~t2nav.worlds.scene.primitives.object_parts`), mesh name, height range (m),
#: placement ("furniture" against walls or free, "wall" always against a wall with its back
#: to it, "small" on the floor or on a desk), sampling weight, and for boxes the footprint
#: width (x) and depth (z) ranges in m.
CATEGORIES: dict[str, dict[str, Any]] = {
    "chair": dict(kind="mesh", mesh="office_chair", h=(0.85, 1.05), place="furniture", w=3),
    "table": dict(kind="mesh", mesh="office_desk", h=(1.40, 1.60), place="furniture", w=2),
    "bed": dict(
        kind="box", mesh=None, h=(0.90, 1.10), place="wall", w=1, sx=(1.20, 1.60), sz=(1.90, 2.10)
    ),
    "couch": dict(
        kind="box", mesh=None, h=(0.75, 0.90), place="wall", w=2, sx=(1.50, 2.10), sz=(0.80, 0.95)
    ),
    "tv": dict(
        kind="box", mesh=None, h=(1.05, 1.30), place="wall", w=2, sx=(0.90, 1.30), sz=(0.35, 0.45)
    ),
    "barrel": dict(kind="mesh", mesh="barrel", h=(0.70, 0.95), place="furniture", w=2),
    "plant": dict(kind="mesh", mesh="tree", h=(0.60, 1.00), place="furniture", w=2),
    "box": dict(
        kind="box",
        mesh=None,
        h=(0.30, 0.70),
        place="furniture",
        w=3,
        sx=(0.35, 0.70),
        sz=(0.35, 0.70),
    ),
    "cone": dict(kind="mesh", mesh="cone", h=(0.45, 0.70), place="small", w=2),
    "duckie": dict(kind="mesh", mesh="duckie", h=(0.30, 0.45), place="small", w=2),
    "potion": dict(kind="mesh", mesh="potion", h=(0.30, 0.45), place="small", w=2),
    "medkit": dict(kind="mesh", mesh="medkit", h=(0.25, 0.35), place="small", w=2),
    "ball": dict(kind="mesh", mesh="ball", h=(0.25, 0.50), place="small", w=3),
}

#: Goal categories (HM3D InstanceImageNav's six: chair, table, bed, couch, tv, plant); the
#: other categories are distractors and clutter.
GOAL_CATEGORIES = ("bed", "chair", "couch", "plant", "table", "tv")

#: Colour names and the RGB tint (multiplied into grey-scale mesh colours and textures, used
#: as box colour: every object renders in this colour, see
#: :mod:`t2nav.worlds.minihouse.render`).
PALETTE: dict[str, tuple[float, float, float]] = {
    "white": (1.0, 1.0, 1.0),
    "red": (1.0, 0.25, 0.2),
    "green": (0.3, 0.85, 0.3),
    "blue": (0.3, 0.45, 1.0),
    "yellow": (1.0, 0.9, 0.2),
    "purple": (0.6, 0.3, 0.8),
    "orange": (1.0, 0.55, 0.15),
    "grey": (0.55, 0.55, 0.55),
    "cyan": (0.2, 0.8, 0.85),
}
#: Ball meshes exist in these colours only (``ball_<colour>.obj``).
BALL_COLORS = ("blue", "green", "grey", "purple", "red", "yellow")

WALL_TEXTURES = (
    "drywall_1",
    "stucco_1",
    "brick_wall_1",
    "concrete_1",
    "concrete_3",
    "cinder_blocks_1",
    "marble_2",
    "wood_2",
    "white_1",
    "concrete_tiles_1",
    "cardboard_1",
    "concrete_4",
)
FLOOR_TEXTURES = (
    "floor_tiles_bw_1",
    "floor_tiles_white",
    "wood_planks_1",
    "wood_1",
    "marble_1",
    "concrete_2",
    "asphalt_1",
    "cardboard_3",
    "metal_grill_1",
    "cardboard_4",
)
CEIL_TEXTURES = ("ceiling_tiles_1", "ceiling_tile_noborder_1", "white_1", "concrete_tiles_1")
ROOM_NAMES = ("living room", "kitchen", "bedroom", "office", "dining room", "study", "hall", "bath")

WALL_HEIGHT_M = 2.7
DOOR_HEIGHT_M = 2.1


def round_mm(x: float) -> float:
    """``x`` rounded to 0.1 mm, -0.0 as 0.0 (a spec equals its JSON round trip).

    Introduced in notebook 05.
    """
    v = round(float(x), 4)
    return 0.0 if v == 0.0 else v
