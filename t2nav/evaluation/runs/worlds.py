"""World and agent factories of :class:`~t2nav.evaluation.runs.job.EvalJob`, by world name.

Module-level functions, so that ``spawn`` workers and Dask can pickle them by name. Each
world factory looks its World class up in the component registry
(``t2nav.core.registry.lookup("world", name)``, registered by :mod:`t2nav.worlds.components`)
and builds it the way its episodes need (:data:`WORLD_FACTORIES`); the worlds import their
simulators (MiniWorld, habitat-sim) on construction, in the worker.

**The id pass.** Every world factory takes ``render_ids``, which the job derives from its
agent's perception (:attr:`EvalJob.render_ids`): learned perception runs with
``render_ids=False``, so the world renders no instance-id image at all and no world id can
reach the agent. MiniHouseWorld switches its id pass off; HabitatWorld and MeshWorld have no
such switch, so their factories refuse ``render_ids=False`` with a clear error rather than
silently rendering ids: no fallback. The MiniHouseWorld factory also switches on its
scorer-only id pass (``score_ids=True``): the evaluation counts the goal's pixels in every
frame from it (:mod:`t2nav.evaluation.runs.visibility`), and the agent never receives it.

Introduced in notebook 06.
"""

from __future__ import annotations

from t2nav.agent.agent import T2NavAgent
from t2nav.core.registry import lookup
from t2nav.worlds.episodes import load_split


def _refuse_without_ids(name: str, render_ids: bool) -> None:
    if not render_ids:
        raise ValueError(
            f"world {name!r} always renders its id pass (it takes no render_ids switch), so it "
            "cannot run learned perception; run it with --perception oracle"
        )


def minihouse_world(
    world_config,
    render_ids: bool = True,
    scenes_dir: str | None = None,
    episodes_root: str | None = None,
    score_ids: bool = True,
):
    """The embedded MiniWorld house world (``render_ids=False``: no id pass for the agent;
    ``score_ids``: the scorer-only id pass of goal visibility, on by default).

    Introduced in notebook 06.
    """
    cls = lookup("world", "minihouse")
    return cls(
        world_config,
        scenes_dir=scenes_dir,
        episodes_root=episodes_root,
        render_ids=render_ids,
        score_ids=score_ids,
    )


def habitat_world(
    world_config, episodes_root: str, split: str, scenes_dir: str, render_ids: bool = True
):
    """HM3D through habitat-sim: loads ``{episodes_root}/{split}`` in the worker.

    ``scenes_dir`` is habitat-lab's ``data/scene_datasets``. Fails clearly when habitat-sim is
    missing, and for ``render_ids=False``.

    Introduced in notebook 06.
    """
    _refuse_without_ids("habitat", render_ids)
    dataset = load_split(episodes_root, split)
    return lookup("world", "habitat")(dataset, scenes_dir=scenes_dir, config=world_config)


def mesh_world(
    world_config,
    episodes_root: str,
    split: str,
    scenes_dir: str | None = None,
    render_ids: bool = True,
):
    """HM3D-format files through MeshWorld (no habitat-sim).

    Loads ``{episodes_root}/{split}`` in the worker, checking every start and view point in
    the meshes; ``scenes_dir`` is what the episodes' ``scene_id`` paths are relative to
    (default: ``episodes_root``'s parent, the layout of ``t2nav worlds export``).

    Introduced in notebook 06.
    """
    _refuse_without_ids("mesh", render_ids)
    cls = lookup("world", "mesh")
    world, _ = cls.from_split(episodes_root, split, scenes_dir=scenes_dir, config=world_config)
    return world


#: How the evaluation builds each registered world from a split (its keyword arguments:
#: ``scenes_dir`` and ``episodes_root``, plus ``split`` for the HM3D worlds).
WORLD_FACTORIES = {
    "minihouse": minihouse_world,
    "habitat": habitat_world,
    "mesh": mesh_world,
}


def world_factory(name: str):
    """The factory of the registered world ``name`` (:data:`WORLD_FACTORIES`).

    Raises
    ------
    ValueError
        When ``name`` is not a registered world, or the evaluation cannot build it from a
        split (the toy world); the message lists the names.

    Introduced in notebook 06.
    """
    lookup("world", name)  # registered? (the message lists the registered names)
    if name not in WORLD_FACTORIES:
        raise ValueError(
            f"world {name!r} is registered but has no evaluation factory; expected one of "
            f"{tuple(WORLD_FACTORIES)}"
        )
    return WORLD_FACTORIES[name]


def t2nav_agent(agent_config, world_config):
    """Default agent factory: :class:`t2nav.agent.agent.T2NavAgent`.

    Introduced in notebook 06.
    """
    return T2NavAgent(agent_config, world_config)
