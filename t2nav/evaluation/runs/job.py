"""One configuration's evaluation job: what a worker needs to run its episodes.

Introduced in notebook 06.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from t2nav.agent.episode import run_episode
from t2nav.evaluation.runs.lines import config_hash
from t2nav.evaluation.runs.worlds import minihouse_world, t2nav_agent

#: The perception axis: the world's exact masks and labels, or the kit's learned detector.
PERCEPTIONS = ("oracle", "learned")


@dataclass(frozen=True)
class EvalJob:
    """Everything a worker needs to run episodes of one configuration (picklable).

    Attributes
    ----------
    config : str, the configuration's name (baseline, term, tslc, full or any label)
    agent_config : t2nav.agent.config.AgentConfig (or any dataclass the factory accepts)
    world_config : t2nav.worlds.config.WorldConfig
    split : str, recorded in each line
    seed : int
    world_factory : callable ``(world_config, **world_kwargs) -> World``, module-level
    world_kwargs : dict
    agent_factory : callable ``(agent_config, world_config) -> Agent``, module-level
    episode_fn : callable ``(world, episode, agent, seed) -> EpisodeRecord``, module-level
        (default :func:`t2nav.agent.episode.run_episode`)
    log_dir : str or None; when set, each episode's record is written to
        ``<log_dir>/<scene>__<episode_id>.json.gz`` (:func:`t2nav.evaluation.runs.logs.log_path`)
    perception : str, ``"oracle"`` or ``"learned"``, recorded in each line; the agent's log
        must say the same (:func:`t2nav.evaluation.runs.episode.run_one` checks)

    Introduced in notebook 06.
    """

    config: str
    agent_config: Any
    world_config: Any
    split: str = ""
    seed: int = 0
    world_factory: Callable[..., Any] = minihouse_world
    world_kwargs: dict = field(default_factory=dict)
    agent_factory: Callable[..., Any] = t2nav_agent
    episode_fn: Callable[..., Any] = run_episode
    log_dir: str | None = None
    perception: str = "oracle"

    def __post_init__(self) -> None:
        if self.perception not in PERCEPTIONS:
            raise ValueError(f"perception must be one of {PERCEPTIONS}, got {self.perception!r}")
        own = getattr(self.agent_config, "perception", None)
        if own is not None and own != self.perception:
            raise ValueError(f"EvalJob.perception {self.perception!r} but the agent "
                             f"configuration says {own!r}")  # fmt: skip

    @property
    def config_hash(self) -> str:
        """Hash of the full agent + world configuration (and of the perception, when the
        agent configuration does not carry it)."""
        own = getattr(self.agent_config, "perception", None)
        if own == self.perception or (own is None and self.perception == "oracle"):
            return config_hash(self.agent_config, self.world_config)
        return config_hash(self.agent_config, self.world_config, {"perception": self.perception})
