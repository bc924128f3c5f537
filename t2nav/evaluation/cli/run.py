"""``t2nav run``: run the agent on one episode of a split and save its record as JSON.

Example::

    t2nav run --split ci --episode 3 --config full --out log.json

The file is the episode's :class:`~t2nav.core.record.EpisodeRecord` in its JSON form
(:meth:`~t2nav.core.record.EpisodeRecord.to_dict`: actions, world positions with the start
first, timings and the agent's per-step log; ``EpisodeRecord.from_dict`` reads it back) plus
``metrics`` (:func:`t2nav.evaluation.metrics.episode.record_metrics`, at 1.0 m and 0.1 m),
``split``, ``config`` and ``scene_id``.

Introduced in notebook 05.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

from t2nav.agent.agent import T2NavAgent
from t2nav.agent.config import AgentConfig
from t2nav.agent.episode import run_episode
from t2nav.core.jsonio import to_jsonable
from t2nav.evaluation.metrics.episode import record_metrics
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.episodes import load_split
from t2nav.worlds.minihouse import MiniHouseWorld

__all__ = ["main", "run_one_episode"]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="t2nav run", description=__doc__.split("\n\n")[0])
    p.add_argument("--split", default="ci", help="episode split (ci, val, ...)")
    p.add_argument("--episode", required=True, help="episode_id to run")
    p.add_argument("--scene", default=None, help="scene id, if episode ids repeat across scenes")
    p.add_argument("--config", default="full", help="baseline, term, tslc or full")
    p.add_argument("--encoder", default=None, help="override AgentConfig.encoder.name")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--data-root", default=None, help="folder holding the split folders")
    p.add_argument("--max-steps", type=int, default=None, help="override WorldConfig.max_steps")
    p.add_argument("--out", default=None, help="write the JSON log here (default: stdout summary)")
    return p


def run_one_episode(
    split: str,
    episode_id: str,
    config: str = "full",
    seed: int = 0,
    data_root=None,
    scene=None,
    encoder=None,
    max_steps=None,
) -> dict:
    """Run one episode of ``split`` in the embedded houses; return its record's JSON form.

    The dict is :meth:`EpisodeRecord.to_dict` plus ``metrics``, ``split``, ``config`` and
    ``scene_id`` (see the module docstring).

    Introduced in notebook 05.
    """
    ds = load_split(data_root, split)
    eps = [e for e in ds.episodes if str(e.episode_id) == str(episode_id)]
    if scene is not None:
        eps = [e for e in eps if scene in str(e.scene_id)]
    if not eps:
        raise ValueError(f"--episode {episode_id!r} not found in split {split!r}")
    if len(eps) > 1:
        raise ValueError(f"--episode {episode_id!r} is ambiguous in {split!r}; pass --scene")
    ep = eps[0]
    wc = WorldConfig() if max_steps is None else replace(WorldConfig(), max_steps=int(max_steps))
    overrides = {} if encoder is None else {"encoder.name": encoder}
    agent = T2NavAgent(AgentConfig.ablation(config).with_values(overrides), wc)
    world = MiniHouseWorld(wc)
    try:
        record = run_episode(world, ep, agent, seed=seed)
        metrics = record_metrics(world, record)
    finally:
        world.close()
    out = record.to_dict()
    out.update({"metrics": metrics, "split": split, "config": config, "scene_id": str(ep.scene_id)})
    return to_jsonable(out)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``t2nav run``; returns the exit code. Introduced in notebook 05."""
    args = _parser().parse_args(argv)
    try:
        out = run_one_episode(
            args.split,
            args.episode,
            args.config,
            args.seed,
            args.data_root,
            args.scene,
            args.encoder,
            args.max_steps,
        )
    except ValueError as exc:
        print(f"t2nav run: {exc}", file=sys.stderr)
        return 2
    m = out["metrics"]
    summary = {k: m[k] for k in sorted(m)}
    print(
        json.dumps(
            {
                "episode": out["episode_id"],
                "config": args.config,
                "steps": out["timings"]["steps"],
                **summary,
            }
        )
    )
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(out))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
