"""Field-by-field validation of a scene spec (the counterpart of the episode files' checks).

:func:`validate_spec` checks every field a World or the generator reads, before any geometry
is built, and raises ``ValueError("<source>: <item>: field '<name>' ...: got <value>")`` for
the first problem: a missing field, a non-number or non-finite number (JSON's ``NaN`` and
``Infinity`` parse), a wrong length, an empty extent, a door or object naming an unknown
room, a repeated id. So a NaN object position fails as
``"<file>: objects[3]: field 'position' must hold 3 finite numbers, got [nan, 0.0, 1.0]"``
instead of surfacing later as "free has no navigable cell".

Introduced in notebook 05.
"""

from __future__ import annotations

import math
from numbers import Real
from typing import Any

from t2nav.worlds.scene.catalog import SCENE_VERSION

__all__ = ["validate_spec"]


def _finite(v: Any) -> bool:
    return isinstance(v, Real) and not isinstance(v, bool) and math.isfinite(float(v))


def _numbers(where: str, d: dict, key: str, n: int | None = None, positive: bool = False):
    v = d[key]
    seq = v if n is not None else [v]
    ok = isinstance(seq, (list, tuple)) and (n is None or len(seq) == n)
    ok = ok and all(_finite(x) and (not positive or float(x) > 0) for x in seq)
    if not ok:
        what = (f"{n} finite numbers" if n is not None else "a finite number") + (
            " > 0" if positive else ""
        )
        verb = "hold" if n is not None else "be"
        raise ValueError(f"{where}: field {key!r} must {verb} {what}, got {v!r}")


def _require(where: str, d: Any, keys: tuple) -> None:
    if not isinstance(d, dict):
        raise ValueError(f"{where}: expected an object, got {type(d).__name__}")
    for k in keys:
        if k not in d:
            raise ValueError(f"{where}: missing field {k!r}")


def _rooms(source: str, rooms: list) -> set:
    if not rooms:
        raise ValueError(f"{source}: field 'rooms' is empty")
    ids: set = set()
    for i, r in enumerate(rooms):
        where = f"{source}: rooms[{i}]"
        _require(where, r, ("id", "min_x", "max_x", "min_z", "max_z", "wall_tex", "floor_tex"))
        for k in ("min_x", "max_x", "min_z", "max_z"):
            _numbers(where, r, k)
        if not (r["max_x"] > r["min_x"] and r["max_z"] > r["min_z"]):
            raise ValueError(
                f"{where}: empty extent x [{r['min_x']}, {r['max_x']}], "
                f"z [{r['min_z']}, {r['max_z']}]"
            )
        if r["id"] in ids:
            raise ValueError(f"{where}: field 'id' {r['id']!r} repeats an earlier room")
        ids.add(r["id"])
    return ids


def _doors(source: str, doors: list, room_ids: set) -> None:
    for i, dr in enumerate(doors):
        where = f"{source}: doors[{i}]"
        _require(where, dr, ("room_a", "room_b", "axis", "at", "min", "max"))
        for k in ("at", "min", "max"):
            _numbers(where, dr, k)
        if dr["axis"] not in ("x", "z"):
            raise ValueError(f"{where}: field 'axis' must be 'x' or 'z', got {dr['axis']!r}")
        if not dr["max"] > dr["min"]:
            raise ValueError(f"{where}: empty opening [{dr['min']}, {dr['max']}]")
        for k in ("room_a", "room_b"):
            if dr[k] not in room_ids:
                raise ValueError(f"{where}: field {k!r} = {dr[k]!r} is not a room id")


def _objects(source: str, objects: list, room_ids: set) -> None:
    ids: set = set()
    for i, o in enumerate(objects):
        where = f"{source}: objects[{i}]"
        _require(where, o, ("id", "category", "kind", "position", "yaw_rad", "size", "footprint"))
        oid = o["id"]
        if not isinstance(oid, int) or isinstance(oid, bool) or oid < 1 or oid in ids:
            raise ValueError(f"{where}: field 'id' must be a unique int >= 1, got {oid!r}")
        ids.add(oid)
        if not isinstance(o["category"], str) or not o["category"].strip():
            raise ValueError(
                f"{where}: field 'category' must be a non-empty string, got {o['category']!r}"
            )
        if o["kind"] not in ("mesh", "box"):
            raise ValueError(f"{where}: field 'kind' must be 'mesh' or 'box', got {o['kind']!r}")
        if o["kind"] == "mesh" and not (isinstance(o.get("mesh"), str) and o["mesh"]):
            raise ValueError(f"{where}: field 'mesh' must name a mesh, got {o.get('mesh')!r}")
        _numbers(where, o, "position", 3)
        _numbers(where, o, "yaw_rad")
        _numbers(where, o, "size", 3, positive=True)
        _numbers(where, o, "footprint", 4)
        x0, x1, z0, z1 = o["footprint"]
        if not (x1 > x0 and z1 > z0):
            raise ValueError(f"{where}: field 'footprint' is empty, got {o['footprint']!r}")
        if "scale" in o:
            _numbers(where, o, "scale", positive=True)
        if "rgb" in o:
            _numbers(where, o, "rgb", 3)
        if o.get("room", -1) not in room_ids | {-1, None}:
            raise ValueError(f"{where}: field 'room' = {o['room']!r} is not a room id")


def validate_spec(spec, source: str = "scene spec") -> None:
    """Raise ValueError naming ``source``, the item and the field of a spec's first problem.

    Parameters
    ----------
    spec : :class:`~t2nav.worlds.scene.SceneSpec`
    source : the file (or other origin) named in the message

    Introduced in notebook 05.
    """
    if spec.version != SCENE_VERSION:
        raise ValueError(f"{source}: field 'version' is {spec.version}, need {SCENE_VERSION}")
    for k in ("wall_height_m", "door_height_m"):
        v = getattr(spec, k)
        if not (_finite(v) and v > 0):
            raise ValueError(f"{source}: field {k!r} must be a finite number > 0, got {v!r}")
    room_ids = _rooms(source, spec.rooms)
    _doors(source, spec.doors, room_ids)
    _objects(source, spec.objects, room_ids)
