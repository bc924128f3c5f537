"""Worlds: one environment interface, three backends (embedded MiniWorld houses, habitat-sim,
a ray-cast toy world for tests).

Modules: ``config`` (:class:`WorldConfig`), ``episodes`` (habitat-lab's InstanceImageNav
format), ``scene`` (house specs and their generator), ``generate`` (episode splits),
``minihouse`` (:class:`MiniHouseWorld`), ``habitat`` (:class:`HabitatWorld`), ``toyworld``,
``geodesic`` (geodesic distances) and ``topdown`` (top-down maps). Importing this package never
loads pyglet, MiniWorld or habitat-sim: they are imported when a world first renders.

Introduced in notebook 05.
"""

from __future__ import annotations

from t2nav.core.contracts import Action, GoalImage, Observation, World
from t2nav.worlds import components  # noqa: F401  (registers the worlds by name)
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.habitat import HabitatWorld
from t2nav.worlds.minihouse import MiniHouseWorld
from t2nav.worlds.scene import SceneSpec, generate_scene, load_scene

__all__ = [
    "Action",
    "GoalImage",
    "HabitatWorld",
    "MiniHouseWorld",
    "Observation",
    "SceneSpec",
    "World",
    "WorldConfig",
    "generate_scene",
    "load_scene",
]
