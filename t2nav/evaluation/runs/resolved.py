"""The resolved configuration of a result file, as YAML beside it.

Every result file ``<name>.jsonl`` of a run has ``<name>.config.yaml`` beside it
(:func:`config_path`; e.g. ``embedded_val/oracle/full.config.yaml``), written by
:func:`t2nav.evaluation.runs.runner.evaluate` when the run starts: the configuration name,
perception, split, seed, ``config_hash``, ``config_hash_rule`` and the full agent and world
configurations after every default, profile, ablation switch and ``--set`` override, with the
values chosen at build time resolved (:meth:`t2nav.agent.config.AgentConfig.resolved`: the
per-perception ``navigator.verify_score`` that ran, not None), nested as the dataclasses nest
(:func:`t2nav.core.overrides.to_dict`). The result lines' ``config_hash`` is the hash of
exactly these values under the file's rule: :func:`hash_of` rebuilds the two dataclasses from
the file (:func:`agent_of`, :func:`t2nav.core.overrides.from_dict`) and hashes them as the
runner does (:func:`t2nav.evaluation.runs.lines.config_hash`).

A file written before a field existed does not name it; :func:`agent_of` then gives the field
the value that reproduces the behaviour before it (:data:`t2nav.agent.canonical.BEFORE`, else
its default, which by that rule changes nothing), so a recorded configuration reruns as it ran
whatever defaults have changed since (:mod:`t2nav.evaluation.runs.provenance`).

Introduced in notebook 06.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from t2nav.agent.canonical import missing_as_before
from t2nav.agent.config import AgentConfig
from t2nav.agent.hashing import HASH_RULE
from t2nav.core.overrides import dump_yaml, from_dict, to_dict
from t2nav.evaluation.runs.lines import config_hash
from t2nav.worlds.config import WorldConfig

#: Suffix of the resolved-configuration file that replaces a result file's ``.jsonl``.
SUFFIX = ".config.yaml"


def config_path(out_path: str | os.PathLike) -> Path:
    """``<folder>/<name>.config.yaml`` of the result file ``<folder>/<name>.jsonl``.

    Introduced in notebook 06.
    """
    out = Path(out_path)
    return out.with_name(out.stem + SUFFIX)


def resolved_config(job) -> dict[str, Any]:
    """The resolved configuration of an :class:`~t2nav.evaluation.runs.job.EvalJob` (a dict).

    Introduced in notebook 06.
    """
    return {
        "config": job.config,
        "perception": job.perception,
        "split": job.split,
        "seed": int(job.seed),
        "config_hash": job.config_hash,
        "config_hash_rule": HASH_RULE,
        "agent": to_dict(_resolved(job.agent_config)),
        "world": to_dict(job.world_config),
    }


def _resolved(agent_config: Any) -> Any:
    """``agent_config.resolved()`` where the configuration has it (AgentConfig does)."""
    resolve = getattr(agent_config, "resolved", None)
    return resolve() if callable(resolve) else agent_config


def write_resolved(out_path: str | os.PathLike, job) -> Path:
    """Write :func:`resolved_config` of ``job`` beside the result file ``out_path``.

    Introduced in notebook 06.
    """
    path = config_path(out_path)
    path.parent.mkdir(parents=True, exist_ok=True)
    head = f"# Resolved configuration of {Path(out_path).name} (t2nav.evaluation.runs.resolved)\n"
    path.write_text(head + dump_yaml(resolved_config(job)), encoding="utf-8")
    return path


def read_resolved(path: str | os.PathLike) -> dict[str, Any]:
    """Read a resolved-configuration file (needs PyYAML).

    Raises
    ------
    ValueError
        If PyYAML is missing or the file is not a mapping with ``agent`` and ``world``.

    Introduced in notebook 06.
    """
    try:
        import yaml
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ValueError(
            f"{path}: reading it needs PyYAML (pip install pyyaml, or the dev extra)"
        ) from exc
    doc = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    if not isinstance(doc, dict) or not {"agent", "world"} <= set(doc):
        raise ValueError(f"{path}: expected a mapping with 'agent' and 'world'")
    return doc


def agent_of(doc: dict[str, Any], agent_default: Any = None) -> Any:
    """The agent configuration a resolved file records (``doc["agent"]`` set on
    ``agent_default``, default ``AgentConfig()``), each field it does not name at its value
    before that field existed (:data:`~t2nav.agent.canonical.BEFORE`).

    Raises
    ------
    ValueError
        A value its field cannot take, or an unknown field (the message names it).

    Introduced in notebook 06.
    """
    base = agent_default if agent_default is not None else AgentConfig()
    return from_dict(base, missing_as_before(doc.get("agent") or {}))


def rule_of(doc: dict[str, Any], source: str = "resolved configuration") -> int:
    """The hash rule of a resolved file: ``config_hash_rule``, 1 for a file without it.

    Introduced in notebook 06.
    """
    rule = doc.get("config_hash_rule", 1)
    if not isinstance(rule, int) or isinstance(rule, bool):
        raise ValueError(f"{source}: field 'config_hash_rule' is {rule!r}, not a whole number")
    return rule


def hash_of(
    doc: dict[str, Any],
    agent_default: Any = None,
    world_default: Any = None,
    rule: int | None = None,
) -> str:
    """``config_hash`` of the agent and world configurations a resolved file holds, under
    ``rule`` (default: the file's own, :func:`rule_of`).

    ``agent_default`` / ``world_default`` are the dataclass instances the values are set on
    (default ``AgentConfig()`` and ``WorldConfig()``; :func:`agent_of`).

    Introduced in notebook 06.
    """
    agent = agent_of(doc, agent_default)
    world = from_dict(world_default if world_default is not None else WorldConfig(), doc["world"])
    return config_hash(agent, world, rule=rule_of(doc) if rule is None else rule)
