"""``t2nav tables``: write Table I and Table II (Markdown + LaTeX) from result files.

Example::

    t2nav tables --results data/results/embedded_val --out results/tables

reads ``<results>/<perception>/<config>.jsonl`` (or a flat ``<results>/<config>.jsonl``) for
baseline, term, tslc, full and full-noguess (those present) and writes ``table1``, ``table2``,
``stops_loops``, ``failures``, ``module_effects``, ``failure_transitions``, ``power``,
``table2_appendix`` (with a full-noguess run), ``targets`` and ``redundancy`` (lines of result
schema 5, which carry the redundancy fields) as ``.md``, ``.tex`` and ``.json``, and
``params.json``.
``--perception oracle|learned|both`` (default both: those present) picks the runs.

``--study ROOT`` instead reads a study, ``<ROOT>/<perception>/<explorer>/<name>.jsonl`` with
each file's resolved YAML (:mod:`t2nav.evaluation.runs.study`), and writes the specification
table (``specification``, also as ``.csv``) and Table II on both explorers
(``table2_explorers``) with ``study_params.json`` to ``--out`` (default ``<ROOT>/tables``);
``--selection FILE`` is the train selection record whose ``"chosen"`` values are marked::

    t2nav tables --study results/study_val --selection data/calibration/selection.json
``params.json`` also records the commit the tables were generated at, whether the tree was clean
and this command. Writing into ``data/`` (shipping tables) is refused from a dirty tree or
outside git, as ``t2nav reproduce`` refuses to ship lines (changes under ``--results`` and
``--out`` do not count).

Introduced in notebook 06.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from t2nav.core.paths import DATA_DIR
from t2nav.evaluation.reporting.paper_tables import write_tables
from t2nav.evaluation.reporting.study_tables import write_study_tables
from t2nav.evaluation.runs.gitinfo import RunProvenance, run_provenance
from t2nav.evaluation.runs.study import load_selection
from t2nav.perception.components import PERCEPTIONS


def shipping_state(results: Path, out: Path) -> RunProvenance:
    """The code state to record for tables written to ``out``; refused when shipping unclean.

    Raises
    ------
    ValueError
        ``out`` lies inside ``data/`` and the tree is dirty (outside ``results`` and ``out``)
        or not a git checkout.

    Introduced in notebook 06.
    """
    state = run_provenance([results, out])
    try:
        out.resolve().relative_to(Path(DATA_DIR).resolve())
    except ValueError:
        return state  # not shipping: params.json says what the tree was
    if state.git_commit is None or state.tree_clean is None:
        raise ValueError(f"refusing to write into {out}: not a git checkout, no commit to record")
    if not state.tree_clean:
        shown = ", ".join(state.dirty[:5])
        raise ValueError(
            f"refusing to write into {out} from a dirty tree (uncommitted: {shown});"
            " commit first, or pass --out results/tables"
        )
    return state


def main(argv: list[str]) -> int:
    """Entry point of ``t2nav tables``; returns the exit code. Introduced in notebook 06."""
    p = argparse.ArgumentParser(prog="t2nav tables", description=__doc__.splitlines()[0])
    p.add_argument(
        "--results",
        default=str(DATA_DIR / "results" / "embedded_val"),
        help="folder of <config>.jsonl files (default: the shipped default run)",
    )
    p.add_argument("--out", default=None, help="output folder (default: <results>/tables)")
    p.add_argument("--dataset", default="embedded", help="dataset name printed in Table I")
    p.add_argument("--resamples", type=int, default=10_000, help="bootstrap resamples")
    p.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    p.add_argument(
        "--perception",
        choices=(*PERCEPTIONS, "both"),
        default="both",
        help="runs to tabulate (default both: those present; a study tabulates all)",
    )
    p.add_argument(
        "--study",
        default=None,
        help="study root <perception>/<explorer>/<name>.jsonl: write the specification table"
        " and Table II on both explorers instead",
    )
    p.add_argument(
        "--selection", default=None, help="with --study: the train selection record (JSON)"
    )
    p.add_argument("--print", action="store_true", help="also print the Markdown tables")
    args = p.parse_args(argv)
    source = Path(args.study if args.study else args.results)
    out = Path(args.out) if args.out else source / "tables"
    command = ["t2nav", "tables", *argv]
    try:
        if args.selection and not args.study:
            raise ValueError("--selection needs --study (it marks a study's chosen readings)")
        state = shipping_state(source, out)
        if args.study:
            selection = load_selection(args.selection) if args.selection else None
            paths = write_study_tables(
                source, out, selection, args.resamples, args.seed, command, state
            )
        else:
            chosen = None if args.perception == "both" else [args.perception]
            paths = write_tables(
                args.results, out, args.dataset, args.resamples, args.seed, chosen, command, state
            )
    except ValueError as exc:
        print(f"t2nav tables: {exc}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
        if args.print and path.suffix == ".md":
            print(path.read_text(encoding="utf-8"))
    return 0
