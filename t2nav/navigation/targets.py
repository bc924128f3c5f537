"""Which candidate the navigator heads for: the target rule and the final guess's scores.

Two pure functions of the navigator's state, kept apart from :class:`~t2nav.navigation.
navigator.Navigator` so that the rules read in one place (its module docstring states them):

- :func:`target_choice`: the non-rejected goal-category node with the highest decision score
  if that is >= ``approach_score`` or the node has no feature yet; the current target is kept
  unless another leads it by ``switch_margin``.
- :func:`final_guess_scores`: every goal-category candidate, rejected ones included, by the
  best of its current score, its score when rejected and (TeRM) its belief.
- :func:`goal_position`: where the matcher predicts the goal, for an explorer that uses it.

Introduced in notebook 05.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from t2nav.graphs.matching import best_candidate
from t2nav.graphs.scores import candidate_scores

__all__ = ["final_guess_scores", "goal_position", "target_choice"]


def target_choice(
    scores: dict[int, float],
    rejected: set[int],
    nodes: dict[int, Any],
    approach_score: float,
    switch_margin: float,
    current: int | None,
    keep_current: bool,
) -> tuple[str, int | None]:
    """The target rule on one step's decision scores.

    Parameters
    ----------
    scores : {node id: decision score}
    rejected : node ids never to target again (until the final guess)
    nodes : the scene graph's nodes (a node's ``feature`` None: seen too small to encode)
    approach_score, switch_margin : float, ``NavigatorConfig``'s
    current : int or None, the current target
    keep_current : bool, keep ``current`` whatever the scores (during the final guess)

    Returns
    -------
    (what, node): ``("keep", current)``, ``("switch", node)`` (to another target while one is
    held), ``("new", node)`` or ``("none", None)``.

    Introduced in notebook 05.
    """
    ok = {
        k: v
        for k, v in scores.items()
        if k not in rejected and (v >= approach_score or nodes[k].feature is None)
    }
    if current is not None and current in ok:
        best = best_candidate(ok)
        if best != current and ok[best] >= ok[current] + switch_margin:
            return "switch", best
        return "keep", current
    if keep_current and current is not None:
        return "keep", current
    if ok:
        return "new", best_candidate(ok)
    return "none", None


def final_guess_scores(
    goal_graph,
    sg,
    occ,
    pose,
    matching,
    reject_scores: dict[int, float],
    beliefs,
    score_filter: Callable[[dict], dict] | None,
) -> dict[int, float]:
    """``{node id: score}`` of every goal-category candidate for the final guess (empty when
    the goal has no label or no candidate is seen).

    Introduced in notebook 05.
    """
    if goal_graph.label is None:
        return {}
    all_scores = candidate_scores(goal_graph, sg, occ, pose, (), matching)
    if not all_scores:
        return {}
    best = {k: max(v[0], reject_scores.get(k, 0.0)) for k, v in all_scores.items()}
    if beliefs.use_term:
        best = {k: max(v, beliefs.belief(k, 0.0)) for k, v in best.items()}
    if score_filter is not None:
        best = score_filter(best)
    return best


def goal_position(match, rejected: set[int], nodes: dict[int, Any]) -> np.ndarray | None:
    """Where the matcher predicts the goal: its best non-rejected candidate's (2,) position in
    metres, or None (the goal position :mod:`t2nav.navigation.unigoal` is given).

    Introduced in notebook 05.
    """
    best = getattr(match, "best", None)
    if best is None or best in rejected or best not in nodes:
        return None
    return np.asarray(nodes[best].position, dtype=float)[:2]
