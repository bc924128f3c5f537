"""From command-line choices to an :class:`~t2nav.evaluation.runs.job.EvalJob` and its episodes.

Two datasets:

- ``embedded``: the shipped MiniWorld-house splits in ``data/episodes/instance_imagenav``
  (``ci`` and ``val``), run in :class:`t2nav.worlds.minihouse.MiniHouseWorld`.
- ``hm3d``: habitat-lab InstanceImageNav files (``--episodes-root``, holding ``{split}/``)
  and HM3D scenes (``--scenes-dir``) through ``--world habitat``
  (:class:`t2nav.worlds.habitat.HabitatWorld`, habitat's navmesh) or ``--world mesh``
  (:class:`t2nav.worlds.mesh.MeshWorld`, occupancy from the mesh: its numbers are not
  habitat-sim's). The embodiment is ``--profile`` (:data:`HM3D_PROFILE` = ``unigoal`` by
  default: the paper's T^2-Nav runs on UniGoal, so its Table I comes from UniGoal's settings;
  ``habitat`` is habitat-lab's benchmark). :func:`check_hm3d` fails early with what is missing.

Result files default to ``results/<label>_<split>/<perception>/<config>.jsonl``, ``label`` =
:func:`dataset_label` (``hm3d-mesh`` for MeshWorld runs, so they never mix with habitat's).

**Perception** (``oracle`` or ``learned``, :data:`t2nav.evaluation.runs.job.PERCEPTIONS`) is an
axis of the job: it goes into ``AgentConfig.perception`` (refused clearly for ``learned``
when this build's AgentConfig has no such field) and, for ``learned``, the world is built
with ``render_ids=False`` (:mod:`t2nav.evaluation.runs.worlds`).

Introduced in notebook 06.
"""

from __future__ import annotations

import dataclasses
import importlib.util
from dataclasses import replace
from pathlib import Path
from typing import Any

from t2nav.agent.config import AgentConfig
from t2nav.evaluation.runs.episode_data import data_hashes, distractor_counts
from t2nav.evaluation.runs.job import PERCEPTIONS, EvalJob
from t2nav.evaluation.runs.worlds import (
    check_render_ids,
    habitat_world,
    mesh_world,
    minihouse_world,
    t2nav_agent,
)
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.episodes import load_split
from t2nav.worlds.habitat import HabitatWorld, import_habitat_sim
from t2nav.worlds.mesh import MeshWorld
from t2nav.worlds.minihouse import MiniHouseWorld
from t2nav.worlds.scene import load_scene

DATASETS = ("embedded", "hm3d")

#: Worlds that run ``--dataset hm3d``.
WORLDS = ("habitat", "mesh")

#: The embodiment profile of ``--dataset hm3d`` (:meth:`t2nav.worlds.config.WorldConfig.profile`).
HM3D_PROFILE = "unigoal"

MESH_HINT = (
    "MeshWorld needs trimesh and moderngl: pip install -e '.[mesh]' (renders through Mesa EGL "
    "on the CPU; Debian packages libegl1 libegl-mesa0)"
)

HM3D_HINT = (
    "habitat-sim is not importable here. It has no Linux wheel on PyPI; with conda: "
    "'conda env create -f environment.yml' (Python 3.9, habitat-sim 0.3.3 headless), then "
    "download HM3D and the InstanceImageNav v3 episodes with habitat-lab's downloader and pass "
    "--episodes-root and --scenes-dir."
)


def habitat_dataset_world(
    world_config, episodes_root: str, split: str, scenes_dir: str, render_ids: bool = True
):
    """World factory for HM3D: loads the split in the worker and builds a HabitatWorld.

    Introduced in notebook 06.
    """
    dataset = load_split(episodes_root, split)
    return habitat_world(world_config, dataset=dataset, scenes_dir=scenes_dir,
                         render_ids=render_ids)  # fmt: skip


def default_perception() -> str:
    """``AgentConfig``'s default perception (``"oracle"`` when it has no such field).

    Introduced in notebook 06.
    """
    return str(getattr(AgentConfig(), "perception", "oracle"))


def agent_config_for(config: str, perception: str, overrides: dict[str, Any] | None = None):
    """``AgentConfig.ablation(config, perception=perception, **overrides)``.

    Raises
    ------
    ValueError
        For an unknown perception, or ``learned`` when AgentConfig has no perception field.

    Introduced in notebook 06.
    """
    if perception not in PERCEPTIONS:
        raise ValueError(f"perception must be one of {PERCEPTIONS}, got {perception!r}")
    overrides = dict(overrides or {})
    if "perception" in {f.name for f in dataclasses.fields(AgentConfig)}:
        overrides["perception"] = perception
    elif perception != "oracle":
        raise ValueError("this build's AgentConfig has no perception field: only oracle "
                         "perception can run")  # fmt: skip
    return AgentConfig.ablation(config, **overrides)


def check_hm3d(
    episodes_root: str | None, split: str, scenes_dir: str | None, world: str = "habitat"
) -> None:
    """Raise ValueError naming what is missing for ``--dataset hm3d --world <world>``.

    Introduced in notebook 06.
    """
    if world not in WORLDS:
        raise ValueError(f"--world must be one of {WORLDS}, got {world!r}")
    if world == "mesh":
        if any(importlib.util.find_spec(m) is None for m in ("trimesh", "moderngl")):
            raise ValueError(MESH_HINT)
    elif importlib.util.find_spec("habitat_sim") is None:
        raise ValueError(HM3D_HINT)
    else:
        try:
            import_habitat_sim()
        except ImportError as exc:
            raise ValueError(f"habitat-sim is installed but does not import: {exc}") from exc
    if not episodes_root:
        raise ValueError("--dataset hm3d needs --episodes-root (folder holding '<split>/')")
    top = Path(episodes_root) / split / f"{split}.json.gz"
    if not top.is_file():
        raise ValueError(f"--episodes-root: {top} not found (InstanceImageNav v3 split {split!r})")
    if not scenes_dir or not Path(scenes_dir).is_dir():
        raise ValueError(f"--scenes-dir: {scenes_dir!r} is not a folder of HM3D scenes")


def load_dataset(
    dataset: str,
    split: str,
    episodes_root: str | None = None,
    scenes_dir: str | None = None,
    world: str = "habitat",
):
    """The :class:`t2nav.worlds.episodes.Dataset` of ``split`` (HM3D: after :func:`check_hm3d`).

    Introduced in notebook 06.
    """
    if dataset not in DATASETS:
        raise ValueError(f"dataset must be one of {DATASETS}, got {dataset!r}")
    if dataset == "hm3d":
        check_hm3d(episodes_root, split, scenes_dir, world)
    return load_split(episodes_root, split)


def dataset_label(dataset: str, world: str = "habitat") -> str:
    """``embedded``, ``hm3d`` (habitat-sim) or ``hm3d-mesh`` (MeshWorld): the name of a run's
    results folder and of its lines' ``split`` prefix. Introduced in notebook 06."""
    return "hm3d-mesh" if dataset == "hm3d" and world == "mesh" else dataset


def build_job(
    config: str,
    dataset: str = "embedded",
    split: str = "val",
    seed: int = 0,
    world_overrides: dict[str, Any] | None = None,
    agent_overrides: dict[str, Any] | None = None,
    episodes_root: str | None = None,
    scenes_dir: str | None = None,
    log_dir: str | None = None,
    world: str = "habitat",
    profile: str = HM3D_PROFILE,
    perception: str | None = None,
) -> EvalJob:
    """The job for ablation ``config`` (baseline, term, tslc, full) on ``dataset``/``split``.

    ``perception`` is ``"oracle"`` or ``"learned"`` (default :func:`default_perception`).

    ``world_overrides`` / ``agent_overrides`` replace fields of the world profile
    (embedded: ``WorldConfig()``; hm3d: ``WorldConfig.profile(profile)``) / of
    :class:`~t2nav.agent.config.AgentConfig`. ``world`` ("habitat" or "mesh") picks the HM3D
    world. With a profile whose agent radius exceeds the agent's planning margin
    (``habitat``: 0.18 m against ``inflate_m`` 0.15 m) the margin is raised to the radius,
    which the planner requires.

    Introduced in notebook 06.
    """
    perception = perception or default_perception()
    agent_config = agent_config_for(config, perception, agent_overrides)
    base = WorldConfig() if dataset == "embedded" else WorldConfig.profile(profile)
    world_config = replace(base, **(world_overrides or {}))
    if world_config.agent_radius_m > agent_config.inflate_m:
        agent_config = replace(agent_config, inflate_m=world_config.agent_radius_m)
    if dataset == "embedded":
        factory, cls = minihouse_world, MiniHouseWorld
        kwargs = {k: v for k, v in (("scenes_dir", scenes_dir), ("episodes_root", episodes_root))
                  if v}  # fmt: skip
    elif dataset == "hm3d":
        check_hm3d(episodes_root, split, scenes_dir, world)
        factory = mesh_world if world == "mesh" else habitat_dataset_world
        cls = MeshWorld if world == "mesh" else HabitatWorld
        kwargs = {"episodes_root": str(episodes_root), "split": split, "scenes_dir": scenes_dir}
    else:
        raise ValueError(f"dataset must be one of {DATASETS}, got {dataset!r}")
    kwargs.update(check_render_ids(cls, perception == "oracle"))
    return EvalJob(
        config=config,
        agent_config=agent_config,
        world_config=world_config,
        split=f"{dataset_label(dataset, world)}/{split}",
        seed=int(seed),
        world_factory=factory,
        world_kwargs=kwargs,
        agent_factory=t2nav_agent,
        log_dir=log_dir,
        perception=perception,
    )


def default_out(
    results_dir: str | Path, dataset: str, split: str, config: str, perception: str = "oracle"
) -> Path:
    """``<results_dir>/<dataset>_<split>/<perception>/<config>.jsonl``.

    Introduced in notebook 06.
    """
    return Path(results_dir) / f"{dataset}_{split}" / perception / f"{config}.jsonl"


def distractors_for(dataset_name: str, dataset, scenes_dir: str | None = None) -> dict[str, int]:
    """Same-category distractor counts per episode key (from the house specs when embedded).

    Introduced in notebook 06.
    """
    if dataset_name == "embedded":
        return distractor_counts(dataset, lambda sid: load_scene(sid, scenes_dir))
    return distractor_counts(dataset)


def data_hashes_for(dataset_name: str, dataset, scenes_dir: str | None = None) -> dict[str, str]:
    """Per-episode data hashes (with the house specs when embedded). Introduced in notebook 06."""
    if dataset_name == "embedded":
        return data_hashes(dataset, lambda sid: load_scene(sid, scenes_dir))
    return data_hashes(dataset)
