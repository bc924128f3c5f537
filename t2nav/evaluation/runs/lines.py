"""Per-episode result lines: their schema, the configuration hash, the line's JSON text.

One evaluation run writes one file of JSON lines, one object per episode (see
:data:`FIELDS`; the files themselves are :mod:`t2nav.evaluation.runs.files`). Choices made
here, each for a reason:

- **Determinism.** Every field but :data:`NONDETERMINISTIC_FIELDS` (wall time and the
  package versions, which describe the machine rather than the result) must be identical
  for the same seed and configuration whatever the number of workers;
  :func:`deterministic_view` is what tests and CI compare.
- **Configuration hash.** SHA-256 of the canonical JSON (sorted keys) of the *full*
  ``AgentConfig`` and ``WorldConfig`` dataclasses, first 16 hex digits (a config with a
  ``canonical_view(rule)`` method is hashed by that view, :mod:`t2nav.agent.hashing`). The
  run folder holds the same values as YAML (:mod:`t2nav.evaluation.runs.resolved`). A
  resumed run refuses a file written with another hash instead of mixing two configurations
  in one table.
- **Data hash.** Each line carries a hash of the episode, its goal and (embedded houses) the
  house spec it ran on, so results computed on since-regenerated data are refused on resume
  and caught by the shipped-results test instead of being mixed into a table.
- **Provenance.** Each line records the kit's git commit and whether its tree was clean
  when the run started (:mod:`t2nav.evaluation.runs.provenance`), so that a shipped result can be
  traced to committed code; these fields, like timing, are excluded from rerun comparisons.
- **Schema 2** adds ``perception``, ``stop_kind``, ``lookalike``, the loop ground truth
  (:mod:`t2nav.evaluation.metrics.loops`), ``git_commit`` and ``tree_clean``; files of another
  schema are refused when read (:func:`t2nav.evaluation.runs.files.read_results`).
- **Schema 3** adds ``success_0p2m`` / ``spl_0p2m`` (habitat-lab's default 0.2 m success
  distance), ``failure`` (the episode's class, :mod:`t2nav.evaluation.metrics.failures`),
  ``goal_frames_seen`` (agent frames in which the goal covered the "seen" pixel share, counted
  from an id pass only the scorer reads, :mod:`t2nav.evaluation.runs.visibility`) and
  ``goal_reached`` (the agent came within 1.0 m of a goal view point at some step).
- **Oracle axes and loop truth by mode** (issue 18): ``recognition`` (``detector`` |
  ``oracle``) and ``loops`` (``tslc`` | ``oracle`` | ``off``) name the component-oracle axes
  explicitly on every line; ``loop_true_events_exploring``, ``loop_events_detected_exploring``,
  ``loop_detections_true_strict`` and ``loop_true_events_by_mode`` are the strict,
  exploring-mode loop truth of :mod:`t2nav.evaluation.metrics.loops`.
- **Schema 4** adds ``config_hash_rule``: the rule ``config_hash`` was computed by
  (:mod:`t2nav.agent.hashing`; rule 2 hashes the resolved configuration, per-perception
  verify threshold included). Benchmark v3's shipped lines were re-hashed to it from their
  rule-1 hashes, which were checked first (``t2nav provenance rehash``).
- **Schema 5** adds the redundancy fields (issue 27; :mod:`t2nav.evaluation.metrics.redundancy`):
  ``redundant_share_30``, ``revisit_steps_exploring``, ``area_seen_m2_at``,
  ``new_area_per_m`` and ``coverage_curve_m2``. Lines of schema 4 (benchmark v3's shipped
  lines) are still read (:data:`READABLE_SCHEMAS`); they lack those fields
  (:func:`fields_of`), and provenance reruns compare a field only where the shipped line's
  schema has it.
- **Names.** The metric fields are named as :mod:`t2nav.evaluation.metrics.episode` names them
  (``success_1m``, ``spl_0p1m``, ``d0_m``, ...).

Introduced in notebook 06.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import platform
from pathlib import Path
from typing import Any

from t2nav.agent.hashing import HASH_RULE
from t2nav.evaluation.metrics.loops import DETECTION_FIELDS
from t2nav.evaluation.metrics.redundancy import REDUNDANCY_FIELDS
from t2nav.perception.backends import backend_of
from t2nav.perception.components import NETWORK_DETECTORS, NETWORK_ENCODERS

#: Version of the line schema; bump when fields change meaning.
SCHEMA_VERSION = 5

#: Schemas whose lines the kit reads (tables, provenance); new lines are of SCHEMA_VERSION.
READABLE_SCHEMAS = (4, 5)

#: Fields each schema added over the one before it (those of the readable schemas).
ADDED_IN_SCHEMA = {5: REDUNDANCY_FIELDS + DETECTION_FIELDS}

#: Fields of a result line, in the order they are written.
FIELDS = (
    "schema",
    "episode_id",
    "scene_id",
    "object_category",
    "split",
    "config",
    "perception",
    "recognition",
    "loops",
    "config_hash",
    "config_hash_rule",
    "seed",
    "success_1m",
    "spl_1m",
    "success_0p2m",
    "spl_0p2m",
    "success_0p1m",
    "spl_0p1m",
    "distance_to_goal_m",
    "path_length_m",
    "d0_m",
    "steps",
    "stop_called",
    "stop_kind",
    "failure",
    "goal_frames_seen",
    "goal_reached",
    "loop_detections",
    "loop_detections_true",
    "loop_true_events",
    "loop_events_detected",
    "loop_true_events_exploring",
    "loop_events_detected_exploring",
    "loop_detections_true_strict",
    "loop_true_events_by_mode",
    *ADDED_IN_SCHEMA[5],
    "distractors",
    "lookalike",
    "data_hash",
    "git_commit",
    "tree_clean",
    "wall_time_s",
    "versions",
)

#: Fields that legitimately differ between identical runs (timing, machine description).
NONDETERMINISTIC_FIELDS = ("wall_time_s", "versions")

#: Fields describing which code ran (commit, clean tree): a rerun of the same result at a
#: later commit differs in them only.
PROVENANCE_FIELDS = ("git_commit", "tree_clean")

#: Packages whose versions each line records (those installed).
VERSIONED_PACKAGES = (
    "t2nav",
    "numpy",
    "scipy",
    "gudhi",
    "pot",
    "networkx",
    "scikit-image",
    "torch",
    "onnxruntime",
    "miniworld",
    "habitat-sim",
)


def fields_of(schema: int) -> tuple[str, ...]:
    """The fields of a line of ``schema`` (one of :data:`READABLE_SCHEMAS`), in line order.

    Raises
    ------
    ValueError
        If ``schema`` is not readable.

    Introduced in notebook 06.
    """
    if schema not in READABLE_SCHEMAS:
        raise ValueError(f"field 'schema' is {schema!r}; readable schemas: {READABLE_SCHEMAS}")
    later = {f for s, added in ADDED_IN_SCHEMA.items() if s > schema for f in added}
    return tuple(f for f in FIELDS if f not in later)


def added_since(schema: Any) -> tuple[str, ...]:
    """Fields a schema later than ``schema`` added (empty for the current or an unknown one).

    Introduced in notebook 06.
    """
    if schema not in READABLE_SCHEMAS:
        return ()
    return tuple(f for s, added in sorted(ADDED_IN_SCHEMA.items()) if s > schema for f in added)


def _canonical(obj: Any, rule: int = HASH_RULE) -> Any:
    """Turn dataclasses, tuples and numpy scalars into plain JSON types.

    A dataclass is ``{"__class__": its class name, field: value, ...}``; one with a
    ``canonical_view(rule)`` method contributes that method's dict instead of its fields (the
    agent configuration: :mod:`t2nav.agent.hashing` says what each rule hashes).
    """
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = {"__class__": type(obj).__name__}
        view = getattr(obj, "canonical_view", None)
        if callable(view):
            out.update(_canonical(dict(view(rule)), rule))
            return out
        for f in dataclasses.fields(obj):
            out[f.name] = _canonical(getattr(obj, f.name), rule)
        return out
    if isinstance(obj, dict):
        return {str(k): _canonical(v, rule) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v, rule) for v in obj]
    if hasattr(obj, "item") and callable(obj.item):  # numpy scalar
        return obj.item()
    return obj


def config_hash(*configs: Any, rule: int = HASH_RULE) -> str:
    """Stable hash of one or more configuration dataclasses.

    Parameters
    ----------
    *configs : dataclass instances
        Usually ``(agent_config, world_config)``; nested dataclasses are included in full.
    rule : int
        What an agent configuration contributes (:data:`t2nav.agent.hashing.HASH_RULES`);
        other dataclasses hash the same under every rule.

    Returns
    -------
    str
        16 hex digits of the SHA-256 of the canonical JSON (sorted keys).

    Introduced in notebook 06.
    """
    canon = [_canonical(c, rule) for c in configs]
    text = json.dumps(canon, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


@functools.lru_cache(maxsize=1)
def source_hash() -> str:
    """16 hex digits of the SHA-256 of every ``t2nav/**/*.py`` file (path and bytes).

    Identifies the code a result was computed with, beyond the package version.

    Introduced in notebook 06.
    """
    root = Path(__file__).resolve().parents[2]  # t2nav/
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode("utf-8") + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def package_versions() -> dict[str, str]:
    """Versions of the installed packages in :data:`VERSIONED_PACKAGES`, Python's, and
    ``t2nav_source`` (:func:`source_hash`).

    Introduced in notebook 06.
    """
    from importlib import metadata

    out = {"python": platform.python_version(), "t2nav_source": source_hash()}
    for name in VERSIONED_PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return out


def inference_backends(agent_config) -> dict[str, str]:
    """The inference backend each learned network of ``agent_config`` runs on.

    ``{"detector_backend": ..., "encoder_backend": ...}`` with ``"auto"`` resolved
    (:func:`t2nav.perception.backends.backend_of`: ``"none"`` for a component without a
    network, such as the oracle, ``"torch"`` for OpenCLIP, which always runs on torch);
    recorded in ``versions`` because, like the library versions, the backend is not part of
    ``config_hash``.

    Introduced in notebook 06.
    """
    detector, encoder = agent_config.detector, agent_config.encoder
    return {
        "detector_backend": backend_of(detector.name, detector.backend, NETWORK_DETECTORS),
        "encoder_backend": backend_of(encoder.kind, encoder.backend, NETWORK_ENCODERS),
    }


def make_line(**fields: Any) -> dict[str, Any]:
    """Build a result line with exactly :data:`FIELDS`, in order.

    Raises
    ------
    ValueError
        If a field is missing or unknown (the message names it).

    Introduced in notebook 06.
    """
    fields.setdefault("schema", SCHEMA_VERSION)
    fields.setdefault("config_hash_rule", HASH_RULE)
    missing = [f for f in FIELDS if f not in fields]
    extra = [f for f in fields if f not in FIELDS]
    if missing or extra:
        raise ValueError(f"result line fields: missing {missing}, unknown {extra}")
    return {f: _canonical(fields[f]) for f in FIELDS}


def dumps_line(line: dict[str, Any]) -> str:
    """One result line as compact JSON text without the newline (keys in :data:`FIELDS` order).

    Introduced in notebook 06.
    """
    return json.dumps(line, separators=(",", ":"), allow_nan=False)


def line_key(line: dict[str, Any]) -> str:
    """Unique key of a result line: ``"<scene basename>/<episode id>"``.

    Episode ids repeat across scenes in habitat's HM3D splits, so the scene is part of it.

    Introduced in notebook 06.
    """
    return f"{line['scene_id']}/{line['episode_id']}"


def deterministic_view(line: dict[str, Any], provenance: bool = True) -> dict[str, Any]:
    """The line without :data:`NONDETERMINISTIC_FIELDS`: what must match across runs.

    ``provenance=False`` also drops :data:`PROVENANCE_FIELDS` (a rerun at another commit).

    Introduced in notebook 06.
    """
    drop = NONDETERMINISTIC_FIELDS + (() if provenance else PROVENANCE_FIELDS)
    return {k: v for k, v in line.items() if k not in drop}


def schemas_text(schemas: tuple[int, ...] = READABLE_SCHEMAS) -> str:
    """``"schema 5"`` or ``"schemas 4, 5"``. Introduced in notebook 06."""
    return f"schema{'s' if len(schemas) > 1 else ''} {', '.join(map(str, schemas))}"


def check_schema(
    line: dict[str, Any], source: str, schemas: tuple[int, ...] = READABLE_SCHEMAS
) -> None:
    """Raise ValueError naming ``source``, the field and its value unless ``line`` is of one of
    ``schemas`` (default :data:`READABLE_SCHEMAS`).

    Introduced in notebook 06.
    """
    schema = line.get("schema") if isinstance(line, dict) else None
    if schema not in schemas:
        raise ValueError(
            f"{source}: field 'schema' is {schema!r}; this kit reads result lines of "
            f"{schemas_text(schemas)} (rerun `t2nav evaluate` / `t2nav reproduce` to "
            "regenerate them)"
        )
