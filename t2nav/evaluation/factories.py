"""Default world and agent factories of :class:`~t2nav.evaluation.runner.EvalJob`.

Module-level functions, so that ``spawn`` workers and Dask can pickle them by name. Heavy
imports (MiniWorld, habitat-sim, torch) happen inside them, in the worker.

Introduced in notebook 05.
"""

from __future__ import annotations


class _CategoryInfo:
    """Adds ``info["instance_categories"]`` (object id -> category) from the scene spec when
    the world does not provide it (the oracle detector reads it).

    TODO(worlds): a bridge until MiniHouseWorld puts the table in ``Observation.info`` itself;
    it only fills the key when missing, so it changes nothing once the world does.
    """

    def __init__(self, world):
        self.world = world
        self._table: dict[int, str] | None = None

    def _fill(self, obs):
        if "instance_categories" not in obs.info:
            obs.info["instance_categories"] = self._table
        return obs

    def reset(self, episode):
        obs = self.world.reset(episode)
        spec = self.world.scene
        self._table = {int(o["id"]): str(o["category"]) for o in spec.objects}
        return self._fill(obs)

    def step(self, action):
        return self._fill(self.world.step(action))

    @property
    def episode_over(self) -> bool:
        return self.world.episode_over

    def __getattr__(self, name):
        return getattr(self.world, name)


def minihouse_world(world_config, scenes_dir: str | None = None, episodes_root: str | None = None):
    """Default world factory: an embedded MiniWorld house world."""
    from t2nav.worlds.minihouse import MiniHouseWorld

    return _CategoryInfo(
        MiniHouseWorld(world_config, scenes_dir=scenes_dir, episodes_root=episodes_root)
    )


def habitat_world(world_config, dataset, **kwargs):
    """World factory for HM3D through habitat-sim (fails clearly when it is missing).

    ``dataset`` is the :class:`t2nav.worlds.episodes.Dataset` to run; ``kwargs`` go to
    :class:`t2nav.worlds.habitat.HabitatWorld` (``scenes_dir``, ``scene_dataset_config``).
    """
    from t2nav.worlds.habitat import HabitatWorld

    return HabitatWorld(dataset, config=world_config, **kwargs)


def t2nav_agent(agent_config, world_config):
    """Default agent factory: :class:`t2nav.agent.T2NavAgent`."""
    try:
        from t2nav.agent import T2NavAgent
    except ImportError:  # the package may not re-export it
        from t2nav.agent.agent import T2NavAgent

    return T2NavAgent(agent_config, world_config)


def default_episode_fn():
    """:func:`t2nav.agent.episode.run_episode` (imported on use)."""
    from t2nav.agent.episode import run_episode

    return run_episode
