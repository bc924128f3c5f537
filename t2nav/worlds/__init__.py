"""Worlds: one environment interface, four backends, and what they share.

Backends (one subpackage each, registered by name in :mod:`t2nav.worlds.components`):

- ``minihouse``: :class:`MiniHouseWorld`, the embedded MiniWorld houses (the shipped results);
- ``mesh``: :class:`MeshWorld`, HM3D-style GLB scenes rendered with moderngl, no habitat-sim
  (the embedded houses exported by ``t2nav worlds export``, or HM3D-format files);
- ``habitat``: :class:`HabitatWorld`, habitat-sim on HM3D;
- ``toy``: :class:`~t2nav.worlds.toy.ToyWorld`, a ray-cast world for tests.

Shared modules: ``config`` (:class:`WorldConfig` and the embodiment profiles), ``episodes``
(habitat-lab's InstanceImageNav format), ``scene`` (house specs and their generator),
``generate`` (episode splits), ``geodesic`` (geodesic distances), ``motion`` (the disk agent's
collisions and sliding) and ``planar`` (its pose and actions), both shared by MiniHouseWorld
and MeshWorld, ``topdown`` (top-down maps) and ``cli`` (``t2nav episodes``, ``t2nav worlds``).
Importing this package never loads pyglet, MiniWorld, moderngl or habitat-sim: they are
imported when a world first renders.

Introduced in notebook 05.
"""

from __future__ import annotations

from t2nav.core.contracts import (
    Action,
    GoalImage,
    Observation,
    Truth,
    World,
    WorldGoal,
    WorldObservation,
)
from t2nav.worlds import components  # noqa: F401  (registers the world backends)
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.habitat import HabitatWorld
from t2nav.worlds.mesh import MeshWorld
from t2nav.worlds.minihouse import MiniHouseWorld
from t2nav.worlds.scene import SceneSpec, generate_scene, load_scene

__all__ = [
    "Action",
    "GoalImage",
    "HabitatWorld",
    "MeshWorld",
    "MiniHouseWorld",
    "Observation",
    "SceneSpec",
    "Truth",
    "World",
    "WorldConfig",
    "WorldGoal",
    "WorldObservation",
    "generate_scene",
    "load_scene",
]
