"""The worlds (simulator backends) of :mod:`t2nav.core.registry`, by name.

Each name maps to the backend's World class, imported only when looked up. The evaluation
builds its worlds through ``lookup("world", name)`` (:mod:`t2nav.evaluation.runs.worlds`).

Introduced in notebook 05.
"""

from __future__ import annotations

from t2nav.core.registry import register

register("world", "minihouse", "t2nav.worlds.minihouse:MiniHouseWorld", owner=__name__)
register("world", "mesh", "t2nav.worlds.mesh:MeshWorld", owner=__name__)
register("world", "habitat", "t2nav.worlds.habitat:HabitatWorld", owner=__name__)
register("world", "toy", "t2nav.worlds.toyworld:ToyWorld", owner=__name__)
