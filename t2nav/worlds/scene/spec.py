"""The scene spec of an embedded house: a JSON-serialisable floor plan with objects.

A :class:`SceneSpec` is everything needed to rebuild a house without rerunning the generator
(see :mod:`t2nav.worlds.scene` for frames, units and the generator's choices): rectangular
rooms, doorways between rooms and objects. Validation errors name the source and the field.

Introduced in notebook 05.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from t2nav.worlds.config import WorldConfig
from t2nav.worlds.scene.catalog import DOOR_HEIGHT_M, SCENE_VERSION, WALL_HEIGHT_M
from t2nav.worlds.scene.geometry import SceneGeometry, object_distance, wall_segments
from t2nav.worlds.scene.validate import validate_spec

__all__ = ["SceneSpec"]


@dataclass
class SceneSpec:
    """A house: rooms, doors and objects (see the module docstring for frames and units).

    Attributes
    ----------
    scene_id : str
    seed : int, generator seed (-1 for hand-made specs)
    version : int, :data:`SCENE_VERSION`
    rooms : list of dict ``id, name, min_x, max_x, min_z, max_z, wall_tex, floor_tex, ceil_tex``
    doors : list of dict ``room_a, room_b, axis, at, min, max``: the opening lies on the line
        ``{other axis} = at`` and spans ``[min, max]`` along ``axis`` ("x" or "z"), in metres
    objects : list of dict ``id`` (>= 1), ``category``, ``kind`` ("mesh"/"box"), ``mesh``,
        ``position`` [x, y, z], ``yaw_rad``, ``size`` [sx, sy, sz], ``scale``, ``footprint``
        [xmin, xmax, zmin, zmax] (local), ``color``, ``rgb``, ``room``, ``support`` (id or None)
    wall_height_m, door_height_m : float

    Introduced in notebook 05.
    """

    scene_id: str
    seed: int = -1
    version: int = SCENE_VERSION
    rooms: list[dict] = field(default_factory=list)
    doors: list[dict] = field(default_factory=list)
    objects: list[dict] = field(default_factory=list)
    wall_height_m: float = WALL_HEIGHT_M
    door_height_m: float = DOOR_HEIGHT_M

    def __post_init__(self) -> None:
        self._cache: dict = {}

    # --- serialisation ---------------------------------------------------------------------
    def to_dict(self) -> dict:
        """Plain JSON-able dict."""
        keys = ("scene_id", "seed", "version", "wall_height_m", "door_height_m")
        d = {k: getattr(self, k) for k in keys}
        d.update(rooms=self.rooms, doors=self.doors, objects=self.objects)
        return json.loads(json.dumps(d))

    @classmethod
    def from_dict(cls, d: dict, source: str = "scene spec") -> SceneSpec:
        """Build and validate a spec; errors name ``source`` and the field."""
        if not isinstance(d, dict):
            raise ValueError(f"{source}: expected an object, got {type(d).__name__}")
        for k in ("scene_id", "rooms", "doors", "objects"):
            if k not in d:
                raise ValueError(f"{source}: missing field {k!r}")
        spec = cls(
            scene_id=str(d["scene_id"]),
            seed=int(d.get("seed", -1)),
            version=int(d.get("version", SCENE_VERSION)),
            rooms=[dict(r) for r in d["rooms"]],
            doors=[dict(x) for x in d["doors"]],
            objects=[dict(o) for o in d["objects"]],
            wall_height_m=float(d.get("wall_height_m", WALL_HEIGHT_M)),
            door_height_m=float(d.get("door_height_m", DOOR_HEIGHT_M)),
        )
        spec.validate(source)
        return spec

    def validate(self, source: str = "scene spec") -> None:
        """Raise ValueError naming ``source``, the item and the field of the first problem
        (:func:`t2nav.worlds.scene.validate.validate_spec`)."""
        validate_spec(self, source)

    def save(self, path: str | Path) -> Path:
        """Write the spec as JSON (sorted keys, 1-space indent); returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_dict(), sort_keys=True, indent=1) + "\n")
        return path

    @classmethod
    def load(cls, path: str | Path) -> SceneSpec:
        """Read a spec written by :meth:`save`."""
        path = Path(path)
        try:
            d = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"{path}: cannot read scene spec ({exc})") from exc
        return cls.from_dict(d, source=str(path))

    # --- geometry --------------------------------------------------------------------------
    def bounds(self) -> tuple[float, float, float, float]:
        """``(min_x, max_x, min_z, max_z)`` of the house in metres."""
        return (
            min(r["min_x"] for r in self.rooms),
            max(r["max_x"] for r in self.rooms),
            min(r["min_z"] for r in self.rooms),
            max(r["max_z"] for r in self.rooms),
        )

    def object(self, object_id: int) -> dict:
        """The object dict with ``id == object_id``."""
        for o in self.objects:
            if o["id"] == int(object_id):
                return o
        raise ValueError(f"object_id {object_id!r} not in scene {self.scene_id!r}")

    def wall_segments(self) -> np.ndarray:
        """(n, 2, 2) float wall segments ``[[x0, z0], [x1, z1]]`` at floor level (m).

        Room outlines with the door openings cut out; shared walls appear once per room.
        """
        if "segs" not in self._cache:
            self._cache["segs"] = wall_segments(self.rooms, self.doors)
        return self._cache["segs"]

    def object_distance(self, xz: np.ndarray, obj: dict) -> np.ndarray:
        """Distance (m) from points ``xz`` (..., 2) to ``obj``'s footprint rectangle."""
        return object_distance(xz, obj)

    def inside(self, xz: np.ndarray) -> np.ndarray:
        """Bool (...,): points inside some room (walls included)."""
        xz = np.asarray(xz, dtype=float)
        out = np.zeros(xz.shape[:-1], dtype=bool)
        for r in self.rooms:
            out |= (
                (xz[..., 0] >= r["min_x"])
                & (xz[..., 0] <= r["max_x"])
                & (xz[..., 1] >= r["min_z"])
                & (xz[..., 1] <= r["max_z"])
            )
        return out

    def geometry(self) -> SceneGeometry:
        """The spec's :class:`SceneGeometry` (built once)."""
        if "geom" not in self._cache:
            self._cache["geom"] = SceneGeometry(self)
        return self._cache["geom"]

    def clearance(self, xz: np.ndarray) -> np.ndarray:
        """Distance (m) from points ``xz`` (..., 2) to the nearest wall or object footprint
        (objects resting on another object are ignored); 0 outside the house."""
        xz = np.asarray(xz, dtype=float)
        flat = xz.reshape(-1, 2)
        out = np.empty(len(flat))
        for i in range(0, len(flat), 8192):
            out[i : i + 8192] = self.geometry().clearance(flat[i : i + 8192])
        return out.reshape(xz.shape[:-1])

    def collides(self, xz, radius_m: float) -> bool:
        """True if a disk of ``radius_m`` at ``xz`` (2,) touches a wall or object or leaves
        the house. The motion model of :class:`~t2nav.worlds.minihouse.MiniHouseWorld`."""
        return bool(self.geometry().clearance(np.asarray(xz, dtype=float)[None])[0] < radius_m)

    def free_space(
        self,
        cell_m: float = WorldConfig.geodesic_cell_m,
        agent_radius_m: float = WorldConfig.agent_radius_m,
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """Navigable cells: centres whose agent disk touches no wall or object.

        Returns
        -------
        free : (H, W) bool, ``free[row, col]``, row along z and col along x
        origin_xz : (2,) float, (min_x, min_z) of the house; the centre of cell (row, col) is
            ``origin_xz + (col + 0.5, row + 0.5) * cell_m`` as (x, z)
        cell_m : float
        """
        if not cell_m > 0 or not agent_radius_m >= 0:
            raise ValueError(f"free_space: cell_m={cell_m!r}, agent_radius_m={agent_radius_m!r}")
        key = ("free", float(cell_m), float(agent_radius_m))
        if key not in self._cache:
            x0, x1, z0, z1 = self.bounds()
            w = int(math.ceil((x1 - x0) / cell_m - 1e-9))
            h = int(math.ceil((z1 - z0) / cell_m - 1e-9))
            xs = x0 + (np.arange(w) + 0.5) * cell_m
            zs = z0 + (np.arange(h) + 0.5) * cell_m
            xz = np.stack(np.meshgrid(xs, zs), axis=-1)
            free = self.clearance(xz) >= agent_radius_m
            self._cache[key] = (free, np.array([x0, z0], dtype=float), float(cell_m))
        free, origin, cell = self._cache[key]
        return free.copy(), origin.copy(), cell

    def navigable(self, xyz, agent_radius_m: float = WorldConfig.agent_radius_m) -> bool:
        """True if the agent (radius ``agent_radius_m``) can stand at ``xyz`` (3,) m."""
        p = np.asarray(xyz, dtype=float)
        return not self.collides((p[0], p[2]), agent_radius_m)

    def room_of(self, xz) -> int | None:
        """Id of the room containing ``xz`` (2,), or None."""
        for r in self.rooms:
            if r["min_x"] <= xz[0] <= r["max_x"] and r["min_z"] <= xz[1] <= r["max_z"]:
                return r["id"]
        return None

    def categories(self) -> dict[str, list[int]]:
        """Category -> sorted object ids."""
        out: dict[str, list[int]] = {}
        for o in self.objects:
            out.setdefault(o["category"], []).append(o["id"])
        return {k: sorted(v) for k, v in sorted(out.items())}
