"""Every re-identification candidate scored on every pair, with its CPU cost per call.

Candidates (each higher when the view shows the goal's instance):

- ``baseline``: the agent's crop-embedding + graph-context score
  (:mod:`~t2nav.evaluation.reid.baseline`), and its two parts ``baseline_feat`` (appearance)
  and ``baseline_ctx`` (context);
- ``place``: the whole-image Lite0 cosine (:mod:`t2nav.perception.reid.place`);
- ``dense``: mutual-nearest-neighbour Lite0 cell matches that one similarity transform
  explains (:mod:`t2nav.perception.reid.dense`);
- ``sift``, ``orb``: RANSAC-homography inliers of OpenCV keypoints
  (:mod:`t2nav.perception.reid.local`) at the agent's resolution, and ``*_hires`` against the
  view rendered at ``hires_factor`` times it.

Cost: CPU time (``time.process_time``) of the view's side of each call, with the goal
image's side (its Lite0 maps, its goal graph) computed once per goal image, as the agent
does once per episode; the goal side's cost is recorded apart (``goal_ms``). The baseline's
cost covers the whole look-around's detection and encoding, so it is not a per-call cost.

Introduced in notebook 04.
"""

from __future__ import annotations

import math
import time

from t2nav.evaluation.reid.baseline import baseline_score, goal_graph_of
from t2nav.evaluation.reid.config import ReidPairsConfig
from t2nav.evaluation.reid.pairs import render_pair
from t2nav.perception.reid.dense import dense_inliers, dense_maps
from t2nav.perception.reid.local import local_match
from t2nav.perception.reid.place import place_cosine, place_maps

__all__ = ["CANDIDATES", "LOCAL_METHODS", "score_pairs"]

#: The keypoint methods measured: AKAZE is not in OpenCV 5's main modules (the kit's 5.1).
LOCAL_METHODS = ("sift", "orb")
#: Every candidate's name, in report order.
CANDIDATES = (
    ("baseline", "baseline_feat", "baseline_ctx", "place", "dense")
    + LOCAL_METHODS
    + tuple(f"{m}_hires" for m in LOCAL_METHODS)
)


def _ms(t0: float) -> float:
    return round(1000.0 * (time.process_time() - t0), 3)


def _goal_side(world, dataset, pair, im, detector, encoder, cache: dict):
    key = (pair.goal_key, pair.goal_image)
    if key not in cache:
        ms = {}
        t0 = time.process_time()
        maps = (place_maps(im.goal_rgb), dense_maps(im.goal_rgb))
        ms["lite0_maps"] = _ms(t0)
        t0 = time.process_time()
        gg = goal_graph_of(im.goal_rgb, im.goal_depth, im.goal_hfov_deg, detector, encoder)
        ms["goal_graph"] = _ms(t0)
        cache[key] = (maps, gg, ms)
    return cache[key]


def _spin(world, pair, im, cfg: ReidPairsConfig):
    step = 2 * math.pi / max(int(cfg.spin_views), 1)
    frames = []
    for k in range(1, int(cfg.spin_views)):
        yaw = pair.yaw + k * step
        rgb, depth, _ = world.render_agent_view(pair.position, yaw, scene_id=pair.scene_id)
        frames.append((rgb, depth, yaw))
    frames.append((im.rgb, im.depth, pair.yaw))
    return frames


def score_pairs(dataset, world, pairs, detector, encoder, cfg=None, log=None) -> list[dict]:
    """One row per pair: its fields, every candidate's score, the cost of each call (ms).

    ``log(message)`` is called every 20 pairs when given. Introduced in notebook 04.
    """
    cfg = cfg or ReidPairsConfig()
    cache: dict = {}
    rows = []
    for n, pair in enumerate(pairs):
        im = render_pair(world, dataset, pair, cfg)
        gmaps, gg, goal_ms = _goal_side(world, dataset, pair, im, detector, encoder, cache)
        scores, ms, extra = {}, {}, {}
        t0 = time.process_time()
        scores["place"] = place_cosine(gmaps[0], place_maps(im.rgb))
        ms["place"] = _ms(t0)
        t0 = time.process_time()
        matches, inliers = dense_inliers(gmaps[1], dense_maps(im.rgb))
        scores["dense"], extra["dense_matches"] = float(inliers), matches
        ms["dense"] = _ms(t0)
        for m in LOCAL_METHODS:
            for name, view in ((m, im.rgb), (f"{m}_hires", im.hires_rgb)):
                t0 = time.process_time()
                lm = local_match(im.goal_rgb, view, m)
                ms[name] = _ms(t0)
                scores[name] = float(lm.inliers)
                extra[name] = [lm.keypoints_goal, lm.keypoints_view, lm.matches]
        t0 = time.process_time()
        frames = _spin(world, pair, im, cfg)
        b = baseline_score(gg, frames, im.mask, detector, encoder, world.config)
        ms["baseline"] = _ms(t0)
        scores.update(baseline=b.score, baseline_feat=b.feat, baseline_ctx=b.ctx)
        row = pair.to_dict()
        row.update(
            scores={k: round(float(v), 6) for k, v in scores.items()},
            ms=ms,
            goal_ms=goal_ms,
            found=b.found,
            goal_label=gg.label,
            mask_px=int(im.mask.sum()),
            keypoints_matches=extra,
        )
        rows.append(row)
        if log is not None and (n + 1) % 20 == 0:
            log(f"{n + 1}/{len(pairs)} pairs scored")
    return rows
