"""Compare two sets of result lines field for field (the identity check of a speed change).

Every field of every line must agree apart from what describes the machine or the checkout
rather than the result: ``wall_time_s``, ``versions``, ``git_commit`` and ``tree_clean``
(:func:`t2nav.evaluation.runs.lines.deterministic_view` with ``provenance=False``, compared by
:func:`t2nav.evaluation.runs.provenance.compare_lines`). Lines are matched by their key
(episode, seed, configuration); a line missing on either side is a difference too.

Usage: ``.venv/bin/python bench/compare_results.py BEFORE AFTER`` where both are result files
(``.jsonl``) or folders holding result files of the same names (every file of BEFORE must
exist in AFTER). Prints one line per file and exits 1 on any difference.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from t2nav.evaluation.runs.provenance import compare_lines, line_key
from t2nav.evaluation.runs.rehash import read_json_lines as read_lines


def compare_files(before: Path, after: Path) -> list[str]:
    """Differences between two result files (empty when identical)."""
    a, b = read_lines(before), read_lines(after)
    problems = compare_lines(a, b, before.name)
    extra = {line_key(x) for x in b} - {line_key(x) for x in a}
    problems += [f"{before.name} {k}: only in {after}" for k in sorted(map(str, extra))]
    return problems


def pairs(before: Path, after: Path) -> list[tuple[Path, Path]]:
    """(before, after) file pairs for two files or two folders."""
    if before.is_file():
        return [(before, after)]
    if not before.is_dir():
        raise ValueError(f"compare_results: {before} is neither a result file nor a folder")
    files = sorted(before.glob("*.jsonl"))
    if not files:
        raise ValueError(f"compare_results: {before} holds no .jsonl result files")
    return [(f, after / f.name) for f in files]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    args = ap.parse_args(argv)
    bad = 0
    for a, b in pairs(args.before, args.after):
        if not b.is_file():
            print(f"{a.name}: MISSING in {args.after}")
            bad += 1
            continue
        problems = compare_files(a, b)
        n = len(read_lines(a))
        print(f"{a.name}: {n} lines, " + ("identical" if not problems else "DIFFERENT"))
        for p in problems[:20]:
            print("   ", p)
        bad += bool(problems)
    print("identity check:", "passed" if not bad else f"FAILED ({bad} files)")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
