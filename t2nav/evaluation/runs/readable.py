"""Which result files and folders the kit can read: every line checked, nothing skipped.

:func:`file_problems` checks one result file line by line; :func:`current_runs` and
:func:`current_studies` sort the run folders and study roots under a root into those of the
readable result schema (4 or 5) and those left out with a reason (no result files, or lines
wholly of another schema), and raise :class:`UnreadableRuns` for anything else that does not read
(``t2nav provenance list``, :mod:`t2nav.evaluation.cli.provenance`).

Introduced in notebook 06.
"""

from __future__ import annotations

import json
from pathlib import Path

from t2nav.evaluation.runs.folders import load_perceptions
from t2nav.evaluation.runs.lines import READABLE_SCHEMAS, fields_of, schemas_text
from t2nav.evaluation.runs.study_provenance import is_study_root, load_study_root, result_files

__all__ = ["UnreadableRuns", "current_runs", "current_studies", "file_problems"]


def file_problems(path: Path) -> tuple[set, list[str]]:
    """``(schemas its lines declare, problems)`` of one result file, every line checked.

    A problem names the file, the line and the field: a line that is not JSON or not an
    object, a field missing or unknown to its schema (lines of a readable schema only), or
    a torn (unterminated) last line, which :func:`read_results` would drop silently.

    Introduced in notebook 06.
    """
    data = path.read_bytes()
    raws = data.split(b"\n")
    problems = []
    if raws[-1].strip():
        problems.append(f"{path}: line {len(raws)} has no newline (a torn write)")
    schemas = set()
    for i, raw in enumerate(raws[:-1], start=1):
        if not raw.strip():
            continue
        try:
            line = json.loads(raw.decode("utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            problems.append(f"{path}: line {i} is not valid JSON ({exc})")
            continue
        if not isinstance(line, dict):
            problems.append(f"{path}: line {i} is a {type(line).__name__}, not an object")
            continue
        schema = line.get("schema")
        schemas.add(schema)
        if schema not in READABLE_SCHEMAS:
            continue
        fields = fields_of(schema)
        for field in fields:
            if field not in line:
                problems.append(f"{path}: line {i}: field {field!r} is missing")
        for field in sorted(set(line) - set(fields)):
            problems.append(f"{path}: line {i}: field {field!r} is not of schema {schema}")
    return schemas, problems


class UnreadableRuns(ValueError):
    """Run folders under a root that hold result files the kit cannot read (``.problems``).

    Introduced in notebook 06.
    """

    def __init__(self, problems: list[str]):
        super().__init__("unreadable result files: " + "; ".join(problems))
        self.problems = problems


def current_runs(root: str | Path) -> tuple[list[Path], list[str]]:
    """``(run folders of a readable schema, reasons the other folders are left out)``.

    A run folder is a child of ``root`` holding ``<perception>/<config>.jsonl`` or
    ``<config>.jsonl`` files. A folder is left out only when it has no result file or when
    every line of every file is a well-formed line of one other schema (results awaiting a
    re-ship); anything else that does not read is an error, never a skip.

    Raises
    ------
    UnreadableRuns
        If a run holds a malformed line (names file, line and field), a torn last line, lines
        of several schemas, or files :func:`load_perceptions` refuses.

    Introduced in notebook 06.
    """
    good, why, bad = [], [], []
    root = Path(root)
    for run in sorted(p for p in root.iterdir() if p.is_dir()) if root.is_dir() else []:
        if is_study_root(run):
            continue  # listed by current_studies
        files = sorted(run.glob("*.jsonl")) + sorted(run.glob("*/*.jsonl"))
        _sort_folder(run, files, load_perceptions, good, why, bad)
    if not root.is_dir():
        why.append(f"{root}: not a folder")
    if bad:
        raise UnreadableRuns(bad)
    return good, why


def _sort_folder(run: Path, files: list, load, good: list, why: list, bad: list) -> None:
    """Append ``run`` to ``good``, its reason to ``why`` or its problems to ``bad``."""
    if not files:
        why.append(f"{run}: no result files")
        return
    schemas, problems = set(), []
    for path in files:
        s, p = file_problems(path)
        schemas |= s
        problems += p
    if not problems and len(schemas) == 1 and not schemas & set(READABLE_SCHEMAS):
        why.append(
            f"{files[0]}: line 1: field 'schema' is {next(iter(schemas))!r}; this"
            f" kit reads result lines of {schemas_text()} (rerun to regenerate)"
        )
        return
    if len(schemas) > 1:
        problems.append(f"{run}: field 'schema' has several values {sorted(map(str, schemas))}")
    if not problems:
        try:
            load(run)
        except ValueError as exc:
            problems.append(str(exc))
    if problems:
        bad += problems
        return
    good.append(run)


def current_studies(root: str | Path) -> tuple[list[Path], list[str]]:
    """``(study roots of a readable schema, reasons the others are left out)``: the children
    of ``root`` with a ``spec/`` or ``headline/`` sub-root
    (:mod:`t2nav.evaluation.runs.study_provenance`), each sorted as :func:`current_runs` sorts
    run folders.

    Raises
    ------
    UnreadableRuns
        As :func:`current_runs`, or a root that
        :func:`~t2nav.evaluation.runs.study_provenance.load_study_root` refuses.

    Introduced in notebook 06.
    """
    good, why, bad = [], [], []
    root = Path(root)
    for study in sorted(p for p in root.iterdir() if p.is_dir()) if root.is_dir() else []:
        if is_study_root(study):
            _sort_folder(study, result_files(study), load_study_root, good, why, bad)
    if bad:
        raise UnreadableRuns(bad)
    return good, why
