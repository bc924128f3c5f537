"""What ``config_hash`` hashes, rule by rule: the configuration that runs, every leaf.

A result line records the rule its ``config_hash`` was computed by (``config_hash_rule``):

- **Rule 1** (lines of schema 3 and earlier, benchmarks v1-v3 as first shipped): the flat
  canonical view of :mod:`t2nav.agent.canonical`. It hashed ``navigator.verify_score = None``
  as None, so the per-perception threshold that ran (``VERIFY_SCORES``) was not covered: a run
  at another threshold could carry the same hash.
- **Rule 2** (schema 4, :data:`HASH_RULE`): :func:`resolved_view`, the whole configuration
  after :meth:`~t2nav.agent.config.AgentConfig.resolved` has filled in every value that is
  chosen when the agent is built (the per-perception verify threshold, the loop mode), with
  the learned detector's weights named by their content (their SHA-256, in place of the
  path). Every leaf that existed when the rule was defined enters, whatever its value, so any
  value that can change an action changes the hash, and an explicit override equal to the
  resolved default leaves it unchanged; a leaf added later enters where it differs from the
  behaviour before it, so that adding a field keeps every earlier hash. The inference
  backends stay out (:data:`~t2nav.agent.canonical.EXECUTION_FIELDS`): each line records
  them in ``versions``.

Introduced in notebook 06.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
from pathlib import Path
from typing import Any

from t2nav.agent.canonical import EXECUTION_FIELDS, before_value, canonical_view, inert
from t2nav.agent.rule2_leaves import RULE2_LEAVES
from t2nav.perception.components import NETWORK_DETECTORS

__all__ = ["HASH_RULE", "HASH_RULES", "resolved_view", "view_of", "weights_identity"]

#: The rule new lines are hashed by.
HASH_RULE = 2

#: Every rule this kit can check: rule -> what it hashes.
HASH_RULES = {
    1: "the flat canonical view of benchmark v1-v3 (verify_score unresolved)",
    2: "the resolved configuration, every leaf (per-perception values resolved)",
}


@functools.lru_cache(maxsize=8)
def _sha256(path: str, size: int, mtime_ns: int) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def weights_identity(detector) -> str | None:
    """``"sha256:<hex>"`` of the weights a network detector loads, or None (no network, or
    no such file: the detector would refuse to build).

    Parameters
    ----------
    detector : t2nav.perception.config.DetectorConfig

    Introduced in notebook 06.
    """
    if detector.name not in NETWORK_DETECTORS:
        return None
    try:
        path = detector.learned_weights()
    except ValueError:
        return None
    st = Path(path).stat()
    return "sha256:" + _sha256(str(path), st.st_size, st.st_mtime_ns)


def _plain(obj: Any) -> Any:
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item):  # numpy scalar
        return obj.item()
    return obj


def _leaves(obj: Any, prefix: str = "") -> dict[str, Any]:
    """``{dotted path: value}`` of every non-dataclass leaf of a dataclass tree."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        key = prefix + f.name
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            out.update(_leaves(value, key + "."))
        else:
            out[key] = _plain(value)
    return out


def _before(config: Any, section: str | None, name: str) -> Any:
    """The value of a leaf added after rule 2 that reproduces the behaviour before it."""
    holder = config if section is None else getattr(config, section)
    f = next(g for g in dataclasses.fields(holder) if g.name == name)
    return before_value(section, f)


def resolved_view(config) -> dict[str, Any]:
    """Rule 2's dict of an ``AgentConfig``: each leaf of :meth:`resolved` by dotted path.

    The leaves of :data:`~t2nav.agent.rule2_leaves.RULE2_LEAVES` enter whatever their value;
    a leaf added since enters only where it differs from :func:`_before` and acts (its switch
    is on, :func:`~t2nav.agent.canonical.inert`); the inference backends never
    (:data:`~t2nav.agent.canonical.EXECUTION_FIELDS`). A network detector's weights enter as
    ``detector.weights_identity`` (:func:`weights_identity`) instead of their path.

    Parameters
    ----------
    config : t2nav.agent.config.AgentConfig

    Returns
    -------
    dict of JSON types: ``{"__class__": "AgentConfig", "use_term": True, ...,
    "navigator.verify_score": 0.525, "detector.weights_identity": "sha256:...", ...}``

    Introduced in notebook 06.
    """
    res = config.resolved()
    execution = {f"{section}.{name}" for section, name in EXECUTION_FIELDS}
    known = set(RULE2_LEAVES)
    out: dict[str, Any] = {"__class__": type(res).__name__}
    for key, value in _leaves(res).items():
        if key in execution:
            continue
        if key in known:
            out[key] = value
            continue
        section, _, name = key.rpartition(".")
        section = section or None
        if value != _before(res, section, name) and not inert(res, section, name):
            out[key] = value
    identity = weights_identity(res.detector)
    out["detector.weights_identity"] = identity
    if identity is not None:  # the content runs, not the path (which differs by machine)
        out["detector.weights"] = None
    return out


def view_of(config, rule: int = HASH_RULE) -> dict[str, Any]:
    """The dict ``config_hash`` hashes for an ``AgentConfig`` under ``rule`` (:data:`HASH_RULES`).

    Raises
    ------
    ValueError
        An unknown rule (the message names it).

    Introduced in notebook 06.
    """
    if rule == 1:
        return canonical_view(config)
    if rule == 2:
        return resolved_view(config)
    raise ValueError(f"config_hash_rule is {rule!r}; this kit knows rules {sorted(HASH_RULES)}")
