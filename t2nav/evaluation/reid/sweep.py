"""The train sweep behind the dense matcher's settings (:class:`~t2nav.perception.reid.config.
ReidConfig`): Lite0 block, input scale, cosine floor and RANSAC threshold, each combination's
goal-against-twin and goal-against-other AUC on the pairs of a ``t2nav reid measure`` file.

One Lite0 pass per image and scale gives every block's grid
(:func:`~t2nav.perception.reid.maps.lite0_grids`); the goal image's grids are computed once.

Introduced in notebook 04.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np

from t2nav.evaluation.reid.pairs import ReidPair, render_pair
from t2nav.evaluation.reid.roc import auc
from t2nav.perception.reid.dense import dense_inliers
from t2nav.perception.reid.maps import lite0_grids

__all__ = ["DENSE_GRID", "pairs_from_rows", "sweep_dense"]

#: The swept values.
DENSE_GRID = {
    "scale": (2.0, 3.0),
    "block": (4, 7, 10, 14),
    "min_cos": (0.4, 0.5, 0.6),
    "ransac_cells": (1.0, 1.5, 2.5),
}


def pairs_from_rows(rows: list[dict]) -> list[ReidPair]:
    """The :class:`ReidPair` s of a measure file's rows. Introduced in notebook 04."""
    names = [f.name for f in dataclasses.fields(ReidPair)]
    return [ReidPair(**{k: tuple(r[k]) if k == "position" else r[k] for k in names}) for r in rows]


def sweep_dense(dataset, world, pairs, grid: dict | None = None, log=None) -> list[dict]:
    """AUCs of every combination of ``grid`` (default :data:`DENSE_GRID`), best twin AUC first.

    Introduced in notebook 04.
    """
    grid = grid or DENSE_GRID
    combos = list(itertools.product(*(grid[k] for k in DENSE_GRID)))
    goals: dict = {}
    counts = {c: [] for c in combos}
    for n, p in enumerate(pairs):
        im = render_pair(world, dataset, p)
        for scale in grid["scale"]:
            key = (p.goal_key, p.goal_image, scale)
            if key not in goals:
                goals[key] = lite0_grids(im.goal_rgb, scale, grid["block"])
            view = lite0_grids(im.rgb, scale, grid["block"])
            for c in combos:
                if c[0] == scale:
                    g, v = goals[key][c[1]], view[c[1]]
                    counts[c].append(dense_inliers(g, v, c[2], c[3])[1])
        if log is not None and (n + 1) % 50 == 0:
            log(f"{n + 1}/{len(pairs)} pairs swept")
    kind = np.array([p.kind for p in pairs])
    out = []
    for c, v in counts.items():
        v = np.asarray(v, float)
        row = dict(zip(DENSE_GRID, c))
        for against in ("twin", "other"):
            pos, neg = v[kind == "true"], v[kind == against]
            row[f"auc_{against}"] = round(auc(pos, neg), 4) if len(pos) and len(neg) else None
        out.append(row)
    return sorted(out, key=lambda r: (-(r["auc_twin"] or 0), -(r["auc_other"] or 0)))
