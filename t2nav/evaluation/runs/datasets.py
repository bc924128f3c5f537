"""The episodes a run covers: the two datasets, episode keys, distractor counts, data hashes.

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

Per episode, beside its result line:

- **Episode keys** are ``"<scene basename>/<episode id>"``: habitat's HM3D splits repeat
  episode ids across scenes.
- **Distractors**: other objects of the goal's category in the goal's house
  (:func:`distractor_counts`), the subsets of the module-effects table.
- **Data hashes** of episode, goal and house (:func:`data_hashes`), so that results computed
  on since-regenerated data are refused on resume.

Introduced in notebook 06.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any, Callable

from t2nav.evaluation.runs.lines import config_hash
from t2nav.worlds.episodes import load_split, scene_basename
from t2nav.worlds.habitat import import_habitat_sim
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


def episode_key(episode) -> str:
    """``"<scene basename>/<episode id>"``, the key of the episode's result line.

    Introduced in notebook 06.
    """
    return f"{scene_basename(episode.scene_id)}/{episode.episode_id}"


def distractor_counts(dataset, scene_spec_of: Callable[[str], Any] | None = None) -> dict:
    """Other objects of the goal's category in the goal's house, per :func:`episode_key`.

    With ``scene_spec_of(scene_id) -> SceneSpec`` (the embedded houses) every object of the
    house counts; otherwise only the dataset's goals (keyed "<scene basename>_<object id>",
    habitat's format) of that category do. The episode's own goal is not counted.

    Introduced in notebook 06.
    """
    out = {}
    if scene_spec_of is not None:
        cache: dict[str, Any] = {}
        for ep in dataset.episodes:
            key = episode_key(ep)
            scene = key.rsplit("/", 1)[0]
            if scene not in cache:
                cache[scene] = scene_spec_of(ep.scene_id)
            same = [o for o in cache[scene].objects if o["category"] == ep.object_category]
            out[key] = max(0, len(same) - 1)
        return out
    per_scene: dict[tuple[str, str], set] = {}
    for key, goal in dataset.goals.items():
        scene = key.rsplit("_", 1)[0]
        per_scene.setdefault((scene, str(goal.object_category)), set()).add(goal.object_id)
    for ep in dataset.episodes:
        key = episode_key(ep)
        n = len(per_scene.get((key.rsplit("/", 1)[0], str(ep.object_category)), ()))
        out[key] = max(0, n - 1)
    return out


def data_hashes(dataset, scene_spec_of: Callable[[str], Any] | None = None) -> dict[str, str]:
    """Hash (16 hex) of each episode, its goal and optionally its house spec, per episode key.

    ``scene_spec_of(scene_id)`` returns the house spec (a dataclass or dict) for embedded
    datasets; HM3D scenes are large binary assets and are identified by their path only.

    Introduced in notebook 06.
    """
    out = {}
    specs: dict[str, str] = {}
    for ep in dataset.episodes:
        key = episode_key(ep)
        parts: list[Any] = [ep]
        goal_of = getattr(dataset, "goal_of", None)
        if goal_of is not None:
            parts.append(goal_of(ep))
        if scene_spec_of is not None:
            scene = key.rsplit("/", 1)[0]
            if scene not in specs:
                spec = scene_spec_of(ep.scene_id)
                spec = spec.to_dict() if hasattr(spec, "to_dict") else spec
                specs[scene] = config_hash(spec)
            parts.append(specs[scene])
        out[key] = config_hash(*parts)
    return out
