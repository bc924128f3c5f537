"""The study's one val run: the pre-registered set, from the two train records.

Two roots under ``out`` (each read by :mod:`t2nav.evaluation.runs.study`, one baseline per
explorer and perception):

- ``spec/learned/<explorer>/<name>.jsonl``: the specification table. On both explorers at
  today's thresholds: the baseline, each stage-1 group's winner (``term.<reading>``,
  ``tslc.<response>``), today's readings where no winner already is one (``term.frame_mean_today``
  at TeRM's defaults, ``tslc.cumulative_blacklist``), and on ``kit`` the baseline with each of
  its three anti-loop rules switched off (``baseline.no_<rule>``).
- ``headline/<perception>/<explorer>/<name>.jsonl``: Table II's headline, ``baseline``,
  ``term``, ``tslc`` and ``full`` with the chosen readings at stage 2's thresholds (unigoal's
  for both explorers), under both perceptions.

Introduced in notebook 08.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from t2nav.evaluation.runs.gitinfo import is_ancestor, run_provenance
from t2nav.evaluation.runs.study import KIT_RULES
from t2nav.evaluation.study import protocol as P
from t2nav.evaluation.study.stage2 import headline_overrides

__all__ = ["KIT_SWITCHES", "check_records", "ordered", "val_plan"]

#: The kit explorer's anti-loop rules, each switched off in its own spec row.
KIT_SWITCHES = KIT_RULES

#: Today's readings: TeRM's frame_mean at its defaults, TSLC's cumulative blacklist.
TODAY = {
    "term.frame_mean_today": ("term", {"term.reading": "frame_mean", **P.TERM_POINTS["default"]}),
    "tslc.cumulative_blacklist": (
        "tslc",
        {"tslc.mode": "cumulative", "navigator.loop_response": "blacklist"},
    ),
}


def _winner(group: dict) -> dict:
    return group["candidates"][group["winner"]]


def val_plan(stage1: dict, stage2: dict) -> list[dict]:
    """Every val run: ``{"root", "perception", "explorer", "name", "config", "overrides"}``.

    Raises
    ------
    ValueError
        A record without every group's winner, or a stage-2 record without a threshold for a
        headline configuration (the message names the field).

    Introduced in notebook 08.
    """
    groups = stage1.get("groups", {})
    missing = [g for g in P.STAGE1 if "winner" not in groups.get(g, {})]
    if missing:
        raise ValueError(f"stage-1 record: field 'groups' has no winner for {missing}")
    plan = []
    for explorer in ("unigoal", "kit"):
        ex = {"navigator.explorer": explorer}
        rows = [("baseline", "baseline", {})]
        for g in P.STAGE1:
            over = {
                k: v
                for k, v in _winner(groups[g])["overrides"].items()
                if k != "navigator.explorer"
            }
            rows.append((g, P.STAGE1[g]["config"], over))
        winners = [r[2] for r in rows]
        for name, (config, over) in TODAY.items():
            if not any(
                all(w.get(k) == v for k, v in over.items()) and len(w) == len(over) for w in winners
            ):
                rows.append((name, config, over))
        if explorer == "kit":
            rows += [
                (f"baseline.no_{s[4:]}", "baseline", {f"navigator.{s}": False})
                for s in KIT_SWITCHES
            ]
        plan += [
            {
                "root": "spec",
                "perception": "learned",
                "explorer": explorer,
                "name": n,
                "config": c,
                "overrides": {**ex, **o},
            }
            for n, c, o in rows
        ]
    headline = headline_overrides(stage1)
    chosen = stage2.get("chosen", {})
    for perception in P.STAGE2["perceptions"]:
        for config in P.STAGE2["configs"]:
            key = f"{perception}/{config}"
            if key not in chosen:
                raise ValueError(f"stage-2 record: field 'chosen' has no {key!r}")
            over = {k: v for k, v in headline[config].items() if k != "navigator.explorer"}
            for explorer in ("unigoal", "kit"):
                plan.append(
                    {
                        "root": "headline",
                        "perception": perception,
                        "explorer": explorer,
                        "name": config,
                        "config": config,
                        "overrides": {
                            "navigator.explorer": explorer,
                            **over,
                            "navigator.verify_score": float(chosen[key]),
                        },
                    }
                )
    return plan


#: The order the val runs go in: the headline on unigoal first, kit's rows last.
ORDER = (
    ("headline", "learned", "unigoal"),
    ("spec", "learned", "unigoal"),
    ("headline", "oracle", "unigoal"),
    ("headline", "learned", "kit"),
    ("headline", "oracle", "kit"),
    ("spec", "learned", "kit"),
)


def ordered(plan: list[dict]) -> list[dict]:
    """``plan`` in :data:`ORDER` (stable within a block). Introduced in notebook 08."""
    rank = {k: i for i, k in enumerate(ORDER)}
    return sorted(plan, key=lambda r: rank[(r["root"], r["perception"], r["explorer"])])


def check_records(stage1_path, stage2_path, root=None) -> tuple[dict, dict]:
    """Both train records, read and checked to precede this commit.

    Raises
    ------
    ValueError
        A record on val, a commit of a record's runs that is not an ancestor of ``HEAD`` or
        that is ``HEAD`` itself, runs from a dirty tree, or a stage-2 record computed from
        another stage-1 record (the message names the file and field).

    Introduced in notebook 08.
    """
    head = run_provenance(root=root).git_commit
    docs = []
    for path in (stage1_path, stage2_path):
        text = Path(path).read_text()
        doc = json.loads(text)
        if doc.get("split") == "val":
            raise ValueError(f"{path}: field 'split' is 'val'")
        for c in doc.get("commits") or []:
            if c == head or not is_ancestor(c, "HEAD", root=root):
                raise ValueError(f"{path}: field 'commits' has {c}, which does not precede HEAD")
        if doc.get("tree_clean", True) is not True or any(
            r.get("tree_clean") is False for r in doc.get("runs", {}).values()
        ):
            raise ValueError(f"{path}: runs from a dirty tree")
        docs.append((doc, text))
    (s1, t1), (s2, _) = docs
    if s2.get("stage1_sha256") != hashlib.sha256(t1.encode()).hexdigest():
        raise ValueError(f"{stage2_path}: field 'stage1_sha256' is not {stage1_path}'s")
    return s1, s2
