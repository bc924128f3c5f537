"""The scenes of a :class:`~t2nav.worlds.minihouse.MiniHouseWorld`: specs, renderers, geodesics.

Specs are registered in memory (:meth:`SceneCache.add`) or read from
``{scenes_dir}/<scene basename>.json``; the renderers of the last ``max_cached`` scenes are
kept alive (the oldest is closed first, never the one in use).

Introduced in notebook 05.
"""

from __future__ import annotations

from collections import OrderedDict
from pathlib import Path

import numpy as np

from t2nav.worlds.config import MAX_CACHED_SCENES
from t2nav.worlds.episodes import scene_basename
from t2nav.worlds.geodesic import GeodesicMap
from t2nav.worlds.minihouse.render import SceneRenderer
from t2nav.worlds.scene import SceneSpec, load_scene

__all__ = ["SceneCache", "SceneState"]


class SceneState:
    """One loaded scene: its spec, renderer, free-space geodesic map and goal fields.

    Introduced in notebook 05.
    """

    def __init__(self, spec: SceneSpec) -> None:
        self.spec = spec
        self.renderer = SceneRenderer(spec)
        self.geodesic: GeodesicMap | None = None
        self.fields: dict[str, np.ndarray] = {}

    def geodesic_map(self, cell_m: float, agent_radius_m: float) -> GeodesicMap:
        """The scene's :class:`GeodesicMap` on ``free_space(cell_m, agent_radius_m)``, cached."""
        if self.geodesic is None:
            free, origin, cell = self.spec.free_space(cell_m, agent_radius_m)
            self.geodesic = GeodesicMap(free, origin, cell)
        return self.geodesic

    def close(self) -> None:
        """Release the renderer."""
        self.renderer.close()


class SceneCache:
    """Scene specs by basename and the :class:`SceneState` s of the most recent scenes.

    Introduced in notebook 05.
    """

    def __init__(
        self, scenes_dir: str | Path | None = None, max_cached: int = MAX_CACHED_SCENES
    ) -> None:
        self.scenes_dir = scenes_dir
        self.max_cached = int(max_cached)
        self._specs: dict[str, SceneSpec] = {}
        self._states: OrderedDict[str, SceneState] = OrderedDict()

    def add(self, spec: SceneSpec) -> None:
        """Register an in-memory spec (replacing any loaded scene of the same id)."""
        key = scene_basename(spec.scene_id)
        old = self._states.pop(key, None)
        if old is not None:
            old.close()
        self._specs[key] = spec

    def spec(self, scene_id: str) -> SceneSpec:
        """The spec of ``scene_id`` (registered, else read from ``scenes_dir``)."""
        key = scene_basename(scene_id)
        if key not in self._specs:
            self._specs[key] = load_scene(key, self.scenes_dir)
        return self._specs[key]

    def state(self, scene_id: str, in_use: SceneState | None = None) -> SceneState:
        """The loaded :class:`SceneState` of ``scene_id``; evicts old ones but ``in_use``."""
        key = scene_basename(scene_id)
        if key in self._states:
            self._states.move_to_end(key)
            return self._states[key]
        st = SceneState(self.spec(key))
        self._states[key] = st
        for old_key in list(self._states):  # evict the oldest, never the current episode's
            if len(self._states) <= max(1, self.max_cached):
                break
            if self._states[old_key] is not in_use and old_key != key:
                self._states.pop(old_key).close()
        return st

    def close(self) -> None:
        """Release every renderer."""
        for st in self._states.values():
            st.close()
        self._states.clear()
