"""cProfile of one agent episode in CPU time: where the Python of a step goes.

Runs one ``ci`` episode (default: episode 8, which spends the whole 500-step budget
exploring) with the default agent of a configuration and perception under
``cProfile.Profile(time.process_time)``, so other jobs on the shared cores do not inflate
the figures, after one untimed warm-up episode. Prints the functions by own time and by
cumulative time and writes the raw profile (``--out``, for ``python -m pstats`` or
snakeviz). What it showed is in ``bench/README.md``.

Usage: ``.venv/bin/python bench/profile_episode.py [--perception learned] [--config full]
[--episode 8] [--set navigator.explorer=unigoal] [--set tslc.mode=segments]
[--out results/bench/episode.prof]``. ``--set KEY=VALUE`` (repeatable) is the dotted override
of ``t2nav evaluate``.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time
from pathlib import Path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--perception", default="learned", choices=("learned", "oracle"))
    ap.add_argument("--config", default="full")
    ap.add_argument("--episode", type=int, default=8, help="index into the ci split")
    ap.add_argument(
        "--set", action="append", default=[], help="agent override, e.g. tslc.mode=segments"
    )
    ap.add_argument("--top", type=int, default=35)
    ap.add_argument("--out", default="results/bench/episode.prof")
    args = ap.parse_args(argv)
    import torch  # noqa: F401  before any GL context: torch imported after one segfaults here

    from t2nav.agent import AgentConfig, T2NavAgent, run_episode
    from t2nav.core.overrides import parse_assignments
    from t2nav.worlds.config import WorldConfig
    from t2nav.worlds.episodes import load_split
    from t2nav.worlds.minihouse import MiniHouseWorld

    wc = WorldConfig()
    episodes = load_split(None, "ci").episodes
    ep = episodes[args.episode]
    world = MiniHouseWorld(wc, render_ids=args.perception == "oracle")
    values = {**parse_assignments(args.set), "detector.name": args.perception}
    cfg = AgentConfig.ablation(args.config).with_values(values)
    agent = T2NavAgent(cfg, wc)
    warm = episodes[(args.episode + 1) % len(episodes)]
    run_episode(world, warm, agent, seed=0, max_steps=40)  # sessions, shapes, scenes
    world.reset(ep)
    prof = cProfile.Profile(time.process_time)
    c0, t0 = time.process_time(), time.perf_counter()
    prof.enable()
    rec = run_episode(world, ep, agent, seed=0)
    prof.disable()
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    world.close()
    print(
        f"ci episode {args.episode}, {args.config}, {args.perception} {args.set}: "
        f"{rec.timings.steps} "
        f"steps, {cpu:.2f} s CPU ({1000 * cpu / max(rec.timings.steps, 1):.1f} ms/step), "
        f"{wall:.2f} s wall (2 shared cores)"
    )
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    prof.dump_stats(args.out)
    stats = pstats.Stats(args.out)
    stats.sort_stats("tottime").print_stats(args.top)
    stats.sort_stats("cumtime").print_stats(args.top)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
