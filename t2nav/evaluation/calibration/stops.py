"""Stops the agent can stand behind: how a threshold's stops fare, episode by episode.

For one verify threshold replayed exactly (:func:`t2nav.navigation.verification.replay_threshold`)
on calibration runs (:mod:`t2nav.evaluation.calibration.episodes`):

- **verified precision**: successes among the verified stops (the stops the threshold itself
  accepted, not the final guesses);
- **verified recall**: successful verified stops among the episodes where the agent reached
  the goal, i.e. came within 1.0 m (geodesic) of the goal's view points at some step up to its
  stop (from the world positions of the run; ``reached_t`` of the replay data). A successful
  stop is within 1.0 m, so it reached the goal: the recall lies in [0, 1]. None when the runs
  carry no ``reached_t`` (lines of an older kit);
- **share of successes from final guesses**: final-guess successes / all successes.

Introduced in notebook 06.
"""

from __future__ import annotations

from collections.abc import Sequence

from t2nav.navigation.verification import replay_threshold

__all__ = ["stop_outcome", "stop_summary"]


def stop_outcome(run: dict, tau: float, success_m: float = 1.0) -> dict:
    """How the run ``run`` (:func:`~t2nav.evaluation.calibration.episodes.replay_data`) ends at
    verify threshold ``tau``.

    Returns
    -------
    dict with ``t`` (stop step or None), ``kind`` (``"verified"`` / ``"final_guess"`` /
    ``"none"``), ``success`` (bool) and ``reached`` (bool, or None without ``reached_t``):
    the goal was within ``success_m`` at some step up to the stop (the whole run without one)

    Introduced in notebook 06.
    """
    t, kind, ok = replay_threshold(run["checks"], tau, success_m)
    reached = None
    if "reached_t" in run:
        first = run["reached_t"]
        reached = first is not None and (t is None or int(first) <= t)
    return {"t": t, "kind": kind, "success": bool(ok), "reached": reached}


def _ratio(num: int, den: int) -> float | None:
    return num / den if den else None


def stop_summary(outcomes: Sequence[dict]) -> dict:
    """Verified precision / recall and the final guesses' share of successes of ``outcomes``
    (:func:`stop_outcome` of each episode).

    Returns
    -------
    dict of counts (``verified``, ``verified_ok``, ``reached``, ``successes``,
    ``guess_successes``; ``reached`` None when any outcome lacks it) and ratios
    (``verified_precision``, ``verified_recall``, ``guess_share``: float in [0, 1] or None)

    Introduced in notebook 06.
    """
    verified = [o for o in outcomes if o["kind"] == "verified"]
    ok = sum(o["success"] for o in verified)
    wins = sum(o["success"] for o in outcomes)
    guess_wins = sum(o["success"] for o in outcomes if o["kind"] == "final_guess")
    known = all(o["reached"] is not None for o in outcomes)
    reached = sum(bool(o["reached"]) for o in outcomes) if known else None
    return {
        "verified": len(verified),
        "verified_ok": int(ok),
        "reached": reached,
        "successes": int(wins),
        "guess_successes": int(guess_wins),
        "verified_precision": _ratio(ok, len(verified)),
        "verified_recall": None if reached is None else _ratio(ok, reached),
        "guess_share": _ratio(guess_wins, wins),
    }
