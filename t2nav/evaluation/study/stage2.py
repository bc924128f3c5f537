"""Stage 2's runs: the headline configurations at ``verify_score = inf``, and their record.

The configurations take the readings stage 1 chose (its record, ``chosen``): ``baseline`` the
explorer alone, ``term`` and ``tslc`` their module's winning overrides, ``full`` both. Each runs
under each perception on stage 1's episodes (the same keys, checked), into
``<runs>/<perception>/<config>.jsonl`` (resumable); the record is written after every run.

Introduced in notebook 08.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import replace
from pathlib import Path

from t2nav.evaluation.runs import datasets
from t2nav.evaluation.runs.gitinfo import run_provenance
from t2nav.evaluation.runs.job import build_job
from t2nav.evaluation.runs.runner import evaluate
from t2nav.evaluation.study import protocol as P
from t2nav.evaluation.study.select import RULE, summarise
from t2nav.evaluation.study.subset import spanning
from t2nav.evaluation.study.thresholds import choose_threshold, threshold_line, threshold_rows

__all__ = ["headline_overrides", "run_stage2"]


def headline_overrides(stage1: dict) -> dict[str, dict]:
    """``{config: overrides}`` of Table II's headline from a stage-1 record.

    Raises
    ------
    ValueError
        The record has not chosen both modules' readings.

    Introduced in notebook 08.
    """
    chosen = stage1.get("chosen", {})
    missing = [m for m in ("term", "tslc") if m not in chosen]
    if missing:
        raise ValueError(f"stage-1 record: field 'chosen' lacks {missing}; finish stage 1 first")
    base = {"navigator.explorer": P.EXPLORER}
    term = {**base, **chosen["term"]["overrides"]}
    tslc = {**base, **chosen["tslc"]["overrides"]}
    return {"baseline": base, "term": term, "tslc": tslc, "full": {**term, **tslc}}


def run_stage2(
    stage1_path: str,
    runs: str,
    out: str,
    workers: int = 2,
    perceptions=None,
    progress: bool = False,
    max_steps: int | None = None,
) -> dict:
    """Run stage 2 and write its record to ``out`` (see the module docstring); ``max_steps``
    overrides the world's budget (smoke runs; the record says so).

    Introduced in notebook 08.
    """
    text = Path(stage1_path).read_text()
    stage1 = json.loads(text)
    if stage1.get("split") == "val":
        raise ValueError(f"{stage1_path}: field 'split' is 'val'; the study never tunes on val")
    headline = headline_overrides(stage1)
    dataset = datasets.load_dataset("embedded", stage1["split"], None)
    eps = spanning(dataset.episodes, int(stage1["per_house"]))
    keys = [f"{e.scene_id}/{e.episode_id}" for e in eps]
    if keys != stage1["keys"]:
        raise ValueError(f"{stage1_path}: field 'keys' differs from today's subset of the split")
    runs_dir, out_path = Path(runs), Path(out)
    prov = run_provenance([runs_dir, out_path.resolve().parent])
    record = {
        "kind": "study_stage2",
        "protocol_version": P.PROTOCOL_VERSION,
        "stage1": str(stage1_path),
        "stage1_sha256": hashlib.sha256(text.encode()).hexdigest(),
        "stage1_commits": stage1.get("commits"),
        "split": stage1["split"],
        "explorer": P.EXPLORER,
        "episodes": len(eps),
        "houses": len({e.scene_id for e in eps}),
        "keys": keys,
        "verify_grid": list(P.VERIFY_GRID),
        "fixed": dict(P.STAGE2["fixed"]),
        "rule": RULE + "; then the lowest threshold",
        "started_from": prov.git_commit,
        "runs": {},
        "chosen": {},
    }
    world = {} if max_steps is None else {"max_steps": int(max_steps)}
    record["max_steps"] = max_steps
    t0 = time.time()
    for perception in perceptions or P.STAGE2["perceptions"]:
        for config in P.STAGE2["configs"]:
            over = {**headline[config], **P.STAGE2["fixed"], "navigator.verify_score": float("inf")}
            job = build_job(
                config, "embedded", stage1["split"], 0, world, over, perception=perception
            )
            lines = evaluate(
                replace(job, line_fn=threshold_line),
                eps,
                runs_dir / perception / f"{config}.jsonl",
                workers=workers,
                distractors=datasets.distractors_for("embedded", dataset),
                data_hashes=datasets.data_hashes_for("embedded", dataset),
                progress=progress,
                provenance=prov,
            )
            rows = threshold_rows(lines, P.VERIFY_GRID)
            best = choose_threshold(rows)
            name = f"{perception}/{config}"
            record["runs"][name] = {
                "overrides": {k: v for k, v in over.items() if k != "navigator.verify_score"},
                "at_inf": summarise(lines),
                "commit": ",".join(sorted({str(ln["git_commit"]) for ln in lines})),
                "tree_clean": all(ln["tree_clean"] is True for ln in lines),
                "rows": rows,
            }
            record["chosen"][name] = best["verify_score"]
            record["commits"] = sorted(
                {c for r in record["runs"].values() for c in r["commit"].split(",")}
            )
            record["wall_s"] = round(time.time() - t0, 1)
            out_path.parent.mkdir(parents=True, exist_ok=True)
            out_path.write_text(json.dumps(record, indent=1))
            print(
                f"{name}: verify {best['verify_score']:.3f} SR {100 * best['sr']:.1f} "
                f"SPL {100 * best['spl']:.1f}",
                flush=True,
            )
    return record
