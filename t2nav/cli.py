"""The ``t2nav`` command line: one entry point, subcommands in their own modules.

Each subcommand module exposes ``main(argv: list[str]) -> int`` and is imported only when
its subcommand runs, so ``t2nav doctor`` works even when torch or MiniWorld are missing.
"""

from __future__ import annotations

import importlib
import sys

#: subcommand -> (module, one-line help)
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "doctor": ("t2nav.doctor", "report which components work here and how to get the rest"),
    "data": ("t2nav.data", "list or verify the shipped data registry"),
    "episodes": ("t2nav.worlds.cli.episodes", "generate, verify or validate the episode splits"),
    "worlds": ("t2nav.worlds.cli.worlds", "export the embedded houses as HM3D-style mesh scenes"),
    "run": ("t2nav.evaluation.cli.run", "run the agent on one episode and save its log"),
    "evaluate": ("t2nav.evaluation.cli.evaluate", "run a configuration on a split (resumable)"),
    "tables": ("t2nav.evaluation.cli.tables", "write Table I and II from result files"),
    "reproduce": ("t2nav.evaluation.cli.reproduce", "run all four ablations and write tables"),
    "perception": ("t2nav.perception.learned.cli", "train or evaluate the learned detector"),
    "provenance": (
        "t2nav.evaluation.cli.provenance",
        "check shipped results trace to commits and rerun",
    ),
    "calibrate": (
        "t2nav.evaluation.cli.calibrate",
        "set verify_score and TSLC's settings on the train split",
    ),
    "reid": ("t2nav.evaluation.cli.reid", "measure re-identification candidates on train pairs"),
    "study": ("t2nav.evaluation.cli.study", "the readings study's train stages (issue 27)"),
    "course": ("t2nav.course.cli", "build the course as HTML; check the exercises' shape"),
}


def _usage() -> str:
    lines = ["usage: t2nav <command> [options]", "", "commands:"]
    for name, (_, text) in SUBCOMMANDS.items():
        lines.append(f"  {name:<10} {text}")
    lines.append("")
    lines.append("Run 't2nav <command> --help' for a command's options.")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Dispatch ``t2nav <command> ...`` to the command's module. Introduced in notebook 00."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(_usage())
        return 0
    if args[0] in ("-V", "--version"):
        from t2nav import __version__

        print(f"t2nav {__version__}")
        return 0
    name = args[0]
    if name not in SUBCOMMANDS:
        print(f"t2nav: unknown command {name!r}\n", file=sys.stderr)
        print(_usage(), file=sys.stderr)
        return 2
    module_name, _ = SUBCOMMANDS[name]
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name and exc.name.startswith("t2nav"):
            print(
                f"t2nav: command {name!r} is not available in this build ({exc})", file=sys.stderr
            )
            return 2
        print(
            f"t2nav {name}: missing dependency {exc.name!r}; run ./setup.sh "
            "(or 't2nav doctor' to see what is missing)",
            file=sys.stderr,
        )
        return 2
    return int(module.main(args[1:]) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
