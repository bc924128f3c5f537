"""Candidate scores: how well a scene node of the goal's category matches the goal graph.

A candidate's score is ``w_feature * feat + (1 - w_feature) * ctx``:

- ``feat`` maps the cosine similarity of the candidate's feature with the goal feature linearly
  from ``[cos_lo, cos_hi]`` to [0, 1] (clipped), blended with the same ramp of the
  chromaticity-histogram similarity (weight ``w_colour``); a candidate without a feature gets
  0.5;
- ``ctx`` is the context agreement (:func:`context_agreement`): each goal context node found
  near the candidate (same label, same room, within ``context_radius_m``) earns 0.4, plus 0.6
  times the fraction of its relations to the central object that hold in the scene (``near``
  in 3-D, ``on`` / ``under`` from heights, ``left_of`` / ``right_of`` seen from the agent);
  ``ctx = earned / (number of goal context nodes)``; 0.5 when the goal has no context.
- with a re-identification score (``MatchingConfig.reid`` not ``"off"``; set on a node when
  its verification view is judged, :mod:`t2nav.perception.reid`), the score becomes
  ``(1 - w_reid) * score + w_reid * ramp(reid, reid_lo, reid_hi)``: the goal image's whole
  view against the agent's, beside appearance and context (the last matching stage, where
  UniGoal matches keypoints with LightGlue);
- a candidate that contradicts a support relation of the goal (the goal's object stands on a
  table, a table is seen next to the candidate but the candidate is on the floor) has its
  score halved: support is viewpoint-invariant and measured directly by depth, and it is
  often the only cue separating instances that look alike.

Introduced in notebook 05.
"""

from __future__ import annotations

import numpy as np

from t2nav.graphs.config import MatchingConfig
from t2nav.graphs.relations import line_of_sight, relation_holds

__all__ = ["candidate_scores", "context_agreement", "feature_score", "ramp"]


def ramp(cos: float, lo: float, hi: float) -> float:
    """``cos`` mapped linearly from ``[lo, hi]`` to [0, 1], clipped. Introduced in notebook 05."""
    return float(np.clip((cos - lo) / (hi - lo), 0.0, 1.0))


def feature_score(
    goal_feature,
    node_feature,
    cos_lo: float = MatchingConfig.cos_lo,
    cos_hi: float = MatchingConfig.cos_hi,
    goal_colour=None,
    node_colour=None,
    w_colour: float = MatchingConfig.w_colour,
    colour_lo: float = MatchingConfig.colour_lo,
    colour_hi: float = MatchingConfig.colour_hi,
) -> float:
    """Appearance score in [0, 1]; 0.5 without features.

    ``(1 - w_colour) * ramp(cos_feature) + w_colour * ramp(cos_colour)`` where ``ramp`` maps
    a cosine linearly from ``[lo, hi]`` to [0, 1] (clipped); without colour descriptors the
    feature term alone. Defaults are :class:`~t2nav.graphs.config.MatchingConfig`'s.

    Introduced in notebook 05.
    """
    if goal_feature is None or node_feature is None:
        return 0.5
    f = ramp(float(np.dot(goal_feature, node_feature)), cos_lo, cos_hi)
    if w_colour <= 0.0 or goal_colour is None or node_colour is None:
        return f
    c = ramp(float(np.dot(goal_colour, node_colour)), colour_lo, colour_hi)
    return (1.0 - w_colour) * f + w_colour * c


def context_agreement(
    goal_graph,
    sg,
    node,
    occ=None,
    view_pose=None,
    radius_m: float = MatchingConfig.context_radius_m,
    return_contradiction: bool = False,
):
    """Context agreement in [0, 1] of scene node ``node`` with the goal's context nodes.

    Each goal context node earns ``0.4 + 0.6 * (relations satisfied / relations known)`` from
    its best same-label scene neighbour (same room, within ``radius_m``), 0 without one.
    A support relation (``on`` / ``under``) that no such neighbour satisfies although one of
    them stands within 0.8 m horizontally is a *contradiction* (the goal's duck sits on a
    table, this one sits on the floor beside a table).

    Returns
    -------
    (score, matched) with ``matched`` the list of scene node ids credited, or
    (score, matched, contradicted) with ``return_contradiction``.

    Introduced in notebook 05.
    """
    if not goal_graph.context:
        return (0.5, [], False) if return_contradiction else (0.5, [])
    nodes = list(sg.nodes.values())
    res = _context(goal_graph, nodes, _plane(nodes), node, occ, view_pose, radius_m)
    return res if return_contradiction else res[:2]


def _plane(nodes) -> np.ndarray:
    """(n, 2) float: the (x, y) metres of ``nodes``."""
    return np.array([n.position[:2] for n in nodes], dtype=np.float64).reshape(-1, 2)


def _neighbours(nodes, xy: np.ndarray, node, occ, radius_m: float) -> list:
    """The nodes other than ``node`` within ``radius_m`` horizontally and in line of sight.

    The test is ``np.linalg.norm(dxy) <= radius_m``, as written; ``xy`` (n, 2), the nodes'
    (x, y), only spares it for nodes whose squared distance exceeds the radius by a relative
    1e-6, far beyond the few units in the last place by which the two computations of the
    same distance can differ, so the same nodes pass.
    """
    d = xy - node.position[:2]
    d2 = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
    out = []
    for i in np.flatnonzero(d2 <= (radius_m * (1.0 + 1e-6)) ** 2):
        n = nodes[int(i)]
        if (
            n.node_id != node.node_id
            and np.linalg.norm(n.position[:2] - node.position[:2]) <= radius_m
            and (occ is None or line_of_sight(occ, n.position[:2], node.position[:2]))
        ):
            out.append(n)
    return out


def _context(goal_graph, nodes, xy, node, occ, view_pose, radius_m: float):
    """:func:`context_agreement` (score, matched, contradicted) of ``node`` among ``nodes``
    (the scene graph's, in its order) with (x, y) ``xy`` (n, 2)."""
    ctx = goal_graph.context
    neigh = _neighbours(nodes, xy, node, occ, radius_m)
    earned, used, contradicted = 0.0, [], False
    for g in ctx:
        same = [n for n in neigh if n.label == g.label and n.node_id not in used]
        if not same:
            continue
        same.sort(key=lambda n: (np.linalg.norm(n.position - node.position), n.node_id))
        best_gain, best_n, support_ok, support_seen = -1.0, None, False, False
        for n in same:
            sat = [relation_holds(r, node, n, view_pose) for r in g.relations]
            known = [v for v in sat if v is not None]
            gain = 0.4 + 0.6 * (sum(known) / len(known)) if known else 1.0
            if any(v for r, v in zip(g.relations, sat) if r in ("on", "under")):
                support_ok = True
            support_seen |= relation_holds("support_seen", node, n, view_pose)
            if gain > best_gain:
                best_gain, best_n = gain, n
        if any(r in ("on", "under") for r in g.relations) and support_seen and not support_ok:
            contradicted = True
        earned += best_gain
        used.append(best_n.node_id)
    return earned / len(ctx), used, contradicted


def candidate_scores(
    goal_graph,
    sg,
    occ,
    view_pose,
    rejected=(),
    config: MatchingConfig | None = None,
):
    """Scores of every non-rejected scene node with the goal label.

    ``config`` (default :class:`~t2nav.graphs.config.MatchingConfig`) gives the weights, the
    ramps and the context radius.

    Returns
    -------
    dict node_id -> (score, feat, ctx, matched context ids)

    Introduced in notebook 05.
    """
    cfg = config if config is not None else MatchingConfig()
    out = {}
    if goal_graph.label is None:
        return out
    nodes = list(sg.nodes.values())
    xy = _plane(nodes) if goal_graph.context else None
    for node in sg.of_label(goal_graph.label):
        if node.node_id in rejected:
            continue
        f = feature_score(
            goal_graph.feature,
            node.feature,
            cfg.cos_lo,
            cfg.cos_hi,
            getattr(goal_graph, "colour", None),
            node.colour,
            cfg.w_colour,
            cfg.colour_lo,
            cfg.colour_hi,
        )
        if goal_graph.context:
            c, used, bad = _context(
                goal_graph, nodes, xy, node, occ, view_pose, cfg.context_radius_m
            )
        else:
            c, used, bad = 0.5, [], False
        score = cfg.w_feature * f + (1.0 - cfg.w_feature) * c
        if cfg.reid != "off" and node.reid is not None:
            r = ramp(float(node.reid), cfg.reid_lo, cfg.reid_hi)
            score = (1.0 - cfg.w_reid) * score + cfg.w_reid * r
        out[node.node_id] = (score * (0.5 if bad else 1.0), f, c, used)
    return out
