"""Default world and agent factories of :class:`~t2nav.evaluation.runs.job.EvalJob`.

Module-level functions, so that ``spawn`` workers and Dask can pickle them by name. The
worlds import their simulators (MiniWorld, habitat-sim) on construction, in the worker.

**The id pass.** Learned perception runs with ``render_ids=False``: the world renders no
instance-id image at all, so no world id can reach the agent. The world factories pass
``render_ids`` to the world only when it is False (the default rendering is the world's own),
and a world class that does not take the argument is refused with a clear error
(:func:`check_render_ids`) rather than silently rendering ids: no fallback.

Introduced in notebook 06.
"""

from __future__ import annotations

import inspect

from t2nav.agent.agent import T2NavAgent
from t2nav.worlds.habitat import HabitatWorld
from t2nav.worlds.mesh import MeshWorld
from t2nav.worlds.minihouse import MiniHouseWorld


def accepts_render_ids(world_cls) -> bool:
    """True when ``world_cls(...)`` takes a ``render_ids`` argument. Introduced in notebook 06."""
    try:
        return "render_ids" in inspect.signature(world_cls).parameters
    except (TypeError, ValueError):  # pragma: no cover - builtins without a signature
        return False


def check_render_ids(world_cls, render_ids: bool) -> dict:
    """``{"render_ids": False}`` for learned perception, ``{}`` for the oracle.

    Raises
    ------
    ValueError
        If ``render_ids`` is False and ``world_cls`` cannot switch its id pass off.

    Introduced in notebook 06.
    """
    if render_ids:
        return {}
    if not accepts_render_ids(world_cls):
        raise ValueError(
            f"{world_cls.__name__} takes no render_ids argument in this build, so it cannot "
            "switch its id pass off; learned perception needs a world that renders no ids"
        )
    return {"render_ids": False}


def minihouse_world(
    world_config,
    scenes_dir: str | None = None,
    episodes_root: str | None = None,
    render_ids: bool = True,
):
    """Default world factory: an embedded MiniWorld house world (``render_ids`` above).

    Introduced in notebook 06.
    """
    extra = check_render_ids(MiniHouseWorld, render_ids)
    return MiniHouseWorld(world_config, scenes_dir=scenes_dir, episodes_root=episodes_root,
                          **extra)  # fmt: skip


def habitat_world(world_config, dataset, render_ids: bool = True, **kwargs):
    """World factory for HM3D through habitat-sim (fails clearly when it is missing).

    ``dataset`` is the :class:`t2nav.worlds.episodes.Dataset` to run; ``kwargs`` go to
    :class:`t2nav.worlds.habitat.HabitatWorld` (``scenes_dir``, ``scene_dataset_config``).

    Introduced in notebook 06.
    """
    kwargs.update(check_render_ids(HabitatWorld, render_ids))
    return HabitatWorld(dataset, config=world_config, **kwargs)


def mesh_world(
    world_config,
    episodes_root: str,
    split: str,
    scenes_dir: str | None = None,
    render_ids: bool = True,
):
    """World factory for HM3D-format files through MeshWorld (no habitat-sim).

    Loads ``{episodes_root}/{split}`` in the worker, checking every start and view point in
    the meshes; ``scenes_dir`` is what the episodes' ``scene_id`` paths are relative to
    (default: ``episodes_root``'s parent, the layout of ``t2nav worlds export``).

    Introduced in notebook 06.
    """
    extra = check_render_ids(MeshWorld, render_ids)
    world, _ = MeshWorld.from_split(episodes_root, split, scenes_dir=scenes_dir,
                                    config=world_config, **extra)  # fmt: skip
    return world


def t2nav_agent(agent_config, world_config):
    """Default agent factory: :class:`t2nav.agent.agent.T2NavAgent`.

    Introduced in notebook 06.
    """
    return T2NavAgent(agent_config, world_config)
