"""Statistics of a split's goal images: coverages, camera height, HFOV, pitch and distance.

``t2nav episodes stats --split val`` prints them; the benchmark notes under
``data/episodes/`` compare versions with it.

Introduced in notebook 05.
"""

from __future__ import annotations

import math

import numpy as np

from t2nav.core.frames import quaternion_to_pitch

__all__ = ["STAT_FIELDS", "goal_image_stats", "stats_table"]

#: (key, label) of each statistic, in the table's order.
STAT_FIELDS: tuple[tuple[str, str], ...] = (
    ("object_coverage", "object coverage"),
    ("frame_coverage", "frame coverage"),
    ("height_m", "camera height (m)"),
    ("hfov_deg", "HFOV (deg)"),
    ("pitch_deg", "pitch (deg, up +)"),
    ("distance_m", "distance to object centre (m, x-z)"),
    ("side_px", "image side (px)"),
)


def goal_image_stats(dataset) -> dict[str, np.ndarray]:
    """Per goal image values of a :class:`~t2nav.worlds.episodes.Dataset`'s goals.

    Returns
    -------
    dict of :data:`STAT_FIELDS` keys -> (n,) float arrays over every stored goal image
    (``distance_m`` is the horizontal distance from the camera to the goal's ``position``,
    the object's box centre), plus ``"goals"`` (1,) the number of goals.

    Introduced in notebook 05.
    """
    rows = []
    for g in dataset.goals.values():
        for ig in g.image_goals:
            dx = ig.position[0] - g.position[0]
            dz = ig.position[2] - g.position[2]
            rows.append(
                (
                    np.nan if ig.object_coverage is None else ig.object_coverage,
                    np.nan if ig.frame_coverage is None else ig.frame_coverage,
                    ig.position[1],
                    ig.hfov,
                    math.degrees(quaternion_to_pitch(ig.rotation)),
                    math.hypot(dx, dz),
                    ig.image_dimensions[1],
                )
            )
    arr = np.array(rows, dtype=float).reshape(-1, len(STAT_FIELDS))
    out = {k: arr[:, i] for i, (k, _) in enumerate(STAT_FIELDS)}
    out["goals"] = np.array([len(dataset.goals)], dtype=float)
    return out


def _cell(v: np.ndarray) -> str:
    if len(v) == 0 or np.all(np.isnan(v)):
        return "-"
    return f"{np.nanmedian(v):.3g} [{np.nanmin(v):.3g}, {np.nanmax(v):.3g}]"


def stats_table(columns: dict[str, dict[str, np.ndarray]]) -> str:
    """Markdown table: one row per statistic, one column per named stats dict (median [min,
    max] per cell), with the numbers of goals and goal images first.

    Introduced in notebook 05.
    """
    names = list(columns)
    lines = ["| statistic | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    lines.append("| goals | " + " | ".join(str(int(columns[n]["goals"][0])) for n in names) + " |")
    n_img = [str(len(columns[n]["height_m"])) for n in names]
    lines.append("| goal images | " + " | ".join(n_img) + " |")
    for key, label in STAT_FIELDS:
        lines.append(f"| {label} | " + " | ".join(_cell(columns[n][key]) for n in names) + " |")
    return "\n".join(lines)
