"""The toy backend: :class:`ToyWorld`, a 2.5-D ray-cast world for tests without OpenGL.

Modules: :mod:`~t2nav.worlds.toy.world` (the World, its objects and episodes, and
:func:`two_room_world`) and ``render`` (the column ray caster). Not a benchmark: it lets unit
tests, the permutation test and CI drive the full agent end to end in seconds.

Introduced in notebook 05.
"""

from __future__ import annotations

from t2nav.worlds.toy.world import ToyEpisode, ToyObject, ToyWorld, habitat_pose, two_room_world

__all__ = ["ToyEpisode", "ToyObject", "ToyWorld", "habitat_pose", "two_room_world"]
