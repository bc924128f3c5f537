"""The agent bench's worker: one process per code tree, timing the parts of a step.

:mod:`agent_bench` starts one worker for the checkout it runs from and, with
``--baseline-ref REV``, one more whose ``PYTHONPATH`` is a ``git worktree`` of REV, and sends
both the same episodes one at a time, in turn (so both see the same load). A worker answers
each request (a JSON line on stdin) with one JSON line on stdout, prefixed :data:`TAG`.

Probes. :func:`install` wraps the functions and methods of :data:`PROBES` (looked up by name,
so the same probes time any tree that has them; a missing one is reported and skipped) in
timers of *exclusive* time: a probe's time excludes that of probes called inside it, so the
parts add up to the step and "other" is the remainder (the agent's glue, the navigator's
rules, the log). Each part records three clocks: wall (``perf_counter``), process CPU
(``process_time``, all threads) and this thread's CPU (``thread_time``); process CPU above
thread CPU is work done on other threads (BLAS, OpenMP, ONNX Runtime, Mesa's llvmpipe).
"""

from __future__ import annotations

import importlib
import json
import sys
import time

#: Prefix of the worker's answer lines (libraries print to stdout too).
TAG = "@@probe "

#: part -> [(module, attribute path)], timed as exclusive time.
PROBES = {
    "render": [("t2nav.worlds.minihouse.render", "SceneRenderer.render")],
    "world": [
        ("t2nav.worlds.minihouse.world", "MiniHouseWorld.step"),
        ("t2nav.worlds.minihouse.world", "MiniHouseWorld.reset"),
    ],
    "occupancy": [
        ("t2nav.mapping.occupancy", "OccupancyMap.update"),
        ("t2nav.mapping.occupancy", "OccupancyMap.mark_collision"),
    ],
    "frontier_find": [("t2nav.navigation.exploration", "find_frontiers")],
    "frontier_score": [("t2nav.navigation.exploration", "score_frontiers")],
    "cost_grid": [("t2nav.navigation.planner", "Planner.cost_grid")],
    "fields": [
        ("t2nav.navigation.planner", "Planner.field_to"),
        ("t2nav.navigation.planner", "Planner.field_from"),
    ],
    "policy": [("t2nav.navigation.planner", "Planner.act")],
    "scene_graph": [
        ("t2nav.graphs.scene_graph", "SceneGraph.update"),
        ("t2nav.graphs.scene_graph", "SceneGraph.reencode"),
    ],
    "matching": [
        ("t2nav.agent.agent", "match"),
        ("t2nav.navigation.navigator", "candidate_scores"),
    ],
    "term": [
        ("t2nav.memory.beliefs", "CandidateBeliefs.update"),
        ("t2nav.memory.beliefs", "CandidateBeliefs.decision_scores"),
    ],
    "tslc": [("t2nav.topology.detector", "LoopDetector.update")],
    "reid": [("t2nav.perception.reid.scorer", "ReidScorer.score")],
    # once per episode: the goal image's graph (since issue 26's second pass the goal's
    # re-identification maps are computed at the episode's first verification, in "reid")
    "goal_graph": [
        ("t2nav.agent.agent", "build_goal_graph"),
        ("t2nav.perception.reid.scorer", "ReidScorer.set_goal"),
    ],
}

#: Parts of the networks, timed on the detector and encoder instances.
NET_PARTS = ("detector", "decode", "encoder")

#: Every part, in the order the bench prints them ("other" is the remainder).
PARTS = (*NET_PARTS, *PROBES, "other")


class Clocks:
    """Exclusive wall / process-CPU / thread-CPU seconds per part, and call counts."""

    def __init__(self) -> None:
        self.stack: list[list[float]] = []
        self.reset()

    def reset(self) -> None:
        self.wall = {k: 0.0 for k in PARTS}
        self.cpu = {k: 0.0 for k in PARTS}
        self.thread = {k: 0.0 for k in PARTS}
        self.calls = {k: 0 for k in PARTS}

    def wrap(self, fn, part: str):
        """``fn`` with its exclusive time added to ``part``."""

        def timed(*args, **kwargs):
            t = [time.perf_counter(), time.process_time(), time.thread_time()]
            child = [0.0, 0.0, 0.0]
            self.stack.append(child)
            try:
                return fn(*args, **kwargs)
            finally:
                self.stack.pop()
                d = [
                    time.perf_counter() - t[0],
                    time.process_time() - t[1],
                    time.thread_time() - t[2],
                ]
                self.wall[part] += d[0] - child[0]
                self.cpu[part] += d[1] - child[1]
                self.thread[part] += d[2] - child[2]
                self.calls[part] += 1
                if self.stack:  # the caller's exclusive time excludes this call
                    for i in range(3):
                        self.stack[-1][i] += d[i]

        timed.__wrapped__ = fn
        return timed


def install(clocks: Clocks) -> list[str]:
    """Wrap every probe of :data:`PROBES` that exists; the names of those that do not."""
    missing = []
    for part, targets in PROBES.items():
        for module, attr in targets:
            try:
                owner = importlib.import_module(module)
            except ImportError:
                missing.append(f"{module}.{attr}")
                continue
            *path, name = attr.split(".")
            for p in path:
                owner = getattr(owner, p, None)
            fn = getattr(owner, name, None) if owner is not None else None
            if fn is None:
                missing.append(f"{module}.{attr}")
                continue
            setattr(owner, name, clocks.wrap(fn, part))
    return missing


def instrument(detector, encoder, clocks: Clocks) -> None:
    """Time the detector's network and decoding and the encoder (instance attributes)."""
    if hasattr(detector, "raw_outputs"):  # the learned detector: network, then grouping
        detector.raw_outputs = clocks.wrap(detector.raw_outputs, "detector")
        detector.decode_outputs = clocks.wrap(detector.decode_outputs, "decode")
    else:
        detector.detect = clocks.wrap(detector.detect, "detector")
    encoder.encode = clocks.wrap(encoder.encode, "encoder")


class Worker:
    """Worlds, detectors and encoders of one tree, built on first use; runs requests."""

    def __init__(self, max_steps: int, threads: int, backend: str | None) -> None:
        from dataclasses import replace

        from t2nav.worlds.config import WorldConfig
        from t2nav.worlds.episodes import load_split

        self.wc = replace(WorldConfig(), max_steps=max_steps)
        self.threads, self.backend = threads, backend
        self.episodes = load_split(None, "ci").episodes
        self.clocks = Clocks()
        self.missing = install(self.clocks)
        self.worlds, self.nets = {}, {}

    def world(self, kind: str):
        from t2nav.worlds.minihouse import MiniHouseWorld

        if kind not in self.worlds:
            world = MiniHouseWorld(self.wc, render_ids=kind == "oracle")
            for ep in self.episodes:  # build every scene's renderer before timing
                world.reset(ep)
            self.worlds[kind] = world
        return self.worlds[kind]

    def net(self, kind: str, cfg):
        """The (detector, encoder) of perception ``kind``, built once and warmed up."""
        if kind not in self.nets:
            from t2nav.agent import T2NavAgent, run_episode

            agent = T2NavAgent(cfg, self.wc)  # its first calls (sessions, shapes) untimed
            run_episode(self.world(kind), self.episodes[-1], agent, seed=0, max_steps=40)
            instrument(agent.detector, agent.encoder, self.clocks)
            self.nets[kind] = (agent.detector, agent.encoder)
        return self.nets[kind]

    def config(self, name: str, kind: str, sets: list[str]):
        from t2nav.agent import AgentConfig
        from t2nav.core.overrides import parse_assignments

        values = {**parse_assignments(sets), "detector.name": kind}
        values["detector.threads"] = self.threads
        if self.backend:
            values["detector.backend"] = values["encoder.backend"] = self.backend
        return AgentConfig.ablation(name).with_values(values)

    def episode(self, req: dict) -> dict:
        """One timed episode: steps, CPU and wall per part, re-identification calls."""
        from t2nav.agent import T2NavAgent, run_episode

        kind = req["perception"]
        cfg = self.config(req["config"], kind, req.get("set", []))
        detector, encoder = self.net(kind, cfg)
        world, ep = self.world(kind), self.episodes[int(req["episode"])]
        agent = T2NavAgent(cfg, self.wc, detector=detector, encoder=encoder)
        self.clocks.reset()
        t0, c0, h0 = time.perf_counter(), time.process_time(), time.thread_time()
        rec = run_episode(world, ep, agent, seed=0)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        thread = time.thread_time() - h0
        k = self.clocks
        k.wall["other"] = wall - sum(k.wall.values())
        k.cpu["other"] = cpu - sum(k.cpu.values())
        k.thread["other"] = thread - sum(k.thread.values())
        return {
            "steps": rec.timings.steps,
            "actions": rec.actions,
            "wall_s": wall,
            "cpu_s": cpu,
            "thread_s": thread,
            "wall": k.wall,
            "cpu": k.cpu,
            "thread": k.thread,
            "calls": k.calls,
        }

    def world_only(self, req: dict) -> dict:
        """The world alone under a fixed turn/forward script (render + physics)."""
        world, ep = self.world(req["perception"]), self.episodes[int(req["episode"])]
        world.reset(ep)
        n, t0, c0 = 0, time.perf_counter(), time.process_time()
        while not world.episode_over and n < self.wc.max_steps:
            world.step(1 if n % 4 else 2)
            n += 1
        return {"steps": n, "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0}


def main() -> int:
    """Answer requests from stdin until it closes."""
    opts = json.loads(sys.argv[1])
    import torch  # before any GL context: torch imported after one segfaults here

    torch.set_num_threads(int(opts["threads"]))
    worker = Worker(int(opts["max_steps"]), int(opts["threads"]), opts.get("backend"))
    import t2nav

    hello = {"t2nav": t2nav.__file__, "missing": worker.missing}
    print(TAG + json.dumps(hello), flush=True)
    for text in sys.stdin:
        req = json.loads(text)
        out = worker.world_only(req) if req.get("kind") == "world" else worker.episode(req)
        print(TAG + json.dumps(out), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
