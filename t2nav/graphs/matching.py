"""Staged scene-graph / goal-graph matching (UniGoal's three stages, decided by overlap).

UniGoal compares the goal graph with the online scene graph and acts by how much they
overlap. The kit computes the overlap from labels, features and relations (not from exact
string ids, which in UniGoal's code make only one stage reachable):

- **node overlap**: fraction of goal nodes with a counterpart: the central node counts when
  a non-rejected scene node has its label; a context node when its label is in the scene;
- **edge overlap**: fraction of goal edges (context - relation - central) for which some
  candidate has a same-label neighbour in the same room within ``context_radius_m``;
- ``overlap = (matched nodes + matched edges) / (goal nodes + goal edges)``.

Stages: ``none`` (overlap 0: explore by frontiers), ``partial`` (overlap > 0 but no candidate
scores ``full_score`` or more: explore with frontiers pulled toward the matched evidence and
look closer at candidates), ``full`` (a candidate scores at least ``full_score``: approach and
verify it).

Candidate scores are :mod:`t2nav.graphs.scores`'s: appearance and context, and, for a
candidate whose verification view was judged, the re-identification score of that view
against the goal image (``MatchingConfig.reid``; dense Lite0 matching), where UniGoal's last
stage matches keypoints with LightGlue.

Introduced in notebook 05.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from t2nav.graphs.config import MatchingConfig
from t2nav.graphs.scores import candidate_scores

__all__ = ["MatchResult", "best_candidate", "match", "stage_for"]


@dataclass
class MatchResult:
    """Outcome of one matching call. Introduced in notebook 05."""

    stage: str
    overlap: float
    node_overlap: float
    edge_overlap: float
    scores: dict[int, float] = field(default_factory=dict)  # candidate node id -> score
    feat: dict[int, float] = field(default_factory=dict)
    ctx: dict[int, float] = field(default_factory=dict)
    best: int | None = None
    evidence_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    evidence_w: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def to_dict(self) -> dict:
        """JSON-friendly summary: stage, overlap, best candidate, scores (3 decimals)."""
        return {
            "stage": self.stage,
            "overlap": round(self.overlap, 3),
            "best": self.best,
            "scores": {str(k): round(v, 3) for k, v in sorted(self.scores.items())},
        }


def best_candidate(scores: dict[int, float]) -> int | None:
    """The node id with the highest score (ties: the smaller id); None for no scores.

    Introduced in notebook 05.
    """
    return min(scores, key=lambda k: (-scores[k], k)) if scores else None


def stage_for(overlap: float, scores: dict[int, float], full_score: float) -> str:
    """Matching stage from the graph overlap and the candidates' decision scores.

    ``none`` when ``overlap`` is 0, ``full`` when the best score is at least ``full_score``,
    ``partial`` otherwise.

    Introduced in notebook 05.
    """
    best = best_candidate(scores)
    if overlap <= 0.0:
        return "none"
    if best is not None and scores[best] >= full_score:
        return "full"
    return "partial"


def match(
    goal_graph,
    sg,
    occ=None,
    view_pose=None,
    rejected=(),
    beliefs=None,
    config: MatchingConfig | None = None,
) -> MatchResult:
    """Stage, overlap and candidate scores of the scene graph against the goal graph.

    Parameters
    ----------
    goal_graph : GoalGraph
    sg : SceneGraph
    occ : OccupancyMap, optional (same-room test)
    view_pose : (3,) float, the agent's pose for viewer-relative relations
    rejected : node ids already verified as wrong
    beliefs : dict node_id -> belief, optional; when given the stage is decided on beliefs
        (TeRM) instead of the instantaneous scores
    config : MatchingConfig, optional (default ``MatchingConfig()``): the candidate scores
        and ``full_score``, the score (or belief) at which the stage is ``full``

    Introduced in notebook 05.
    """
    cfg = config if config is not None else MatchingConfig()
    if goal_graph.label is None:
        return MatchResult("none", 0.0, 0.0, 0.0)
    cand = candidate_scores(goal_graph, sg, occ, view_pose, rejected, cfg)
    labels = sg.labels()
    n_nodes = 1 + len(goal_graph.context)
    matched_nodes = (1 if cand else 0) + sum(1 for c in goal_graph.context if c.label in labels)
    goal_edges = goal_graph.edges()
    matched_edges = 0
    if goal_edges:
        ctx_found: set[str] = set()
        for _, (_, _, _, used) in cand.items():
            ctx_found |= {sg.nodes[i].label for i in used}
        matched_edges = sum(1 for (lab, _, _) in goal_edges if lab in ctx_found)
    node_ov = matched_nodes / n_nodes
    edge_ov = matched_edges / len(goal_edges) if goal_edges else 0.0
    overlap = (matched_nodes + matched_edges) / (n_nodes + len(goal_edges))
    scores = {k: v[0] for k, v in cand.items()}
    decide = scores if beliefs is None else {k: beliefs.get(k, v) for k, v in scores.items()}
    best = best_candidate(decide)
    stage = stage_for(overlap, decide, cfg.full_score)
    ev_xy, ev_w = [], []
    ctx_labels = set(goal_graph.context_labels())
    for n in sg.nodes.values():
        if n.node_id in cand:
            ev_xy.append(n.position[:2])
            ev_w.append(max(decide[n.node_id], 0.3))
        elif n.label in ctx_labels:
            ev_xy.append(n.position[:2])
            ev_w.append(0.5)
    return MatchResult(
        stage,
        float(overlap),
        float(node_ov),
        float(edge_ov),
        scores=scores,
        feat={k: v[1] for k, v in cand.items()},
        ctx={k: v[2] for k, v in cand.items()},
        best=best,
        evidence_xy=np.array(ev_xy).reshape(-1, 2),
        evidence_w=np.array(ev_w, dtype=float),
    )
