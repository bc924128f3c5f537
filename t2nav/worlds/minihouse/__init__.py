"""The embedded backend: :class:`MiniHouseWorld`, instance-image navigation in MiniWorld houses.

Modules: :mod:`~t2nav.worlds.minihouse.world` (the World), ``scenes`` (specs and renderers
of loaded scenes), ``render`` (the two-pass renderer), ``rooms`` (MiniWorld room geometry),
``gl`` (headless contexts, textures, frame buffers) and ``gym`` (a gymnasium wrapper, imported
on first use of ``MiniHouseGymEnv``). Motion and the agent state are shared with MeshWorld
(:mod:`t2nav.worlds.motion`, :mod:`t2nav.worlds.planar`).

Introduced in notebook 05.
"""

from __future__ import annotations

import importlib

from t2nav.worlds.minihouse.world import MiniHouseWorld, miniworld_dir

__all__ = ["MiniHouseGymEnv", "MiniHouseWorld", "miniworld_dir"]


def __getattr__(name: str):
    """Lazy ``MiniHouseGymEnv`` (imports gymnasium only when asked for)."""
    if name == "MiniHouseGymEnv":  # gym.py imports gymnasium (optional) at its top
        return importlib.import_module("t2nav.worlds.minihouse.gym").MiniHouseGymEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
