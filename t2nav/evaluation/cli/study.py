"""``t2nav study``: the readings study's train stages, by its pre-registered protocol.

- ``t2nav study plan`` prints the protocol (:mod:`t2nav.evaluation.study.protocol`): groups,
  candidates, subset and rule.
- ``t2nav study stage2 --stage1 REC --runs DIR --out FILE``: the headline configurations with
  stage 1's readings at ``verify_score = inf`` under both perceptions, every verify threshold of
  the protocol's grid replayed, the rule's choice per configuration and perception
  (:mod:`t2nav.evaluation.study.stage2`).
- ``t2nav study stage1 --runs DIR --out FILE``: runs the reference and every stage-1 candidate
  on the house-spanning train subset (wave 1, then wave 2 with its parents' winners), each into
  ``DIR/<group>/<candidate>.jsonl`` through the evaluation's runner (resumable; a finished
  folder is re-read without running anything), chooses by the rule and writes the record
  (commits, episodes, grid, rule, every candidate's summary, the winners) to ``FILE`` after
  every run, so an interrupted study loses nothing.

- ``t2nav study val --stage1 REC --stage2 REC --out ROOT``: the one val run of the
  pre-registered set (:mod:`t2nav.evaluation.study.val`), from a clean tree whose history holds
  both records' runs; ``--list`` prints it.

Stages 1 and 2 refuse ``val``: the study never tunes on it. Introduced in notebook 08.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from t2nav.evaluation.runs import datasets
from t2nav.evaluation.runs.gitinfo import run_provenance
from t2nav.evaluation.runs.job import build_job
from t2nav.evaluation.runs.runner import evaluate
from t2nav.evaluation.study import protocol as P
from t2nav.evaluation.study.select import RULE, choose, summarise
from t2nav.evaluation.study.stage2 import run_stage2
from t2nav.evaluation.study.subset import spanning
from t2nav.evaluation.study.val import check_records, ordered, val_plan


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="t2nav study", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("plan", help="print the pre-registered protocol")
    s1 = sub.add_parser("stage1", help="choose each module's reading on train")
    s1.add_argument("--runs", required=True, help="folder of the runs (resumed)")
    s1.add_argument("--out", required=True, help="the selection record (JSON)")
    s1.add_argument("--workers", type=int, default=2)
    s1.add_argument("--split", default=P.SPLIT, help="train (default) or ci for a smoke run")
    s1.add_argument("--per-house", type=int, default=P.PER_HOUSE)
    s1.add_argument("--groups", default=None, help="comma-separated subset of the groups")
    s1.add_argument("--max-steps", type=int, default=None, help="override the world's budget")
    s1.add_argument("--no-progress", action="store_true")
    s2 = sub.add_parser("stage2", help="each headline configuration's verify threshold on train")
    s2.add_argument("--stage1", required=True, help="the stage-1 record (JSON)")
    s2.add_argument("--runs", required=True, help="folder of the runs (resumed)")
    s2.add_argument("--out", required=True, help="the stage-2 record (JSON)")
    s2.add_argument("--workers", type=int, default=2)
    s2.add_argument("--perceptions", default=None, help="comma-separated (default both)")
    s2.add_argument("--max-steps", type=int, default=None, help="override the budget (smoke)")
    s2.add_argument("--no-progress", action="store_true")
    v = sub.add_parser("val", help="the one val run of the pre-registered set")
    v.add_argument("--stage1", required=True)
    v.add_argument("--stage2", required=True)
    v.add_argument("--out", required=True, help="root of the spec/ and headline/ folders")
    v.add_argument("--workers", type=int, default=2)
    v.add_argument("--split", default="val", help="val; ci for a smoke run of the plan")
    v.add_argument("--limit", type=int, default=None, help="first N episodes (smoke runs only)")
    v.add_argument("--max-steps", type=int, default=None, help="override the budget (smoke)")
    v.add_argument("--list", action="store_true", help="print the plan and stop")
    v.add_argument("--no-progress", action="store_true")
    return ap


def _val(args) -> int:
    try:
        s1, s2 = check_records(args.stage1, args.stage2)
        plan = ordered(val_plan(s1, s2))
    except ValueError as err:
        raise SystemExit(f"t2nav study val: {err}") from err
    if args.split == "val" and (args.limit is not None or args.max_steps is not None):
        raise SystemExit("t2nav study val: --limit and --max-steps are for smoke runs")
    world = {} if args.max_steps is None else {"max_steps": int(args.max_steps)}
    out = Path(args.out)
    dataset = datasets.load_dataset("embedded", args.split, None)
    eps = dataset.episodes[: args.limit] if args.limit else dataset.episodes
    prov = run_provenance([out])
    if args.split == "val" and not args.list and prov.tree_clean is not True:
        raise SystemExit(f"t2nav study val: the tree is dirty ({', '.join(prov.dirty)}); commit")
    for r in plan:
        path = out / r["root"] / r["perception"] / r["explorer"] / f"{r['name']}.jsonl"
        if args.list:
            print(path, r["config"], r["overrides"])
            continue
        job = build_job(
            r["config"],
            "embedded",
            args.split,
            0,
            world,
            r["overrides"],
            perception=r["perception"],
        )
        t0 = time.time()
        lines = evaluate(
            job,
            eps,
            path,
            workers=args.workers,
            distractors=datasets.distractors_for("embedded", dataset),
            data_hashes=datasets.data_hashes_for("embedded", dataset),
            progress=not args.no_progress,
            provenance=prov,
        )
        s = summarise(lines)
        print(
            f"{path}: SR {100 * s['sr']:.1f} SPL {100 * s['spl']:.1f} ({time.time() - t0:.0f} s)",
            flush=True,
        )
    return 0


def _plan() -> int:
    print(f"protocol version {P.PROTOCOL_VERSION}: {P.SPLIT}, {P.PER_HOUSE} episodes per house,")
    print(f"perception {P.PERCEPTION}, explorer {P.EXPLORER}, today's thresholds")
    print(f"rule: {RULE}")
    print(f"reference: {P.REFERENCE[0]}")
    for group, spec in P.STAGE1.items():
        parent = f", inherits {spec['inherits']}'s winner" if spec["inherits"] else ""
        print(f"{group} (config {spec['config']}, wave {spec['wave']}{parent}):")
        for name, over in spec["candidates"]:
            print(f"  {name:<22} {over}")
    print(f"stage 2: {P.STAGE2}")
    return 0


class _Study:
    """The stage-1 runs of one invocation, and the record they build."""

    def __init__(self, args) -> None:
        self.args = args
        self.runs = Path(args.runs)
        self.out = Path(args.out)
        self.world = {} if args.max_steps is None else {"max_steps": args.max_steps}
        self.dataset = datasets.load_dataset("embedded", args.split, None)
        self.eps = spanning(self.dataset.episodes, args.per_house)
        self.prov = run_provenance([self.runs, self.out.resolve().parent])
        self.t0 = time.time()
        self.record = {
            "kind": "study_stage1",
            "protocol_version": P.PROTOCOL_VERSION,
            "split": args.split,
            "perception": P.PERCEPTION,
            "explorer": P.EXPLORER,
            "thresholds": "today's (AgentConfig defaults)",
            "per_house": args.per_house,
            "episodes": len(self.eps),
            "houses": len({e.scene_id for e in self.eps}),
            "keys": [f"{e.scene_id}/{e.episode_id}" for e in self.eps],
            "rule": RULE,
            "started_from": self.prov.git_commit,
            "reference": None,
            "groups": {},
            "chosen": {},
        }

    def run(self, config: str, overrides: dict, path: Path) -> dict:
        job = build_job(
            config, "embedded", self.args.split, 0, self.world, overrides, perception=P.PERCEPTION
        )
        lines = evaluate(
            job,
            self.eps,
            path,
            workers=self.args.workers,
            distractors=datasets.distractors_for("embedded", self.dataset),
            data_hashes=datasets.data_hashes_for("embedded", self.dataset),
            progress=not self.args.no_progress,
            provenance=self.prov,
        )
        row = summarise(lines)
        row.update(
            config=config,
            overrides=overrides,
            file=str(path),
            commit=",".join(sorted({str(ln["git_commit"]) for ln in lines})),
            tree_clean=all(ln["tree_clean"] is True for ln in lines),
            config_hash=",".join(sorted({str(ln["config_hash"]) for ln in lines})),
        )
        return row

    def save(self) -> None:
        rows = [self.record["reference"]] if self.record["reference"] else []
        for g in self.record["groups"].values():
            rows += g["candidates"]
        self.record["commits"] = sorted({c for r in rows for c in r["commit"].split(",")})
        self.record["tree_clean"] = all(r["tree_clean"] for r in rows)
        self.record["wall_s"] = round(time.time() - self.t0, 1)
        self.out.parent.mkdir(parents=True, exist_ok=True)
        self.out.write_text(json.dumps(self.record, indent=1))

    def group(self, name: str) -> dict:
        spec = P.STAGE1[name]
        inherited = None
        if spec["inherits"] is not None:
            parent = self.record["groups"].get(spec["inherits"])
            if parent is None:
                raise SystemExit(f"t2nav study: {name} needs {spec['inherits']} run first")
            inherited = parent["candidates"][parent["winner"]]["overrides"]
        rows = []
        for cand, over in P.candidates(name, inherited):
            row = self.run(spec["config"], over, self.runs / name / f"{cand}.jsonl")
            rows.append({"name": cand, **row})
            print(f"{name}/{cand}: SR {100 * row['sr']:.1f} SPL {100 * row['spl']:.1f}", flush=True)
            self.record["groups"][name] = {"module": spec["module"], "candidates": rows}
            self.save()
        win = choose(rows)
        self.record["groups"][name] = {"module": spec["module"], "candidates": rows, "winner": win}
        self.save()
        return self.record["groups"][name]


def _stage1(args) -> int:
    if args.split == "val":
        raise SystemExit("t2nav study: never tune on val; stage 1 runs on train (or ci)")
    study = _Study(args)
    wanted = list(P.STAGE1) if args.groups is None else args.groups.split(",")
    unknown = [g for g in wanted if g not in P.STAGE1]
    if unknown:
        raise SystemExit(f"t2nav study: unknown groups {unknown}; see 't2nav study plan'")
    ref_name, ref_over = P.REFERENCE
    ref = study.run(
        ref_name,
        {"navigator.explorer": P.EXPLORER, **ref_over},
        study.runs / "reference" / f"{ref_name}.jsonl",
    )
    study.record["reference"] = {"name": ref_name, **ref}
    study.save()
    for wave in (1, 2):
        for name in wanted:
            if P.STAGE1[name]["wave"] == wave:
                study.group(name)
    for module in ("term", "tslc"):
        groups = [g for g, v in study.record["groups"].items() if v["module"] == module]
        if len(groups) == sum(P.STAGE1[g]["module"] == module for g in P.STAGE1):
            winners = [
                study.record["groups"][g]["candidates"][study.record["groups"][g]["winner"]]
                for g in groups
            ]
            i = choose(winners)
            study.record["chosen"][module] = {"group": groups[i], **winners[i]}
    study.save()
    print(json.dumps({m: (c["group"], c["name"]) for m, c in study.record["chosen"].items()}))
    return 0


def main(argv: list[str] | None = None) -> int:
    """``t2nav study``. Introduced in notebook 08."""
    args = _parser().parse_args(argv)
    if args.cmd == "plan":
        return _plan()
    if args.cmd == "val":
        return _val(args)
    if args.cmd == "stage2":
        perceptions = None if args.perceptions is None else args.perceptions.split(",")
        try:
            run_stage2(
                args.stage1,
                args.runs,
                args.out,
                args.workers,
                perceptions,
                progress=not args.no_progress,
                max_steps=args.max_steps,
            )
        except ValueError as err:
            raise SystemExit(f"t2nav study stage2: {err}") from err
        return 0
    return _stage1(args)
