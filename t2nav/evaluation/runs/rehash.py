"""Re-hash a run folder's lines under the current hash rule, after checking the old one.

A result file of an older line schema (3) carries a ``config_hash`` of rule 1
(:mod:`t2nav.agent.hashing`), which left the per-perception verify threshold out. Its
resolved YAML records the configuration (:mod:`t2nav.evaluation.runs.resolved`). For each
``<perception>/<config>.jsonl``, :func:`rehash_file`:

1. reads the YAML and rebuilds the configuration that ran (:func:`~.resolved.agent_of`:
   fields added since take their earlier behaviour);
2. checks that it hashes, under the lines' rule, to every line's ``config_hash``, and refuses
   the file otherwise (the YAML does not describe those lines);
3. rewrites the lines at schema 4 (:data:`REHASHED_SCHEMA`, the schema that added
   ``config_hash_rule``; the fields of later schemas were never measured on those runs) with
   the rule-2 hash and ``config_hash_rule``, every other field unchanged, and the YAML with
   the resolved values that ran (the verify threshold instead of None) and ``rehashed_from``
   (the old rule and hash).

Both files are replaced atomically; a file already at the current rule is left alone, so a
second run changes nothing. ``t2nav provenance rehash --results DIR`` runs it.

Introduced in notebook 06.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from t2nav.agent.hashing import HASH_RULE
from t2nav.core.overrides import dump_yaml, from_dict, to_dict
from t2nav.evaluation.runs.lines import config_hash, dumps_line, fields_of
from t2nav.evaluation.runs.resolved import agent_of, config_path, read_resolved
from t2nav.worlds.config import WorldConfig

__all__ = ["REHASHED_SCHEMA", "read_json_lines", "rehash_file", "rehash_run"]

#: The schema of a re-hashed line: 4, the first with ``config_hash_rule``.
REHASHED_SCHEMA = 4


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def read_json_lines(path: str | os.PathLike) -> list[dict[str, Any]]:
    """The JSON objects of a file of JSON lines, whatever their schema (blank lines skipped).

    Raises
    ------
    ValueError
        A line that is not JSON (the message names the file and line).

    Introduced in notebook 06.
    """
    path = Path(path)
    out = []
    for i, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if raw.strip():
            try:
                out.append(json.loads(raw))
            except json.JSONDecodeError as exc:
                raise ValueError(f"{path}: line {i} is not JSON ({exc})") from exc
    return out


def _upgraded(line: dict[str, Any], new_hash: str, source: str) -> dict[str, Any]:
    """``line`` at :data:`REHASHED_SCHEMA`, with ``config_hash`` of :data:`HASH_RULE`."""
    fields = dict(line, schema=REHASHED_SCHEMA, config_hash=new_hash, config_hash_rule=HASH_RULE)
    names = fields_of(REHASHED_SCHEMA)
    missing = [f for f in names if f not in fields]
    extra = [f for f in fields if f not in names]
    if missing or extra:
        raise ValueError(f"{source}: fields missing {missing}, unknown {extra}")
    return {f: fields[f] for f in names}


def rehash_file(path: str | os.PathLike) -> tuple[bool, list[str]]:
    """Re-hash one result file and its YAML; ``(changed, problems)``.

    Introduced in notebook 06.
    """
    path = Path(path)
    lines = read_json_lines(path)
    yaml_path = config_path(path)
    if not lines:
        return False, [f"{path}: no lines"]
    if not yaml_path.is_file():
        return False, [f"{path}: no resolved configuration {yaml_path.name} beside it"]
    rules = {int(ln.get("config_hash_rule", 1)) for ln in lines}
    hashes = {ln.get("config_hash") for ln in lines}
    if len(rules) != 1 or len(hashes) != 1:
        return False, [f"{path}: lines of several hashes {sorted(map(str, hashes))} / rules"]
    rule, old_hash = rules.pop(), hashes.pop()
    if rule == HASH_RULE:
        return False, []
    doc = read_resolved(yaml_path)
    agent = agent_of(doc)
    world = from_dict(WorldConfig(), doc["world"])
    if config_hash(agent, world, rule=rule) != old_hash:
        return False, [
            f"{yaml_path}: hashes to {config_hash(agent, world, rule=rule)!r} under rule "
            f"{rule}, the lines' field 'config_hash' is {old_hash!r}; not rehashed"
        ]
    new_hash = config_hash(agent, world, rule=HASH_RULE)
    text = "".join(dumps_line(_upgraded(ln, new_hash, f"{path}")) + "\n" for ln in lines)
    new_doc = {
        "config": doc.get("config"),
        "perception": doc.get("perception"),
        "split": doc.get("split"),
        "seed": doc.get("seed"),
        "config_hash": new_hash,
        "config_hash_rule": HASH_RULE,
        "rehashed_from": {"config_hash": old_hash, "config_hash_rule": rule},
        "agent": to_dict(agent.resolved()),
        "world": to_dict(world),
    }
    head = (
        f"# Resolved configuration of {path.name} (t2nav.evaluation.runs.resolved), "
        f"re-hashed from rule {rule} (t2nav.evaluation.runs.rehash)\n"
    )
    _write_atomic(path, text)
    _write_atomic(yaml_path, head + dump_yaml(new_doc))
    return True, []


def rehash_run(run_dir: str | os.PathLike) -> tuple[list[Path], list[str]]:
    """:func:`rehash_file` on every ``<perception>/<config>.jsonl`` of ``run_dir``;
    ``(files changed, problems)``.

    Introduced in notebook 06.
    """
    run_dir = Path(run_dir)
    changed, problems = [], []
    files = sorted(run_dir.glob("*/*.jsonl")) + sorted(run_dir.glob("*.jsonl"))
    if not files:
        return [], [f"{run_dir}: no result files"]
    for path in files:
        done, why = rehash_file(path)
        problems += why
        if done:
            changed.append(path)
    return changed, problems
