"""Agent speed: where a step's CPU time goes, and this tree against a reference revision.

Runs ``ci`` episodes in the embedded MiniWorld houses at the default resolution (160 x 120)
with each configuration (``--configs baseline,full``) and perception (``--perception
oracle,learned``: the oracle reads the world's id pass, the learned detector RGB only, with a
world that renders no id pass) on today's default agent (re-identification on, the
configuration's inference backend). Each code tree runs in its own worker process
(:mod:`agent_probe`); with ``--baseline-ref REV`` a second worker runs the same episodes from a
``git worktree`` of REV, alternating with the first episode by episode (who goes first
alternates too), so both see the same load, and the bench checks that both took the same
actions. Prints, pooled over episodes (sum of time over sum of steps):

- CPU milliseconds per step (``time.process_time``, which other jobs on the shared cores do
  not inflate) per part: the detector's network and decoding, the crop encoder, world render,
  the rest of the world step (physics, observation), occupancy update, frontier extraction
  and scoring, the planner's cost grid, distance fields and local policy, the scene-graph
  update, matching, TeRM, TSLC, re-identification, the goal graph (once per episode) and the
  rest ("other": the agent's glue, the navigator's rules, the log);
- the same in wall milliseconds, and the CPU spent on *other* threads per part (process CPU
  minus this thread's CPU: the parts that run on both cores);
- re-identification per call and per episode;
- CPU steps/s per column and, with ``--baseline-ref``, this tree's over the reference's
  (pooled, and the median of the per-episode ratios). Target (issue 26): the learned agent
  at >= 1.6 x the reference's CPU steps/s (9c5020e: 43.1 alone on the machine).

Usage: ``.venv/bin/python bench/agent_bench.py [--quick] [--episodes N] [--max-steps N]
[--configs baseline,full] [--perception oracle,learned] [--baseline-ref 9c5020e]
[--backend onnxruntime] [--set matching.reid=off] [--out results/bench/agent.json]``.
The machine has 2 cores shared with other jobs: say so when quoting the numbers, and quote
CPU-time ratios from one run.

What a profile showed (cProfile of learned ci episodes, full configuration, at 9c5020e) is in
``bench/README.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # agent_probe beside this file

from agent_probe import PARTS, TAG  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


class Tree:
    """A worker process running :mod:`agent_probe` with ``root`` first on the path."""

    def __init__(self, name: str, root: Path, opts: dict) -> None:
        self.name, self.root = name, root
        env = dict(os.environ, PYTHONPATH=str(root))
        probe = Path(__file__).resolve().parent / "agent_probe.py"
        self.proc = subprocess.Popen(
            [sys.executable, str(probe), json.dumps(opts)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            cwd=str(root),
            env=env,
        )
        self.hello = self.read()

    def read(self) -> dict:
        for text in self.proc.stdout:
            if text.startswith(TAG):
                return json.loads(text[len(TAG) :])
        raise RuntimeError(f"agent_bench: worker {self.name} ({self.root}) ended early")

    def ask(self, req: dict) -> dict:
        self.proc.stdin.write(json.dumps(req) + "\n")
        self.proc.stdin.flush()
        return self.read()

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait(timeout=60)


def reference_tree(rev: str, where: Path) -> Path:
    """A detached ``git worktree`` of ``rev`` under ``where``."""
    path = where / f"ref-{rev}"
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(path), rev],
        check=True,
        capture_output=True,
    )
    return path


def pooled(samples: list[dict]) -> dict:
    """Per-step milliseconds per part and clock, steps/s and re-identification figures."""
    steps = sum(s["steps"] for s in samples)
    out = {"episodes": len(samples), "steps": steps}
    for clock in ("cpu", "wall", "thread"):
        out[clock] = {k: 1000.0 * sum(s[clock][k] for s in samples) / steps for k in PARTS}
    out["cpu_ms"] = 1000.0 * sum(s["cpu_s"] for s in samples) / steps
    out["wall_ms"] = 1000.0 * sum(s["wall_s"] for s in samples) / steps
    out["cpu_sps"] = 1000.0 / out["cpu_ms"]
    out["wall_sps"] = 1000.0 / out["wall_ms"]
    calls = sum(s["calls"]["reid"] for s in samples)
    reid_cpu = sum(s["cpu"]["reid"] for s in samples)
    out["reid_calls_per_ep"] = calls / len(samples)
    out["reid_cpu_ms_per_call"] = 1000.0 * reid_cpu / calls if calls else 0.0
    out["reid_cpu_ms_per_ep"] = 1000.0 * reid_cpu / len(samples)
    return out


def table(rows: dict, keys, title: str, get) -> None:
    """One line per key, one column per row name."""
    width = max(12, *(len(n) + 2 for n in rows))
    head = f"{title:<22}" + "".join(f"{n:>{width}}" for n in rows)
    print(head)
    print("-" * len(head))
    for k in keys:
        print(f"{k:<22}" + "".join(f"{get(rows[n], k):{width}.2f}" for n in rows))
    print()


def run(trees: list[Tree], args, n_ep: int) -> tuple[dict, dict, list[str]]:
    """Samples per ``config/perception/tree`` column; world-only rates; action mismatches."""
    kinds, names = args.perception.split(","), args.configs.split(",")
    per: dict[str, list[dict]] = {}
    world: dict[str, list[float]] = {}
    mismatches = []
    for i in range(n_ep):
        for t in trees if i % 2 == 0 else trees[::-1]:
            w = t.ask({"kind": "world", "perception": kinds[0], "episode": i})
            world.setdefault(t.name, []).append(w["steps"] / w["cpu_s"])
    for kind in kinds:
        for name in names:
            for i in range(n_ep):
                req = {"config": name, "perception": kind, "episode": i, "set": args.set}
                got = {}
                for t in trees if i % 2 == 0 else trees[::-1]:
                    got[t.name] = t.ask(req)
                    per.setdefault(f"{name}/{kind}/{t.name}", []).append(got[t.name])
                acts = {tuple(g["actions"]) for g in got.values()}
                if len(acts) > 1:
                    mismatches.append(f"{name}/{kind} ci episode {i}")
    return per, world, mismatches


def report(per: dict, world: dict, trees: list[Tree]) -> dict:
    """Print the tables and ratios; the pooled figures per column."""
    rows = {col: pooled(s) for col, s in per.items()}
    for t in trees:
        rate = statistics.median(world[t.name])
        print(f"world only, scripted policy ({t.name}): {rate:6.1f} CPU steps/s")
    print()
    table(rows, PARTS + ("cpu_ms",), "CPU ms/step", lambda r, k: r.get(k, r["cpu"].get(k)))
    other_threads = {k: k for k in PARTS}
    table(
        rows,
        other_threads,
        "other-thread CPU ms",
        lambda r, k: r["cpu"][k] - r["thread"][k],
    )
    table(rows, PARTS + ("wall_ms",), "wall ms/step", lambda r, k: r.get(k, r["wall"].get(k)))
    keys = ("reid_calls_per_ep", "reid_cpu_ms_per_call", "reid_cpu_ms_per_ep")
    table(rows, keys, "re-identification", lambda r, k: r[k])
    table(rows, ("cpu_sps", "wall_sps"), "steps/s", lambda r, k: r[k])
    if len(trees) == 2:
        now, ref = trees[0].name, trees[1].name
        for col in rows:
            name, kind, tree = col.split("/")
            if tree != now:
                continue
            a, b = per[col], per[f"{name}/{kind}/{ref}"]
            ratio = rows[col]["cpu_sps"] / rows[f"{name}/{kind}/{ref}"]["cpu_sps"]
            paired = statistics.median(y["cpu_s"] / x["cpu_s"] for x, y in zip(a, b))
            rows[col]["ratio"], rows[col]["paired_ratio"] = ratio, paired
            print(
                f"{name}/{kind}: CPU steps/s {rows[col]['cpu_sps']:6.1f} against "
                f"{rows[f'{name}/{kind}/{ref}']['cpu_sps']:6.1f} = {ratio:.2f} x {ref} "
                f"(median per episode {paired:.2f} x)"
            )
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="2 episodes, 120 steps")
    ap.add_argument("--episodes", type=int, default=6)
    ap.add_argument("--max-steps", type=int, default=300)
    ap.add_argument("--configs", default="baseline,full")
    ap.add_argument("--perception", default="oracle,learned")
    ap.add_argument("--backend", default=None, help="inference backend (default: the config's)")
    ap.add_argument("--threads", type=int, default=1, help="threads of the detector")
    ap.add_argument("--baseline-ref", default=None, help="git revision to compare against")
    ap.add_argument("--out", default=None, help="JSON with the raw numbers")
    ap.add_argument(
        "--set", action="append", default=[], help="agent override, e.g. matching.reid=off"
    )
    args = ap.parse_args(argv)
    n_ep, max_steps = (2, 120) if args.quick else (args.episodes, args.max_steps)
    opts = {"max_steps": max_steps, "threads": args.threads, "backend": args.backend}
    with tempfile.TemporaryDirectory(prefix="agent_bench_") as tmp:
        trees = [Tree("now", ROOT, opts)]
        ref_path = None
        try:
            if args.baseline_ref:
                ref_path = reference_tree(args.baseline_ref, Path(tmp))
                trees.append(Tree(args.baseline_ref, ref_path, opts))
            for t in trees:
                if t.hello["missing"]:
                    print(f"{t.name}: no probe for {', '.join(t.hello['missing'])}")
            per, world, mismatches = run(trees, args, n_ep)
        finally:
            for t in trees:
                t.close()
            if ref_path is not None:
                subprocess.run(
                    ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(ref_path)],
                    check=False,
                )
    print(
        f"agent_bench: {n_ep} ci episodes, <= {max_steps} steps, 160x120 px, detector threads "
        f"{args.threads}, trees: {', '.join(t.name for t in trees)}, 2 shared cores"
    )
    rows = report(per, world, trees)
    if len(trees) == 2:
        same = "identical" if not mismatches else "DIFFERENT in " + "; ".join(mismatches)
        print(f"actions of {trees[0].name} and {trees[1].name}: {same}")
        learned = [c for c in rows if c.endswith("/learned/now")]
        if learned:
            met = all(rows[c]["ratio"] >= 1.6 for c in learned)
            print("target (learned >= 1.6 x reference CPU steps/s):", "met" if met else "NOT met")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        doc = {"world_only_cpu_sps": world, "rows": rows, "mismatches": mismatches}
        Path(args.out).write_text(json.dumps(doc, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
