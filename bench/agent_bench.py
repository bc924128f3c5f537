"""Agent speed: steps per second with world rendering, where the CPU time goes, per backend.

Runs ``ci`` episodes in the embedded MiniWorld houses at the default resolution (160 x 120)
with each configuration, each kind of perception (``--perception oracle,learned``: the
oracle reads the world's id pass, the learned detector RGB only, with a world that renders no
id pass when it can) and each inference backend of the networks (``--backends
torch,onnxruntime``: torch, the frozen TorchScript copies, is the "before"; every episode runs
under each backend back to back, so both see the same load). As the in-run baseline, the same
world is driven by a fixed scripted policy (render + physics only). Prints medians over
episodes of

- the CPU time per step (``time.process_time``, which other jobs on the shared cores do not
  inflate) split into the detector's network, its decoding (the learned detector's grouping;
  0 for the oracle, whose whole ``detect`` counts as detector), the crop encoder and the rest
  (world, mapping, scene graph, matching, TeRM, TSLC, planning), and the loop's CPU steps/s;
  target: the learned-perception agent at >= 100 CPU steps/s with ONNX Runtime;
- the wall-clock steps/s and the agent's own per-part timer (milliseconds of wall time per
  step; goals >= 20 steps/s with the oracle, >= 25 with learned perception);
- each backend's CPU steps/s over torch's, and learned over oracle.

Usage: ``.venv/bin/python bench/agent_bench.py [--quick] [--episodes N] [--max-steps N]
[--perception oracle,learned] [--backends torch,onnxruntime] [--threads 1]
[--set matching.reid=off]``.
The machine has 2 cores shared with other jobs: say so when quoting the numbers, and quote
CPU-time ratios.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from dataclasses import replace
from pathlib import Path

from t2nav.agent.log import TIMING_PARTS as PARTS

#: The CPU-time breakdown of a step (milliseconds).
CPU_PARTS = ("detector", "decode", "encoder", "rest")


def world_only(world, episodes, max_steps):
    """Wall and CPU steps/s of the world alone under a fixed turn/forward script."""
    rates, cpu_rates = [], []
    for ep in episodes:
        world.reset(ep)
        n, t0, c0 = 0, time.perf_counter(), time.process_time()
        while not world.episode_over and n < max_steps:
            world.step(1 if n % 4 else 2)
            n += 1
        rates.append(n / (time.perf_counter() - t0))
        cpu_rates.append(n / max(time.process_time() - c0, 1e-9))
    return rates, cpu_rates


def make_world(wc, ids: bool):
    """A MiniHouseWorld, without its id pass when ``ids`` is False and the world allows it."""
    from t2nav.worlds.minihouse import MiniHouseWorld

    try:
        return MiniHouseWorld(wc, render_ids=ids)
    except TypeError:  # a world that always renders ids
        return MiniHouseWorld(wc)


def timed(fn, clock: dict, part: str):
    """``fn`` with its CPU time added to ``clock[part]`` (seconds)."""

    def wrapper(*args, **kwargs):
        c0 = time.process_time()
        try:
            return fn(*args, **kwargs)
        finally:
            clock[part] += time.process_time() - c0

    return wrapper


def instrument(detector, encoder, clock: dict) -> None:
    """Time the detector's network and decoding and the encoder into ``clock`` (in place)."""
    if hasattr(detector, "raw_outputs"):  # the learned detector: network, then grouping
        detector.raw_outputs = timed(detector.raw_outputs, clock, "detector")
        detector.decode_outputs = timed(detector.decode_outputs, clock, "decode")
    else:
        detector.detect = timed(detector.detect, clock, "detector")
    encoder.encode = timed(encoder.encode, clock, "encoder")


def warm_up(detector, encoder) -> None:
    """First calls of every shape (TorchScript tracing, ONNX Runtime's first run) untimed."""
    import numpy as np

    if hasattr(detector, "raw_outputs"):
        for h, w in ((120, 160), (128, 128), (160, 160), (192, 192)):
            detector.detect(np.zeros((h, w, 3), np.uint8))
    crop = np.full((40, 40, 3), 128, np.uint8)
    for n in (1, 2, 3, 4):
        encoder.encode([crop] * n)


def build(kind, backend, args):
    """A (detector, encoder) pair for one perception and backend, instrumented."""
    from t2nav.perception.config import DetectorConfig, EncoderConfig
    from t2nav.perception.detectors import make_detector
    from t2nav.perception.encoders import make_encoder

    encoder = make_encoder(EncoderConfig(backend=backend))
    weights = None if args.weights is None else str(args.weights)
    detector = make_detector(DetectorConfig(kind, weights, args.threads, backend=backend))
    warm_up(detector, encoder)
    clock = {k: 0.0 for k in CPU_PARTS}
    instrument(detector, encoder, clock)
    return detector, encoder, clock


def run(args, wc, episodes, worlds, kinds, backends):
    """Medians per ``config/perception/backend`` column."""
    from t2nav.agent import AgentConfig, T2NavAgent, run_episode
    from t2nav.core.overrides import parse_assignments

    overrides = parse_assignments(args.set)
    per = {}
    for kind in kinds:
        pairs = {b: build(kind, b, args) for b in backends}
        for name in args.configs.split(","):
            values = {"detector.name": kind, "detector.threads": args.threads}
            cfg = AgentConfig.ablation(name).with_values({**overrides, **values})
            for ep in episodes:
                for b in backends:  # back to back: both backends see the same load
                    detector, encoder, clock = pairs[b]
                    for k in clock:
                        clock[k] = 0.0
                    agent = T2NavAgent(cfg, wc, detector=detector, encoder=encoder)
                    c0 = time.process_time()
                    rec = run_episode(worlds[kind], ep, agent, seed=0)
                    cpu = time.process_time() - c0
                    n = max(rec.timings.steps, 1)
                    row = per.setdefault(f"{name}/{kind}/{b}", {})
                    sample = {
                        "sps": rec.timings.steps_per_s,
                        "cpu_sps": n / max(cpu, 1e-9),
                        "cpu_ms": 1000.0 * cpu / n,
                        "world": 1000.0 * rec.timings.world_s / n,
                        **{k: 1000.0 * clock[k] / n for k in ("detector", "decode", "encoder")},
                        **{k: 1000.0 * rec.agent.timings[k] / n for k in PARTS},
                    }
                    sample["rest"] = sample["cpu_ms"] - sum(
                        sample[k] for k in ("detector", "decode", "encoder")
                    )
                    for k, v in sample.items():
                        row.setdefault(k, []).append(v)
    return {col: {k: statistics.median(v) for k, v in row.items()} for col, row in per.items()}


def table(rows, keys, title: str) -> None:
    """Print one line per key, one column per row name (``onnxruntime`` shown as ``ort``)."""
    names = [n.replace("onnxruntime", "ort") for n in rows]
    width = max(12, *(len(n) + 2 for n in names))
    head = f"{title:<24}" + "".join(f"{n:>{width}}" for n in names)
    print(head)
    print("-" * len(head))
    for k in keys:
        print(f"{k:<24}" + "".join(f"{rows[n][k]:{width}.2f}" for n in rows))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="2 episodes, 120 steps")
    ap.add_argument("--episodes", type=int, default=6)
    ap.add_argument("--max-steps", type=int, default=300)
    ap.add_argument("--configs", default="baseline,full")
    ap.add_argument("--perception", default="oracle,learned")
    ap.add_argument("--backends", default="torch,onnxruntime", help="first = the baseline")
    ap.add_argument("--threads", type=int, default=1, help="threads of the detector")
    ap.add_argument("--weights", default=None, help="learned detector weights (default shipped)")
    ap.add_argument("--out", default=None, help="JSON with the raw numbers")
    ap.add_argument(
        "--set", action="append", default=[], help="agent override, e.g. matching.reid=off"
    )
    args = ap.parse_args(argv)
    n_ep, max_steps = (2, 120) if args.quick else (args.episodes, args.max_steps)
    kinds = args.perception.split(",")
    backends = args.backends.split(",")
    import torch  # before any GL context: torch imported after one segfaults here

    torch.set_num_threads(args.threads)

    from t2nav.perception.backends import onnxruntime_version, resolve_backend
    from t2nav.worlds.config import WorldConfig
    from t2nav.worlds.episodes import load_split

    for b in backends:
        resolve_backend(b)  # unknown or missing backends fail before any world is built
    wc = replace(WorldConfig(), max_steps=max_steps)
    episodes = load_split(None, "ci").episodes[:n_ep]
    worlds = {k: make_world(wc, ids=k == "oracle") for k in kinds}
    for world in worlds.values():
        for ep in episodes:  # build every scene's renderer before timing
            world.reset(ep)
    base_rates, base_cpu = world_only(worlds[kinds[0]], episodes, max_steps)
    base_ms = 1000.0 / statistics.median(base_rates)
    rows = run(args, wc, episodes, worlds, kinds, backends)
    for world in worlds.values():
        world.close()

    print(
        f"agent_bench: {n_ep} ci episodes, <= {max_steps} steps, {wc.width_px}x{wc.height_px}"
        f" px, detector threads {args.threads}, torch {torch.__version__}, onnxruntime "
        f"{onnxruntime_version() or 'missing'}, 2 shared cores"
    )
    print(
        f"world only (scripted policy): {statistics.median(base_rates):6.1f} steps/s "
        f"({base_ms:.1f} ms/step), {statistics.median(base_cpu):6.1f} CPU steps/s"
    )
    print()
    table(rows, (*CPU_PARTS, "cpu_ms", "cpu_sps"), "CPU ms/step (median)")
    print()
    table(rows, ("world", *PARTS, "sps"), "wall ms/step (median)")
    print()
    for col in rows:
        name, kind, b = col.split("/")
        ref = rows[f"{name}/{kind}/{backends[0]}"]
        line = f"{col:<34} CPU steps/s {rows[col]['cpu_sps']:7.1f}"
        line += f"  = {rows[col]['cpu_sps'] / ref['cpu_sps']:.2f} x {backends[0]}"
        if kind == "learned" and f"{name}/oracle/{b}" in rows:
            line += f", {rows[col]['cpu_sps'] / rows[f'{name}/oracle/{b}']['cpu_sps']:.2f} x oracle"
        print(line)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        doc = {"world_only_sps": base_rates, "world_only_cpu_sps": base_cpu, "rows": rows}
        Path(args.out).write_text(json.dumps(doc, indent=1))
    goal = {"oracle": 20.0, "learned": 25.0}
    ok = all(rows[n]["sps"] >= goal[n.split("/")[1]] for n in rows)
    print("wall goals (oracle >= 20, learned >= 25 steps/s):", "met" if ok else "NOT met")
    learned = [n for n in rows if n.split("/")[1:] == ["learned", "onnxruntime"]]
    if learned:
        met = all(rows[n]["cpu_sps"] >= 100.0 for n in learned)
        rates = ", ".join(f"{n} {rows[n]['cpu_sps']:.1f}" for n in learned)
        verdict = "met" if met else "NOT met"
        print(f"CPU target (learned, onnxruntime >= 100 steps/s): {verdict} ({rates})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
