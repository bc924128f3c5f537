"""Per-episode result lines: schema, configuration hash and crash-safe JSON-lines files.

One evaluation run writes one file of JSON lines, one object per episode (see
:data:`FIELDS`). Choices made here, each for a reason:

- **Crash safety.** A line is written with a single ``write`` of the complete text plus
  ``"\\n"``, then ``flush`` and ``os.fsync``, so that a killed process leaves at most one
  torn (unterminated) last line. :func:`read_results` ignores a last line without its
  newline and :func:`open_for_append` truncates it before appending, so a resumed run never
  glues a new line onto a torn one.
- **Determinism.** Every field but :data:`NONDETERMINISTIC_FIELDS` (wall time and the
  package versions, which describe the machine rather than the result) must be identical
  for the same seed and configuration whatever the number of workers;
  :func:`deterministic_view` is what tests and CI compare.
- **Configuration hash.** SHA-256 of the canonical JSON (sorted keys) of the *full*
  ``AgentConfig`` and ``WorldConfig`` dataclasses, first 16 hex digits. A resumed run refuses a
  file written with another hash instead of mixing two configurations in one table.
- **Data hash.** Each line carries a hash of the episode, its goal and (embedded houses) the
  house spec it ran on, so results computed on since-regenerated data are refused on resume
  and caught by the shipped-results test instead of being mixed into a table.
- **Order.** Lines are appended in completion order while running (so a crash loses only the
  episodes in flight) and :func:`finalize` rewrites the file atomically in the split's episode
  order at the end, so a finished file is byte-identical across worker counts apart from the
  non-deterministic fields.

Introduced in notebook 05.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
import platform
from collections.abc import Iterable
from pathlib import Path
from typing import Any

#: Version of the line schema; bump when fields change meaning.
SCHEMA_VERSION = 1

#: Fields of a result line, in the order they are written.
FIELDS = (
    "schema",
    "episode_id",
    "scene_id",
    "object_category",
    "split",
    "config",
    "config_hash",
    "seed",
    "success_1m",
    "spl_1m",
    "success_0p1m",
    "spl_0p1m",
    "distance_to_goal_m",
    "path_length_m",
    "d0_m",
    "steps",
    "stop_called",
    "loop_detections",
    "distractors",
    "data_hash",
    "wall_time_s",
    "versions",
)

#: Fields that legitimately differ between identical runs (timing, machine description).
NONDETERMINISTIC_FIELDS = ("wall_time_s", "versions")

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
    "miniworld",
    "habitat-sim",
)


def _canonical(obj: Any) -> Any:
    """Turn dataclasses, tuples and numpy scalars into plain JSON types."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = {"__class__": type(obj).__name__}
        for f in dataclasses.fields(obj):
            out[f.name] = _canonical(getattr(obj, f.name))
        return out
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item):  # numpy scalar
        return obj.item()
    return obj


def config_hash(*configs: Any) -> str:
    """Stable hash of one or more configuration dataclasses.

    Parameters
    ----------
    *configs : dataclass instances
        Usually ``(agent_config, world_config)``; nested dataclasses are included in full.

    Returns
    -------
    str
        16 hex digits of the SHA-256 of the canonical JSON (sorted keys).

    Introduced in notebook 05.
    """
    text = json.dumps([_canonical(c) for c in configs], sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


@functools.lru_cache(maxsize=1)
def source_hash() -> str:
    """16 hex digits of the SHA-256 of every ``t2nav/**/*.py`` file (path and bytes).

    Identifies the code a result was computed with, beyond the package version.
    """
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode("utf-8") + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def package_versions() -> dict[str, str]:
    """Versions of the installed packages in :data:`VERSIONED_PACKAGES`, Python's, and
    ``t2nav_source`` (:func:`source_hash`)."""
    from importlib import metadata

    out = {"python": platform.python_version(), "t2nav_source": source_hash()}
    for name in VERSIONED_PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return out


def make_line(**fields: Any) -> dict[str, Any]:
    """Build a result line with exactly :data:`FIELDS`, in order.

    Raises
    ------
    ValueError
        If a field is missing or unknown (the message names it).
    """
    fields.setdefault("schema", SCHEMA_VERSION)
    missing = [f for f in FIELDS if f not in fields]
    extra = [f for f in fields if f not in FIELDS]
    if missing or extra:
        raise ValueError(f"result line fields: missing {missing}, unknown {extra}")
    return {f: _canonical(fields[f]) for f in FIELDS}


def dumps_line(line: dict[str, Any]) -> str:
    """One result line as compact JSON text without the newline (keys in :data:`FIELDS` order)."""
    return json.dumps(line, separators=(",", ":"), allow_nan=False)


def line_key(line: dict[str, Any]) -> str:
    """Unique key of a result line: ``"<scene basename>/<episode id>"``.

    Episode ids repeat across scenes in habitat's HM3D splits, so the scene is part of it.
    """
    return f"{line['scene_id']}/{line['episode_id']}"


def deterministic_view(line: dict[str, Any]) -> dict[str, Any]:
    """The line without :data:`NONDETERMINISTIC_FIELDS`: what must match across runs."""
    return {k: v for k, v in line.items() if k not in NONDETERMINISTIC_FIELDS}


def read_results(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Read a result file, ignoring a torn (unterminated) last line.

    Parameters
    ----------
    path : path to a JSON-lines file; a missing file gives ``[]``.

    Raises
    ------
    ValueError
        If a complete line is not valid JSON (names the file and line number).
    """
    path = Path(path)
    if not path.exists():
        return []
    data = path.read_bytes()
    lines = data.split(b"\n")
    complete = lines[:-1]  # the part after the last newline is empty or torn
    out = []
    for i, raw in enumerate(complete, start=1):
        if not raw.strip():
            continue
        try:
            out.append(json.loads(raw.decode("utf-8")))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise ValueError(f"{path}: line {i} is not valid JSON ({exc})") from exc
    return out


def drop_torn_tail(path: str | os.PathLike) -> int:
    """Truncate a file after its last newline; return the number of bytes dropped."""
    path = Path(path)
    if not path.exists():
        return 0
    data = path.read_bytes()
    keep = data.rfind(b"\n") + 1
    dropped = len(data) - keep
    if dropped:
        with open(path, "r+b") as fh:
            fh.truncate(keep)
            fh.flush()
            os.fsync(fh.fileno())
    return dropped


class ResultWriter:
    """Append-only, crash-safe writer of result lines (use as a context manager).

    Each :meth:`write` is one ``write`` call of the whole line followed by flush + fsync.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        drop_torn_tail(self.path)
        self._fh = open(self.path, "a", encoding="utf-8")

    def write(self, line: dict[str, Any]) -> None:
        """Append one line durably."""
        self._fh.write(dumps_line(line) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self) -> ResultWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def finalize(path: str | os.PathLike, order: Iterable[str]) -> list[dict[str, Any]]:
    """Rewrite ``path`` atomically with its lines sorted by ``order`` (:func:`line_key` keys).

    Lines whose key is not in ``order`` keep their relative order after the ordered ones;
    a duplicated key keeps its first line. Returns the lines written.
    """
    path = Path(path)
    lines = read_results(path)
    rank = {eid: i for i, eid in enumerate(order)}
    seen: set[str] = set()
    unique = []
    for line in lines:
        key = line_key(line)
        if key in seen:
            continue
        seen.add(key)
        unique.append(line)
    unique.sort(key=lambda ln: rank.get(line_key(ln), len(rank)))
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        for line in unique:
            fh.write(dumps_line(line) + "\n")
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    return unique
