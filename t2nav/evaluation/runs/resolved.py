"""The resolved configuration of a result file, as YAML beside it.

Every result file ``<name>.jsonl`` of a run has ``<name>.config.yaml`` beside it
(:func:`config_path`; e.g. ``embedded_val/oracle/full.config.yaml``), written by
:func:`t2nav.evaluation.runs.runner.evaluate` when the run starts: the configuration name,
perception, split, seed, ``config_hash`` and the full agent and world configurations after
every default, profile, ablation switch and ``--set`` override (nested as the dataclasses
nest, :func:`t2nav.core.overrides.to_dict`). The result lines' ``config_hash`` is the hash of
exactly these values: :func:`hash_of` rebuilds the two dataclasses from the file
(:func:`t2nav.core.overrides.from_dict`) and hashes them as the runner does
(:func:`t2nav.evaluation.runs.lines.config_hash`).

Introduced in notebook 06.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from t2nav.agent.canonical import missing_as_before
from t2nav.agent.config import AgentConfig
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
        "agent": to_dict(job.agent_config),
        "world": to_dict(job.world_config),
    }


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


def hash_of(doc: dict[str, Any], agent_default: Any = None, world_default: Any = None) -> str:
    """``config_hash`` of the agent and world configurations a resolved file holds.

    ``agent_default`` / ``world_default`` are the dataclass instances the values are set on
    (default ``AgentConfig()`` and ``WorldConfig()``). A field the file lacks, added to the
    kit after it was written, takes its old-behaviour value
    (:func:`t2nav.agent.canonical.missing_as_before`).

    Introduced in notebook 06.
    """
    agent_doc = missing_as_before(doc["agent"])
    agent = from_dict(agent_default if agent_default is not None else AgentConfig(), agent_doc)
    world = from_dict(world_default if world_default is not None else WorldConfig(), doc["world"])
    return config_hash(agent, world)
