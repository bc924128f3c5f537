"""The world backends, registered by name in :mod:`t2nav.core.registry` (kind ``"world"``).

Imported once by :mod:`t2nav.worlds`, so importing the package registers every backend;
each target is imported only when :func:`t2nav.core.registry.lookup` asks for it, so no
simulator (MiniWorld, habitat-sim, moderngl) loads here. A new backend is a subpackage of
``t2nav/worlds/`` and one line below.

Introduced in notebook 00.
"""

from __future__ import annotations

from t2nav.core.registry import register

register("world", "minihouse", "t2nav.worlds.minihouse:MiniHouseWorld", owner=__name__)
register("world", "mesh", "t2nav.worlds.mesh:MeshWorld", owner=__name__)
register("world", "habitat", "t2nav.worlds.habitat:HabitatWorld", owner=__name__)
register("world", "toy", "t2nav.worlds.toy:ToyWorld", owner=__name__)
