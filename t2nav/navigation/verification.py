"""Honest verification before STOP: a close, framed, freshly encoded view and its own threshold.

The navigator hands a target here once it is within ``stop_distance_m``. The check runs in
three moves (documented choices):

1. **Frame it.** The candidate's mask must not be cut by the left or right border of the
   frame. A cut on one side is fixed by turning toward it (a cut on the left: turn left), at
   most ``verify_max_turns`` times; turning back the way the last framing turn came would
   only oscillate, so the view is then judged as it is (the best achievable with discrete
   turns). A mask cut on both sides (wider than the frame at this range) or only at the top
   or bottom is as framed as turning can make it.
2. **Re-encode it.** The framed view is encoded again (:meth:`SceneGraph.reencode`, outside
   the scene graph's caching rules), so the score judged is that of this close view, folded
   into the candidate's belief with TeRM on and alone without.
3. **Judge it** against ``verify_score``, a threshold separate from ``approach_score`` and set
   on the train split (``t2nav calibrate``). Below it the candidate is rejected, except on
   the final guess, where the agent stops anyway. The stop is recorded as ``"verified"`` when
   the score passed the threshold (final guess or not) and as ``"final_guess"`` when it was
   accepted only because the agent was on its final guess
   (:data:`t2nav.core.record.STOP_KINDS`).

Introduced in notebook 05.
"""

from __future__ import annotations

import math

from t2nav.core.contracts import Action
from t2nav.core.record import Verification

__all__ = ["Verifier", "framing_turn", "replay_threshold"]


def framing_turn(bbox, frame_w: int) -> Action | None:
    """The turn that brings a side-cut mask into view, or None when none would help.

    Parameters
    ----------
    bbox : (row0, col0, row1, col1) half-open pixel box of the mask in the current frame
    frame_w : int, frame width in pixels

    Returns
    -------
    ``Action.TURN_LEFT`` (cut on the left), ``Action.TURN_RIGHT`` (cut on the right) or None
    (not cut at the sides, or cut at both).

    Introduced in notebook 05.
    """
    _, c0, _, c1 = bbox
    left, right = c0 <= 0, c1 >= frame_w
    if left == right:
        return None
    return Action.TURN_LEFT if left else Action.TURN_RIGHT


class Verifier:
    """The framing and judging state of the verification of one target at a time.

    Parameters
    ----------
    verify_score : float, accept at or above this decision score
    max_turns : int, framing turns allowed per target

    Attributes
    ----------
    turns : int, framing turns spent on the current target
    viewed : (node id, step) or None, the last view encoded for judging
    history : list of (t, node id, score, final_guess), every check with its unrounded score
        (:func:`replay_threshold` reads it)

    Introduced in notebook 05.
    """

    def __init__(self, verify_score: float, max_turns: int) -> None:
        self.verify_score = float(verify_score)
        self.max_turns = int(max_turns)
        self.history: list[tuple[int, int, float, bool]] = []
        self.new_target()

    def new_target(self) -> None:
        """Forget the framing of the previous target."""
        self.turns = 0
        self.last_turn: Action | None = None
        self.viewed: tuple[int, int] | None = None

    def next_turn(self, node, frame_w: int) -> Action | None:
        """The framing turn still to make for ``node`` (an ObjectNode in view), or None when
        its current view is the one to judge."""
        if node.visible_bbox is None or self.turns >= self.max_turns:
            return None
        turn = framing_turn(node.visible_bbox, frame_w)
        if turn is None or (self.last_turn is not None and turn != self.last_turn):
            return None
        return turn

    def turned(self, turn: Action) -> None:
        """Count a framing turn."""
        self.turns += 1
        self.last_turn = turn

    def mark_viewed(self, node_id: int, step: int) -> None:
        """The view of ``node_id`` at ``step`` was re-encoded for judging."""
        self.viewed = (int(node_id), int(step))

    def was_viewed(self, node_id: int, step: int) -> bool:
        """True when this step's view of ``node_id`` was re-encoded for judging."""
        return self.viewed == (int(node_id), int(step))

    def judge(
        self, step: int, node_id: int, score: float, final_guess: bool, bound: float = math.inf
    ) -> tuple[Verification, str | None]:
        """The check of ``node_id`` at ``step`` with its re-encoded decision ``score``;
        ``bound`` is the highest threshold TeRM's reading lets pass (issue 27; ``inf`` when it
        never objects): a score that passes fails when ``verify_score > bound``. The history
        keeps ``min(score, bound)``, which passes a replayed threshold exactly when this check
        would have (:func:`replay_threshold`).

        Returns
        -------
        (Verification, stop kind): the kind is ``"verified"``, ``"final_guess"`` or None
        (rejected, no STOP).
        """
        replay = min(float(score), float(bound))
        self.history.append((int(step), int(node_id), replay, bool(final_guess)))
        passed = bool(score >= self.verify_score) and bool(self.verify_score <= bound)
        ok = passed or bool(final_guess)
        check = Verification(int(step), int(node_id), round(float(score), 3), ok, bool(final_guess))
        kind = ("verified" if passed else "final_guess") if ok else None
        return check, kind


def replay_threshold(checks, verify_score: float, success_m: float = 1.0):
    """Where an episode run with ``verify_score = inf`` would have stopped at ``verify_score``.

    With an unreachable threshold every candidate the agent reaches is checked and rejected
    until the final guess. The same episode at a finite threshold follows the very same
    steps up to its first check whose score passes (nothing else reads the threshold), so its
    outcome is exact from the first run's checks alone.

    Parameters
    ----------
    checks : list of (t, score, final_guess, distance) in step order: the checks of the
        ``inf`` run, ``distance`` the geodesic distance from the agent to the goal's view
        points at step ``t``, metres
    verify_score : float
    success_m : float, success radius, metres

    Returns
    -------
    (t, kind, success): the stop step (None without a stop), ``"verified"`` /
    ``"final_guess"`` / ``"none"``, and whether the stop succeeds.

    Introduced in notebook 05.
    """
    for t, score, final_guess, dist in checks:
        passed = score >= verify_score
        if passed or final_guess:
            ok = dist is not None and float(dist) < success_m
            return int(t), ("verified" if passed else "final_guess"), bool(ok)
    return None, "none", False
