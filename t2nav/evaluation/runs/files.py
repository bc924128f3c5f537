"""Crash-safe JSON-lines files of result lines: read, append durably, finalize in order.

- **Crash safety.** A line is written with a single ``write`` of the complete text plus
  ``"\\n"``, then ``flush`` and ``os.fsync``, so that a killed process leaves at most one
  torn (unterminated) last line. :func:`read_results` ignores a last line without its
  newline and :class:`ResultWriter` truncates it before appending (:func:`drop_torn_tail`), so
  a resumed run never glues a new line onto a torn one.
- **Order.** Lines are appended in completion order while running (so a crash loses only the
  episodes in flight) and :func:`finalize` rewrites the file atomically in the split's episode
  order at the end, so a finished file is byte-identical across worker counts apart from the
  non-deterministic fields.

Introduced in notebook 06.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from t2nav.evaluation.runs.lines import check_schema, dumps_line, line_key


def read_results(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Read a result file, ignoring a torn (unterminated) last line.

    Parameters
    ----------
    path : path to a JSON-lines file; a missing file gives ``[]``.

    Raises
    ------
    ValueError
        If a complete line is not valid JSON (names the file and line number), or is of
        another result schema (:func:`t2nav.evaluation.runs.lines.check_schema`: names the
        file, line, field and value).

    Introduced in notebook 06.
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
            line = json.loads(raw.decode("utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise ValueError(f"{path}: line {i} is not valid JSON ({exc})") from exc
        check_schema(line, f"{path}: line {i}")
        out.append(line)
    return out


def drop_torn_tail(path: str | os.PathLike) -> int:
    """Truncate a file after its last newline; return the number of bytes dropped.

    Introduced in notebook 06.
    """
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

    Introduced in notebook 06.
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

    Introduced in notebook 06.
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
