"""The study's selection rule, and the summary of a run it reads.

Introduced in notebook 08.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["RULE", "choose", "summarise"]

#: The rule in words, as the records state it.
RULE = (
    "best train SR@1m; candidates within one episode (1/n) of the best SR tie and the highest "
    "SPL@1m among them wins; a remaining tie goes to the candidate listed first"
)


def summarise(lines: Sequence[dict]) -> dict:
    """SR and SPL at 1 m (fractions), episodes, houses and stop kinds of one run's lines.

    Introduced in notebook 08.
    """
    n = len(lines)
    if n == 0:
        raise ValueError("summarise: a run without lines")
    kinds: dict[str, int] = {}
    for ln in lines:
        kinds[str(ln.get("stop_kind"))] = kinds.get(str(ln.get("stop_kind")), 0) + 1
    return {
        "n": n,
        "houses": len({ln["scene_id"] for ln in lines}),
        "sr": sum(bool(ln["success_1m"]) for ln in lines) / n,
        "spl": sum(float(ln["spl_1m"]) for ln in lines) / n,
        "twin_stops": sum(ln.get("failure") == "stopped_at_lookalike" for ln in lines),
        "steps": int(sum(int(ln["steps"]) for ln in lines)),
        "stop_kinds": dict(sorted(kinds.items())),
    }


def choose(rows: Sequence[dict]) -> int:
    """Index of the winner among ``rows`` (each with ``sr``, ``spl`` and ``n``) by :data:`RULE`.

    Raises
    ------
    ValueError
        No rows, or rows over different episode counts.

    Introduced in notebook 08.
    """
    if not rows:
        raise ValueError("choose: no candidates")
    ns = {int(r["n"]) for r in rows}
    if len(ns) != 1:
        raise ValueError(f"choose: candidates ran on different episode counts {sorted(ns)}")
    tol = 1.0 / ns.pop() + 1e-12
    best_sr = max(float(r["sr"]) for r in rows)
    tied = [i for i, r in enumerate(rows) if float(r["sr"]) >= best_sr - tol]
    best_spl = max(float(rows[i]["spl"]) for i in tied)
    return next(i for i in tied if float(rows[i]["spl"]) >= best_spl)
