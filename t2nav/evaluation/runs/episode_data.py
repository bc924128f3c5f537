"""Per-episode data beside the result: the episode key, distractor counts, data hashes.

- **Episode keys** are ``"<scene basename>/<episode id>"``: habitat's HM3D splits repeat
  episode ids across scenes.
- **Distractors**: other objects of the goal's category in the goal's house
  (:func:`distractor_counts`), the subsets of the module-effects table.
- **Data hashes** of episode, goal and house (:func:`data_hashes`), so that results computed
  on since-regenerated data are refused on resume.

Introduced in notebook 06.
"""

from __future__ import annotations

from typing import Any, Callable

from t2nav.evaluation.runs.lines import config_hash
from t2nav.worlds.episodes import scene_basename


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
