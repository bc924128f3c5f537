"""The worlds package: its backends in the registry, one home per default, a cheap import."""

from __future__ import annotations

import inspect
import subprocess
import sys

import pytest

import t2nav.worlds
from t2nav.core import registry
from t2nav.core.contracts import World
from t2nav.worlds.config import MAX_CACHED_SCENES, WorldConfig
from t2nav.worlds.generate import GenerateConfig
from t2nav.worlds.geodesic import GeodesicMap
from t2nav.worlds.mesh import MeshWorld
from t2nav.worlds.mesh.navmap import NAV_CELL_M, STEP_HEIGHT_M, NavMap
from t2nav.worlds.minihouse import MiniHouseWorld
from t2nav.worlds.minihouse.scenes import SceneCache
from t2nav.worlds.scene import SceneSpec
from t2nav.worlds.topdown import plot_topdown


def _default(fn, name):
    return inspect.signature(fn).parameters[name].default


def test_every_backend_is_registered_and_implements_world():
    assert set(registry.names("world")) >= {"habitat", "mesh", "minihouse", "toy"}
    for name in ("habitat", "mesh", "minihouse", "toy"):
        entry = next(e for e in registry.entries() if e.kind == "world" and e.name == name)
        assert entry.owner == "t2nav.worlds.components"
        assert entry.module == f"t2nav.worlds.{name}"
        cls = registry.lookup("world", name)
        missing = [m for m in ("reset", "step", "close") if not callable(getattr(cls, m, None))]
        assert not missing, f"{name}: {cls.__name__} lacks {missing} of {World.__name__}"


def test_meshworld_is_exported_beside_the_other_worlds():
    assert t2nav.worlds.MeshWorld is MeshWorld
    assert "MeshWorld" in t2nav.worlds.__all__
    assert "MeshWorld" in (t2nav.worlds.__doc__ or "")


@pytest.mark.parametrize(
    ("fn", "param", "field"),
    [
        (SceneSpec.free_space, "agent_radius_m", "agent_radius_m"),
        (SceneSpec.free_space, "cell_m", "geodesic_cell_m"),
        (SceneSpec.navigable, "agent_radius_m", "agent_radius_m"),
        (GeodesicMap.from_scene, "agent_radius_m", "agent_radius_m"),
        (GeodesicMap.from_scene, "cell_m", "geodesic_cell_m"),
        (NavMap, "agent_radius_m", "agent_radius_m"),
        (NavMap, "agent_height_m", "agent_height_m"),
        (plot_topdown, "agent_radius_m", "agent_radius_m"),
    ],
)
def test_world_defaults_are_world_config_defaults(fn, param, field):
    assert _default(fn, param) == getattr(WorldConfig(), field)


def test_generator_uses_the_worlds_radius_and_cell():
    assert GenerateConfig().agent_radius_m == WorldConfig().agent_radius_m
    assert GenerateConfig().cell_m == WorldConfig().geodesic_cell_m


def test_mesh_and_cache_defaults_have_one_home():
    assert _default(MeshWorld, "step_height_m") == _default(NavMap, "step_height_m")
    assert _default(MeshWorld, "step_height_m") == STEP_HEIGHT_M
    assert _default(MeshWorld, "nav_cell_m") == _default(NavMap, "cell_m") == NAV_CELL_M
    for fn, param in (
        (MeshWorld, "max_cached_scenes"),
        (MiniHouseWorld, "max_cached_scenes"),
        (SceneCache, "max_cached"),
    ):
        assert _default(fn, param) == MAX_CACHED_SCENES, (fn, param)


def test_importing_worlds_loads_no_simulator():
    code = (
        "import sys, t2nav.worlds;"
        "heavy = [m for m in ('torch', 'miniworld', 'pyglet', 'habitat_sim', 'moderngl', "
        "'trimesh', 'gymnasium') if m in sys.modules];"
        "assert not heavy, heavy"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
