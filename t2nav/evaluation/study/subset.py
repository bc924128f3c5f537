"""The study's train subset: the same few episodes in every house.

Introduced in notebook 08.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

__all__ = ["spanning"]


def spanning(episodes, per_house: int) -> list:
    """``per_house`` episodes of every house, spread over the house's look-alike flag and goal
    categories.

    Within a house the episodes are ordered by (look-alike flag, goal category, episode id), and
    ``per_house`` of them are taken evenly over that order (first and last included), so a house
    with both kinds of goal gives both. A house with fewer episodes gives all of them.

    Parameters
    ----------
    episodes : sequence of Episode
    per_house : int >= 1

    Returns
    -------
    list of Episode, ordered by (scene id, episode id)

    Raises
    ------
    ValueError
        ``per_house`` below 1.

    Introduced in notebook 08.
    """
    if int(per_house) < 1:
        raise ValueError(f"spanning: per_house must be >= 1, got {per_house!r}")
    by: dict[str, list] = defaultdict(list)
    for ep in episodes:
        by[ep.scene_id].append(ep)
    out = []
    for scene in sorted(by):
        eps = sorted(
            by[scene],
            key=lambda e: (
                bool((getattr(e, "info", None) or {}).get("lookalike", False)),
                e.object_category,
                str(e.episode_id),
            ),
        )
        k = min(int(per_house), len(eps))
        idx = sorted({int(j) for j in np.linspace(0, len(eps) - 1, k).round()})
        out += [eps[j] for j in idx]
    return sorted(out, key=lambda e: (e.scene_id, str(e.episode_id)))
