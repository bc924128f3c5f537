"""Provenance of a run folder's lines: they name known commits and rerun identically.

Three checks make ``t2nav provenance check`` (CI's ``.ci/provenance.sh``,
:func:`t2nav.evaluation.cli.provenance.check_run`); the first two are here:

a. **Commits** (:func:`check_commits`): every line records a ``git_commit`` that is a commit
   of this repository and an ancestor of ``HEAD``, and ``tree_clean`` true.
b. **Reruns** (:func:`stratified_sample`, :func:`check_reruns`): per perception and
   configuration at least ``per_config`` episodes, chosen by a seeded rule that first takes
   episodes of each stratum that exists (TSLC fired; TeRM changed the outcome, i.e.
   ``term`` against ``baseline`` or ``full`` against ``tslc`` differ in success; TSLC changed
   it; each stop kind; look-alike; success and failure), rerun to exactly the same lines
   apart from timing, machine description and provenance fields
   (:func:`t2nav.evaluation.runs.lines.deterministic_view` with ``provenance=False``). A
   shipped line of an older readable schema (4) is compared on its own fields: the fields a
   later schema added (:func:`~t2nav.evaluation.runs.lines.added_since`) and ``schema``
   itself are left out where the shipped line lacks them, every other field must match.
c. **Tables** (:func:`t2nav.evaluation.reporting.paper_tables.check_tables`): ``tables/``
   regenerates byte for byte from the lines with the arguments in its ``params.json``.

Each check returns a list of problems (empty: passed), each naming file, episode and field.

Introduced in notebook 06.
"""

from __future__ import annotations

import dataclasses
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from t2nav.core.overrides import apply_overrides, from_dict
from t2nav.evaluation.runs import datasets
from t2nav.evaluation.runs.datasets import episode_key
from t2nav.evaluation.runs.gitinfo import RunProvenance, commit_known, is_ancestor
from t2nav.evaluation.runs.job import build_job
from t2nav.evaluation.runs.lines import added_since, deterministic_view, line_key
from t2nav.evaluation.runs.resolved import agent_of, config_path, hash_of, read_resolved
from t2nav.evaluation.runs.runner import evaluate
from t2nav.perception.backends import BACKENDS
from t2nav.worlds.config import WorldConfig

#: A rerunner: ``(perception, config, lines, workers) -> rerun lines`` of those episodes.
Rerunner = Callable[[str, str, list, int], list]


def check_commits(runs: dict[str, dict[str, list]]) -> list[str]:
    """Problems with the recorded commits of ``{perception: {config: lines}}``.

    Introduced in notebook 06.
    """
    problems, verdict = [], {}
    for perception, p_runs in runs.items():
        for cfg, lines in p_runs.items():
            for ln in lines:
                where = f"{perception}/{cfg}.jsonl {line_key(ln)}"
                commit = ln.get("git_commit")
                if not commit:
                    problems.append(f"{where}: field 'git_commit' is {commit!r}")
                    continue
                if commit not in verdict:
                    verdict[commit] = commit_known(commit) and is_ancestor(commit)
                if not verdict[commit]:
                    problems.append(
                        f"{where}: field 'git_commit' is {commit!r}, not a commit "
                        "in the history of HEAD"
                    )
                if ln.get("tree_clean") is not True:
                    problems.append(
                        f"{where}: field 'tree_clean' is {ln.get('tree_clean')!r} "
                        "(computed from uncommitted code)"
                    )
    return problems


def _success(lines) -> dict[str, bool]:
    return {line_key(ln): bool(ln["success_1m"]) for ln in lines}


def _changed(p_runs: dict[str, list], pairs) -> set[str]:
    out: set[str] = set()
    for a, b in pairs:
        if a in p_runs and b in p_runs:
            sa, sb = _success(p_runs[a]), _success(p_runs[b])
            out |= {k for k in sa if k in sb and sa[k] != sb[k]}
    return out


def strata(p_runs: dict[str, list], config: str) -> list[tuple[str, set[str], int]]:
    """``(name, episode keys, picks)`` of the strata of ``config``'s lines, in pick order.

    Introduced in notebook 06.
    """
    lines = p_runs[config]
    keys = {line_key(ln) for ln in lines}
    out = [
        ("TSLC fired", {line_key(ln) for ln in lines if ln["loop_detections"] > 0}, 2),
        ("TeRM changed the outcome", _changed(p_runs, (("term", "baseline"), ("full", "tslc"))), 2),
        ("TSLC changed the outcome", _changed(p_runs, (("tslc", "baseline"), ("full", "term"))), 1),
    ]
    for kind in ("verified", "final_guess", "none"):
        out.append((f"stop {kind}", {line_key(ln) for ln in lines if ln["stop_kind"] == kind}, 1))
    out.append(("look-alike", {line_key(ln) for ln in lines if ln["lookalike"]}, 1))
    out.append(("success", {line_key(ln) for ln in lines if ln["success_1m"]}, 1))
    out.append(("failure", {line_key(ln) for ln in lines if not ln["success_1m"]}, 1))
    return [(name, ks & keys, n) for name, ks, n in out]


def stratified_sample(p_runs: dict[str, list], per_config: int = 8, seed: int = 0) -> dict:
    """``{config: [episode keys]}``: each stratum's picks first, then seeded random ones.

    At least ``per_config`` keys per configuration (all of them when it has fewer lines; more
    when the strata need more), in file order.

    Introduced in notebook 06.
    """
    out = {}
    for i, (cfg, lines) in enumerate(sorted(p_runs.items())):
        rng = np.random.default_rng([int(seed), i])
        order = [line_key(ln) for ln in lines]
        chosen: set[str] = set()
        for _, keys, n in strata(p_runs, cfg):
            pool = sorted(keys - chosen)
            if pool:
                chosen |= set(rng.choice(pool, size=min(n, len(pool)), replace=False).tolist())
        rest = sorted(set(order) - chosen)
        extra = max(0, min(per_config, len(order)) - len(chosen))
        if extra:
            chosen |= set(rng.choice(rest, size=extra, replace=False).tolist())
        out[cfg] = [k for k in order if k in chosen]
    return out


def compare_lines(shipped: list, rerun: list, where: str) -> list[str]:
    """Problems where ``rerun`` differs from ``shipped`` (deterministic fields, by key).

    A shipped line of an older schema than its rerun is compared without ``schema`` and
    without the fields added since its schema that it lacks (a schema-4 line has no
    redundancy fields); a field the shipped line has is always compared.

    Introduced in notebook 06.
    """
    got = {line_key(ln): ln for ln in rerun}
    problems = []
    for ln in shipped:
        key = line_key(ln)
        if key not in got:
            problems.append(f"{where} {key}: not rerun")
            continue
        a = deterministic_view(ln, provenance=False)
        b = deterministic_view(got[key], provenance=False)
        if a.get("schema") != b.get("schema") and added_since(a.get("schema")):
            skip = {"schema"} | (set(added_since(a["schema"])) - set(a))
            a = {f: v for f, v in a.items() if f not in skip}
            b = {f: v for f, v in b.items() if f not in skip}
        diff = sorted(f for f in set(a) | set(b) if a.get(f) != b.get(f))
        for f in diff[:5]:
            problems.append(
                f"{where} {key}: field {f!r} is {a.get(f)!r} shipped, {b.get(f)!r} rerun"
            )
    return problems


def recorded_backends(lines: list) -> dict[str, str]:
    """The inference backends the lines ran with, as agent overrides.

    Lines record them in ``versions`` (``detector_backend``, ``encoder_backend``); lines
    from before the ONNX Runtime backend existed record none and ran on torch.

    Raises
    ------
    ValueError
        When the lines disagree on a backend (the message names both).

    Introduced in notebook 06.
    """
    out = {}
    for part in ("detector", "encoder"):
        seen = {str((ln.get("versions") or {}).get(f"{part}_backend", "torch")) for ln in lines}
        if len(seen) != 1:
            raise ValueError(f"the lines ran with several {part} backends: {sorted(seen)}")
        backend = seen.pop()
        if backend in BACKENDS:  # "none": the component runs no network
            out[f"{part}.backend"] = backend
    return out


def job_of_lines(
    lines: list,
    config: str,
    perception: str,
    split: str,
    episodes_root: str | None = None,
    scenes_dir: str | None = None,
    resolved: dict | None = None,
):
    """The embedded-dataset job that made ``lines``: their configuration, split, seed,
    perception and recorded inference backends (:func:`recorded_backends`).

    With ``resolved`` (the lines' ``<config>.config.yaml``, read), the agent and world
    configurations are the ones it records (:func:`~t2nav.evaluation.runs.resolved.agent_of`:
    a field added since takes its earlier behaviour), not today's defaults for ``config``, so
    lines rerun as they ran after a default has moved; the backends are still the lines'.

    Raises
    ------
    ValueError
        ``resolved`` names another configuration or perception than the lines, or its values
        do not hash to the lines' ``config_hash`` under their rule.

    Introduced in notebook 06.
    """
    job = build_job(
        config,
        "embedded",
        split,
        int(lines[0]["seed"]),
        episodes_root=episodes_root,
        scenes_dir=scenes_dir,
        perception=perception,
        agent_overrides=recorded_backends(lines),
    )
    if resolved is None:
        return job
    for key, want in (("config", config), ("perception", perception)):
        if resolved.get(key) != want:
            raise ValueError(f"resolved configuration: field {key!r} is {resolved.get(key)!r}")
    rule = int(lines[0].get("config_hash_rule", 1))
    if hash_of(resolved, rule=rule) != lines[0]["config_hash"]:
        raise ValueError(
            f"resolved configuration of {config!r} hashes to {hash_of(resolved, rule=rule)!r} "
            f"under rule {rule}, the lines' field 'config_hash' is {lines[0]['config_hash']!r}"
        )
    agent = apply_overrides(agent_of(resolved), recorded_backends(lines))
    world = from_dict(WorldConfig(), resolved["world"])
    return dataclasses.replace(job, agent_config=agent, world_config=world)


class SplitEpisodes:
    """The embedded splits' episodes, distractor counts and data hashes, each split read once.

    Introduced in notebook 06.
    """

    def __init__(self, episodes_root: str | None = None, scenes_dir: str | None = None) -> None:
        self.episodes_root, self.scenes_dir = episodes_root, scenes_dir
        self._splits: dict[str, tuple] = {}

    def of(self, lines: list) -> tuple[str, dict, dict, dict]:
        """``(split, episodes by key, distractors, data hashes)`` of the lines' split.

        Raises
        ------
        ValueError
            Lines of another dataset, or episodes no longer in the split.
        """
        label, split = str(lines[0]["split"]).split("/", 1)
        if label != "embedded":
            raise ValueError(f"reruns cover the embedded dataset only, not {label!r}")
        if split not in self._splits:
            dataset = datasets.load_dataset("embedded", split, self.episodes_root, self.scenes_dir)
            self._splits[split] = (
                {episode_key(e): e for e in dataset.episodes},
                datasets.distractors_for("embedded", dataset, self.scenes_dir),
                datasets.data_hashes_for("embedded", dataset, self.scenes_dir),
            )
        by_key, distractors, hashes = self._splits[split]
        missing = [line_key(ln) for ln in lines if line_key(ln) not in by_key]
        if missing:
            raise ValueError(f"episodes {missing[:3]} are not in the {split!r} split any more")
        return split, by_key, distractors, hashes

    def rerun(self, job, lines: list, workers: int) -> list:
        """The lines' episodes rerun now by ``job``, into a temporary file."""
        _, by_key, distractors, hashes = self.of(lines)
        with tempfile.TemporaryDirectory() as tmp:
            return evaluate(
                job,
                [by_key[line_key(ln)] for ln in lines],
                Path(tmp) / "r.jsonl",
                workers=workers,
                progress=False,
                distractors=distractors,
                data_hashes=hashes,
                provenance=RunProvenance(None, None),
            )


def embedded_rerunner(
    scenes_dir: str | None = None,
    episodes_root: str | None = None,
    run_dir: str | Path | None = None,
) -> Rerunner:
    """The default rerunner: the lines' episodes of the shipped embedded split, rerun now.

    The job is rebuilt from the lines (configuration, split, seed, perception, and the
    inference backends recorded in ``versions``: :func:`recorded_backends`) and, where
    ``run_dir`` holds the file's resolved YAML, from the configuration it records
    (:func:`job_of_lines`); a changed configuration or episode data is reported as a
    difference in ``config_hash`` or ``data_hash``.

    Introduced in notebook 06.
    """
    splits = SplitEpisodes(episodes_root, scenes_dir)

    def rerun(perception: str, config: str, lines: list, workers: int) -> list:
        split = splits.of(lines)[0]
        doc = None
        if run_dir is not None:
            path = config_path(Path(run_dir) / perception / f"{config}.jsonl")
            doc = read_resolved(path) if path.is_file() else None
        job = job_of_lines(lines, config, perception, split, episodes_root, scenes_dir, doc)
        return splits.rerun(job, lines, workers)

    return rerun


def check_reruns(
    runs: dict[str, dict[str, list]],
    per_config: int = 8,
    seed: int = 0,
    workers: int = 1,
    rerunner: Rerunner | None = None,
    run_dir: str | Path | None = None,
) -> list[str]:
    """Rerun a :func:`stratified_sample` of every perception and configuration; problems.

    The default rerunner reads the resolved YAML files of ``run_dir`` (:func:`embedded_rerunner`).

    Introduced in notebook 06.
    """
    rerunner = rerunner or embedded_rerunner(run_dir=run_dir)
    problems = []
    for perception, p_runs in runs.items():
        for cfg, keys in stratified_sample(p_runs, per_config, seed).items():
            wanted = set(keys)
            lines = [ln for ln in p_runs[cfg] if line_key(ln) in wanted]
            where = f"{perception}/{cfg}.jsonl"
            try:
                rerun = rerunner(perception, cfg, lines, workers)
            except ValueError as exc:
                problems.append(f"{where}: cannot rerun ({exc})")
                continue
            problems += compare_lines(lines, rerun, where)
    return problems
