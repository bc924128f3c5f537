"""Time of ``t2nav reproduce``: episodes of the four configurations under each perception.

Runs the first ``--episodes`` episodes of ``--split`` (default val) through
:func:`t2nav.evaluation.runs.runner.evaluate` (1 worker, in this process) for each configuration
and perception, and prints per perception: seconds per episode, steps per second, the ratio
to the oracle run measured in the same process, and the extrapolated wall time of the full
run (``len(split) x 4 configurations / --workers``; 2 workers on 2 cores scale by about 1.8,
not 2, so the extrapolation divides by ``--speedup``). Learned perception is measured only
when this build can run it (``AgentConfig.detector.name``, a world without id pass, the weights).

Usage: ``.venv/bin/python bench/reproduce_bench.py [--episodes 4] [--perception both]``.
The machine has 2 cores shared with other jobs: say so when quoting the numbers.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from t2nav.perception.components import PERCEPTIONS

CONFIGS = ("baseline", "term", "tslc", "full")


def measure(perception: str, split: str, n: int, max_steps: int | None) -> dict:
    """Seconds and steps of the first ``n`` episodes of ``split``, all four configurations."""
    from t2nav.evaluation.runs import datasets
    from t2nav.evaluation.runs.gitinfo import RunProvenance
    from t2nav.evaluation.runs.job import build_job
    from t2nav.evaluation.runs.runner import evaluate

    dataset = datasets.load_dataset("embedded", split)
    eps = list(dataset.episodes)[:n]
    overrides = {"max_steps": max_steps} if max_steps else None
    out = {"seconds": 0.0, "steps": 0, "episodes": 0, "split_size": len(dataset.episodes)}
    with tempfile.TemporaryDirectory() as tmp:
        for cfg in CONFIGS:
            job = build_job(cfg, "embedded", split, 0, overrides, perception=perception)
            t0 = time.perf_counter()
            lines = evaluate(job, eps, Path(tmp) / f"{cfg}.jsonl", progress=False,
                             provenance=RunProvenance(None, None))  # fmt: skip
            out["seconds"] += time.perf_counter() - t0
            out["steps"] += sum(ln["steps"] for ln in lines)
            out["episodes"] += len(lines)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--split", default="val")
    ap.add_argument("--episodes", type=int, default=4, help="episodes per configuration")
    ap.add_argument("--perception", choices=(*PERCEPTIONS, "both"), default="both")
    ap.add_argument("--max-steps", type=int, default=None)
    ap.add_argument("--workers", type=int, default=2, help="workers of the extrapolated run")
    ap.add_argument("--speedup", type=float, default=1.8, help="speed-up of --workers")
    ap.add_argument("--out", default=None, help="JSON with the raw numbers")
    args = ap.parse_args(argv)
    wanted = PERCEPTIONS if args.perception == "both" else (args.perception,)
    results = {}
    for perception in wanted:
        try:
            results[perception] = measure(perception, args.split, args.episodes, args.max_steps)
        except ValueError as exc:  # learned perception not in this build
            print(f"{perception}: not measured ({exc})")
    for perception, r in results.items():
        per_ep = r["seconds"] / max(r["episodes"], 1)
        full_min = per_ep * r["split_size"] * len(CONFIGS) / args.speedup / 60.0
        line = (f"{perception}: {per_ep:.1f} s/episode, {r['steps'] / r['seconds']:.1f} steps/s; "
                f"full {args.split} x 4 configurations with {args.workers} workers: about "
                f"{full_min:.0f} min")  # fmt: skip
        if perception != "oracle" and "oracle" in results:
            o = results["oracle"]
            ratio = (r["steps"] / r["seconds"]) / (o["steps"] / o["seconds"])
            line += f"; steps/s ratio to oracle {ratio:.2f}"
        print(line)
    if args.out:
        Path(args.out).write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
