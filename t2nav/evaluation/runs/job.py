"""One configuration's evaluation job: what a worker needs to run its episodes.

:class:`EvalJob` holds the agent and world configurations and the module-level factories;
:func:`build_job` makes one from the command line's choices (dataset, split, world, profile,
perception, ``--set`` overrides).

**Perception** (``oracle`` or ``learned``, :data:`t2nav.perception.components.PERCEPTIONS`) lives in
the agent configuration only (:data:`PERCEPTION_KEY`): the job reads it from there
(:attr:`EvalJob.perception`) and derives the world's id pass from it
(:attr:`EvalJob.render_ids`, passed to the world factory), so there is nothing to cross-check.
The world a job makes is wrapped for the scorer's goal visibility
(:mod:`t2nav.evaluation.runs.visibility`), which never reaches the agent.

**Component oracles** (``recognition`` / ``loops`` = ``"oracle"``, named by the configuration's
suffixes ``+rec_oracle`` / ``+loops_oracle``): :func:`build_job` runs such a configuration
through :func:`t2nav.evaluation.runs.oracles.oracle_episode`, the only episode function that
opens the agent's oracle channel; the recognition oracle needs the id pass for its goal
masks, so the world renders it. Like every world truth it stays out of the agent's
observation (:func:`t2nav.agent.episode.observe`): only an agent whose detector reads ids is
given the truth, through its :class:`~t2nav.core.oracle.TruthChannel`.

Introduced in notebook 06.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Callable

from t2nav.agent.config import AgentConfig
from t2nav.agent.episode import run_episode
from t2nav.core.overrides import apply_overrides
from t2nav.evaluation.runs.datasets import (
    DATASETS,
    HM3D_PROFILE,
    check_hm3d,
    dataset_label,
)
from t2nav.evaluation.runs.episode import run_one
from t2nav.evaluation.runs.lines import config_hash
from t2nav.evaluation.runs.oracles import oracle_episode
from t2nav.evaluation.runs.visibility import GoalVisibility
from t2nav.evaluation.runs.worlds import minihouse_world, t2nav_agent, world_factory
from t2nav.perception.components import ID_READERS
from t2nav.worlds.config import WorldConfig

#: Dotted key of the perception choice in the agent configuration (``--set`` syntax).
PERCEPTION_KEY = "detector.name"

#: Dotted key of the agent's planning margin, which must cover the world's agent radius.
INFLATE_KEY = "navigator.inflate_m"


def config_value(config: Any, key: str) -> Any:
    """The value at dotted ``key`` of a dataclass tree. Introduced in notebook 06."""
    for part in key.split("."):
        config = getattr(config, part)
    return config


@dataclass(frozen=True)
class EvalJob:
    """Everything a worker needs to run episodes of one configuration (picklable).

    Attributes
    ----------
    config : str, the configuration's name (baseline, term, tslc, full or any label)
    agent_config : t2nav.agent.config.AgentConfig (or any dataclass the factory accepts with
        a ``perception`` at :data:`PERCEPTION_KEY`)
    world_config : t2nav.worlds.config.WorldConfig
    split : str, recorded in each line
    seed : int
    world_factory : callable ``(world_config, render_ids=..., **world_kwargs) -> World``,
        module-level (:mod:`t2nav.evaluation.runs.worlds`)
    world_kwargs : dict, never ``render_ids`` (derived from the perception)
    agent_factory : callable ``(agent_config, world_config) -> Agent``, module-level
    episode_fn : callable ``(world, episode, agent, seed, callback=None) -> EpisodeRecord``,
        module-level (default :func:`t2nav.agent.episode.run_episode`); it calls ``callback``
        after each act, as ``run_episode`` does (the evaluation reads the agent's map there)
    log_dir : str or None; when set, each episode's record is written to
        ``<log_dir>/<scene>__<episode_id>.json.gz`` (:func:`t2nav.evaluation.runs.logs.log_path`)
    line_fn : callable ``(job, world, episode, distractors, data_hash, provenance) -> line``,
        module-level (default :func:`t2nav.evaluation.runs.episode.run_one`; calibration adds
        its replay data to the line)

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
    line_fn: Callable[..., Any] = run_one

    def __post_init__(self) -> None:
        if "render_ids" in self.world_kwargs:
            raise ValueError(
                "EvalJob.world_kwargs: 'render_ids' follows from the agent's perception "
                f"({self.perception!r}); do not set it"
            )

    @property
    def perception(self) -> str:
        """The agent configuration's perception (``"oracle"`` or ``"learned"``)."""
        return str(config_value(self.agent_config, PERCEPTION_KEY))

    @property
    def recognition(self) -> str:
        """The recognition axis (``"detector"`` or ``"oracle"``; ``"detector"`` for an agent
        configuration without the field)."""
        return str(getattr(self.agent_config, "recognition", "detector"))

    @property
    def loops(self) -> str:
        """The loop axis (``"tslc"``, ``"oracle"`` or ``"off"``; from ``use_tslc`` for an agent
        configuration without ``loop_mode``)."""
        mode = getattr(self.agent_config, "loop_mode", None)
        if callable(mode):
            return str(mode())
        return "tslc" if getattr(self.agent_config, "use_tslc", False) else "off"

    @property
    def render_ids(self) -> bool:
        """Whether the world renders its id pass: for a detector that reads it
        (:data:`t2nav.perception.components.ID_READERS`), and for the recognition oracle's
        goal masks (the truth of a frame, never shown to a learned agent)."""
        return self.perception in ID_READERS or self.recognition == "oracle"

    @property
    def config_hash(self) -> str:
        """Hash of the full agent + world configuration (:func:`~.lines.config_hash`)."""
        return config_hash(self.agent_config, self.world_config)

    def make_world(self) -> GoalVisibility:
        """A new world of this job (``world_factory`` with the derived ``render_ids``),
        wrapped in :class:`~t2nav.evaluation.runs.visibility.GoalVisibility` so that the
        scorer counts the goal's pixels in every frame (the agent's observations unchanged)."""
        kwargs = self.world_kwargs
        world = self.world_factory(self.world_config, render_ids=self.render_ids, **kwargs)
        return GoalVisibility(world)


def agent_config_for(
    config: str, perception: str | None = None, overrides: Mapping[str, Any] | None = None
) -> AgentConfig:
    """The ablation ``config`` with ``perception`` (None: AgentConfig's) and ``overrides``.

    ``overrides`` are dotted keys (``--set``) applied after the ablation's switches
    (:func:`t2nav.core.overrides.apply_overrides`: strings are parsed by the field's type).

    Raises
    ------
    ValueError
        Unknown ablation, perception or key, a bad value, or the perception set through
        ``overrides`` as well (choose it with ``perception``).

    Introduced in notebook 06.
    """
    overrides = dict(overrides or {})
    if perception is not None:
        if PERCEPTION_KEY in overrides:
            raise ValueError(
                f"--set {PERCEPTION_KEY}={overrides[PERCEPTION_KEY]!r}: choose the perception "
                "with --perception"
            )
        overrides = {PERCEPTION_KEY: perception, **overrides}
    return apply_overrides(AgentConfig.ablation(config), overrides)


def build_job(
    config: str,
    dataset: str = "embedded",
    split: str = "val",
    seed: int = 0,
    world_overrides: Mapping[str, Any] | None = None,
    agent_overrides: Mapping[str, Any] | None = None,
    episodes_root: str | None = None,
    scenes_dir: str | None = None,
    log_dir: str | None = None,
    world: str = "habitat",
    profile: str = HM3D_PROFILE,
    perception: str | None = None,
) -> EvalJob:
    """The job for ablation ``config`` (baseline, term, tslc, full) on ``dataset``/``split``.

    ``perception`` is ``"oracle"`` or ``"learned"`` (None: AgentConfig's default).
    ``world_overrides`` / ``agent_overrides`` are dotted overrides of the world profile
    (embedded: ``WorldConfig()``; hm3d: ``WorldConfig.profile(profile)``) / of the
    :class:`~t2nav.agent.config.AgentConfig` (:func:`agent_config_for`). The world is the
    registered ``"minihouse"`` for the embedded dataset and ``world`` (``"habitat"`` or
    ``"mesh"``) for HM3D (:func:`t2nav.evaluation.runs.worlds.world_factory`).

    Raises
    ------
    ValueError
        Unknown dataset or world, missing HM3D data, a bad override, or an agent radius
        above the agent's planning margin (``--profile habitat``: 0.18 m against
        ``inflate_m`` 0.15 m), which the planner refuses: pass ``--set navigator.inflate_m=0.18``.

    Introduced in notebook 06.
    """
    if dataset not in DATASETS:
        raise ValueError(f"dataset must be one of {DATASETS}, got {dataset!r}")
    agent_config = agent_config_for(config, perception, agent_overrides)
    base = WorldConfig() if dataset == "embedded" else WorldConfig.profile(profile)
    world_config = apply_overrides(base, dict(world_overrides or {}))
    margin = config_value(agent_config, INFLATE_KEY)
    if world_config.agent_radius_m > margin:
        raise ValueError(
            f"the world's agent_radius_m ({world_config.agent_radius_m}) exceeds the agent's "
            f"{INFLATE_KEY} ({margin}), which the planner refuses; pass "
            f"--set {INFLATE_KEY}={world_config.agent_radius_m}"
        )
    if dataset == "embedded":
        name = "minihouse"
        given = (("scenes_dir", scenes_dir), ("episodes_root", episodes_root))
        kwargs = {k: v for k, v in given if v}
    else:
        check_hm3d(episodes_root, split, scenes_dir, world)
        name = world
        kwargs = {"episodes_root": str(episodes_root), "split": split, "scenes_dir": scenes_dir}
    return EvalJob(
        config=config,
        agent_config=agent_config,
        world_config=world_config,
        split=f"{dataset_label(dataset, world)}/{split}",
        seed=int(seed),
        world_factory=world_factory(name),
        world_kwargs=kwargs,
        agent_factory=t2nav_agent,
        episode_fn=oracle_episode if "oracle" in job_axes(agent_config) else run_episode,
        log_dir=log_dir,
    )


def job_axes(agent_config) -> tuple[str, str]:
    """``(recognition, loops)`` of an :class:`~t2nav.agent.config.AgentConfig`.

    Introduced in notebook 06.
    """
    return str(agent_config.recognition), str(agent_config.loop_mode())
