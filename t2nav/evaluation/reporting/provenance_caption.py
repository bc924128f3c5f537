"""Where a table's numbers come from: the one home of the provenance sentence of every table.

Every table the kit writes states, from the result lines it was computed from (never from the
repository's state when the table is written, so that the tables regenerate byte for byte):

- the **split** (the lines' ``split``, e.g. ``embedded/val``);
- the **episode and house counts** of its runs (``scene_id`` is the house);
- the **commit** of its lines (their ``git_commit``, and whether ``tree_clean``), listing each
  commit with its number of lines when they disagree;
- the **interval kind** of each quantity it gives an interval for: a percentile bootstrap over
  episodes or over houses (house-clustered), with its resamples B, seed and level.

:func:`provenance_of` collects these from the runs; :class:`Provenance` renders them as one
sentence (:meth:`Provenance.text`, in the Markdown and LaTeX captions) and as a dict (the
JSON's ``provenance``, :meth:`Provenance.to_dict`).

Introduced in notebook 06.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from t2nav.evaluation.runs.folders import RUN_CONFIGS, by_perception
from t2nav.evaluation.runs.lines import line_key

__all__ = ["Interval", "Provenance", "bootstrap_intervals", "provenance_of"]

#: How each resampling unit is named in the caption, and what it resamples.
INTERVAL_KINDS = {
    "episodes": ("episode-level percentile bootstrap", "episodes resampled"),
    "houses": ("house-clustered percentile bootstrap", "whole houses resampled"),
}


@dataclass(frozen=True)
class Interval:
    """The interval a table gives for one quantity.

    Attributes
    ----------
    quantity : str, what the interval is of, e.g. "SR / SPL" or "Δ"
    kind : "episodes" or "houses", the unit the bootstrap resamples
    n_resamples : int, B
    seed : int
    level : float, e.g. 0.95

    Introduced in notebook 06.
    """

    quantity: str
    kind: str
    n_resamples: int
    seed: int
    level: float = 0.95

    def __post_init__(self) -> None:
        if self.kind not in INTERVAL_KINDS:
            raise ValueError(
                f"Interval.kind must be one of {sorted(INTERVAL_KINDS)}, got {self.kind!r}"
            )

    def text(self) -> str:
        """``"Δ: 95% house-clustered percentile bootstrap (whole houses resampled; B = 10000,
        seed 0)"``."""
        name, unit = INTERVAL_KINDS[self.kind]
        return (
            f"{self.quantity}: {100 * self.level:g}% {name}"
            f" ({unit}; B = {self.n_resamples}, seed {self.seed})"
        )

    def to_dict(self) -> dict[str, Any]:
        """The interval as JSON-ready values."""
        return {
            "quantity": self.quantity,
            "method": "percentile bootstrap",
            "resamples": self.kind,
            "n_resamples": int(self.n_resamples),
            "seed": int(self.seed),
            "level": float(self.level),
        }


@dataclass(frozen=True)
class Provenance:
    """Split, counts, commits and intervals of a table's lines.

    Attributes
    ----------
    splits : tuple of str, the lines' distinct ``split`` values
    runs : tuple of (perception, config, episodes, houses), one per run (result file)
    episodes, houses : int, distinct episodes and houses over all runs
    same_episodes : bool, every run holds the same episodes
    commits : tuple of (commit or "none", number of lines), most lines first
    dirty_lines, unknown_tree_lines : int, lines with ``tree_clean`` false / not recorded
    intervals : tuple of :class:`Interval` (empty: the table gives no intervals)

    Introduced in notebook 06.
    """

    splits: tuple[str, ...]
    runs: tuple[tuple[str, str, int, int], ...]
    episodes: int
    houses: int
    same_episodes: bool
    commits: tuple[tuple[str, int], ...]
    dirty_lines: int
    unknown_tree_lines: int
    intervals: tuple[Interval, ...] = ()

    def _counts_text(self) -> str:
        by_p: dict[str, list[str]] = {}
        for p, c, _, _ in self.runs:
            by_p.setdefault(p, []).append(c)
        listed = "; ".join(f"{p}: {', '.join(cs)}" for p, cs in by_p.items())
        n_runs = len(self.runs)
        head = f"{n_runs} run{'s' if n_runs != 1 else ''} ({listed})"
        where = f"{_count(self.episodes, 'episode')} in {_count(self.houses, 'house')}"
        if self.same_episodes:
            return f"{head}, {'each of ' if n_runs > 1 else ''}the same {where}"
        sizes = sorted(e for _, _, e, _ in self.runs)
        return (
            f"{head} of {sizes[0]}-{sizes[-1]} episodes, not all the same ({where} over all runs)"
        )

    def _commit_text(self) -> str:
        n_lines = sum(n for _, n in self.commits)
        if len(self.commits) == 1:
            commit, _ = self.commits[0]
            said = "no recorded commit" if commit == "none" else f"commit {commit}"
            out = f"all {n_lines} lines of {said}"
        else:
            listed = ", ".join(f"{c} ({n} lines)" for c, n in self.commits)
            out = f"{n_lines} lines of {len(self.commits)} different commits: {listed}"
        if self.dirty_lines:
            return out + f", {self.dirty_lines} of them from a dirty tree"
        if self.unknown_tree_lines:
            return out + f", tree state not recorded on {self.unknown_tree_lines} of them"
        return out + ", from a clean tree"

    def text(self) -> str:
        """The caption sentence: ``"Source: embedded/val, 240 episodes in 24 houses, ...".``"""
        split = ", ".join(self.splits) if self.splits else "no split recorded"
        intervals = "; ".join(i.text() for i in self.intervals) or "none"
        return (
            f"Source: {split}, {self._counts_text()}; {self._commit_text()}."
            f" Intervals: {intervals}."
        )

    def to_dict(self) -> dict[str, Any]:
        """The provenance as JSON-ready values, with :meth:`text` under ``"text"``."""
        return {
            "split": list(self.splits),
            "episodes": self.episodes,
            "houses": self.houses,
            "same_episodes": self.same_episodes,
            "runs": [
                {"perception": p, "config": c, "episodes": e, "houses": h}
                for p, c, e, h in self.runs
            ],
            "git_commits": {c: n for c, n in self.commits},
            "lines_dirty_tree": self.dirty_lines,
            "lines_tree_unknown": self.unknown_tree_lines,
            "intervals": [i.to_dict() for i in self.intervals],
            "text": self.text(),
        }


def provenance_of(
    runs: dict,
    configs: Sequence[str] | None = None,
    intervals: Sequence[Interval] = (),
) -> Provenance | None:
    """The :class:`Provenance` of the result lines a table is computed from.

    Parameters
    ----------
    runs : {perception: {config: lines}} or one run's {config: lines}
    configs : the configurations the table reads (default: all present), in table order
    intervals : the intervals the table gives

    Returns
    -------
    Provenance, or None when ``runs`` holds no line of ``configs`` (nothing to trace)

    Introduced in notebook 06.
    """
    per = by_perception(runs)
    rows, keys, houses, key_sets = [], set(), set(), set()
    commits: Counter = Counter()
    splits, dirty, unknown = set(), 0, 0
    for perception, p_runs in per.items():
        order = list(configs) if configs is not None else _ordered(p_runs)
        for cfg in order:
            lines = p_runs.get(cfg)
            if not lines:
                continue
            run_houses = {str(ln["scene_id"]) for ln in lines}
            run_keys = frozenset(line_key(ln) for ln in lines)
            rows.append((perception, cfg, len(run_keys), len(run_houses)))
            keys |= run_keys
            key_sets.add(run_keys)
            houses |= run_houses
            for ln in lines:
                commits[str(ln.get("git_commit") or "none")] += 1
                splits.add(str(ln.get("split", "?")))
                clean = ln.get("tree_clean")
                dirty += clean is False
                unknown += clean is None
    if not rows:
        return None
    ranked = sorted(commits.items(), key=lambda kv: (-kv[1], kv[0]))
    return Provenance(
        splits=tuple(sorted(splits)),
        runs=tuple(rows),
        episodes=len(keys),
        houses=len(houses),
        same_episodes=len(key_sets) == 1,
        commits=tuple(ranked),
        dirty_lines=dirty,
        unknown_tree_lines=unknown,
        intervals=tuple(intervals),
    )


def bootstrap_intervals(
    n_resamples: int, seed: int, means: str | None = "SR / SPL", delta: str | None = "Δ"
) -> tuple[Interval, ...]:
    """The intervals of a table of means and paired differences, as Table II gives them.

    ``means`` over episodes; ``delta`` over houses, with its episode-level interval ("ep.")
    beside it (:func:`~t2nav.evaluation.reporting.stats.clustered_difference`). A ``None``
    leaves that quantity out.

    Introduced in notebook 06.
    """
    out = []
    if means is not None:
        out.append(Interval(means, "episodes", n_resamples, seed))
    if delta is not None:
        out.append(Interval(delta, "houses", n_resamples, seed))
        out.append(Interval(f"{delta} 'ep.'", "episodes", n_resamples, seed))
    return tuple(out)


def _ordered(p_runs: dict) -> list[str]:
    known = [c for c in RUN_CONFIGS if c in p_runs]
    return known + sorted(c for c in p_runs if c not in known)


def _count(n: int, noun: str) -> str:
    """``"1 episode"``, ``"240 episodes"``."""
    return f"{n} {noun}{'' if n == 1 else 's'}"
