"""Benchmark of MeshWorld against MiniHouseWorld on the ci split, in the same process.

Run ``.venv/bin/python bench/mesh_bench.py [--quick] [--configs full,baseline] [--split val
--per-house 2] [--no-render]``. It exports the split's houses (``t2nav worlds export``) into a
temporary folder, then measures:

1. ``render``: one 160 x 120 frame with RGB + depth + instance ids from the episodes' start
   cameras: MiniWorld (MiniHouseWorld.render_view, the baseline), MeshWorld's moderngl
   renderer and, if ``pyrender`` imports, pyrender-maintained (a FLAT colour pass of the
   visual GLB plus a FLAT pass of the semantic GLB, ``PYOPENGL_PLATFORM=egl``);
2. ``world step``: a scripted forward/turn policy in each world (motion + all images);
3. the agent on the split's episodes (all, or the first ``--per-house`` of each house) in
   both worlds: SR and SPL at 1 m (d0 = the episode's ``info.geodesic_distance``), the agent's
   steps/s, and how many episodes end the same way in both worlds.

The machine has 2 cores shared with other jobs: absolute times are noisy, the ratios
(measured in one run) are the result.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import tempfile
import time
from pathlib import Path


def _time(fn, n: int) -> float:
    fn()
    ts = []
    for i in range(n):
        t = time.perf_counter()
        fn(i)
        ts.append(time.perf_counter() - t)
    return 1000.0 * statistics.median(ts)


def _pyrender(glb: Path, cams, n: int):
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    try:
        import pyrender
        import trimesh
    except Exception:  # not installed (its pyglet>=2 pin clashes with MiniWorld's)
        return None
    from t2nav.worlds.mesh.render import camera_matrix

    scenes = []
    for path in (glb, glb.with_name(glb.name[:-4] + ".semantic.glb")):
        sc = pyrender.Scene(ambient_light=[1.0, 1.0, 1.0], bg_color=[0, 0, 0, 0])
        for g in trimesh.load(str(path), force="scene", process=False).geometry.values():
            sc.add(pyrender.Mesh.from_trimesh(g, smooth=False))
        yfov = 2 * math.atan(math.tan(math.radians(79.0) / 2) * 120 / 160)
        node = sc.add(pyrender.PerspectiveCamera(yfov=yfov, znear=0.01, zfar=100.0))
        scenes.append((sc, node))
    r = pyrender.OffscreenRenderer(160, 120)

    def frame(i=0):
        pose = camera_matrix(*cams[i % len(cams)])
        for sc, node in scenes:
            sc.set_pose(node, pose)
            r.render(sc, flags=pyrender.RenderFlags.FLAT)

    ms = _time(frame, n)
    r.delete()
    return ms


def _run_agent(world, episodes, cfg_name, wc, encoder):
    from t2nav.agent import AgentConfig, T2NavAgent, run_episode
    from t2nav.evaluation.metrics.episode import episode_metrics, metric_key

    succ, spls, sps = [], [], []
    for ep in episodes:
        agent = T2NavAgent(AgentConfig.ablation(cfg_name), wc, encoder=encoder)
        rec = run_episode(world, ep, agent, seed=0)
        stop = bool(rec.actions) and rec.actions[-1] == 0
        dist = world.geodesic_distance_to_goal(rec.positions[-1])
        m = episode_metrics(rec.positions, stop, dist, ep.geodesic_distance, (1.0,))
        succ.append(float(m[metric_key("success", 1.0)]))
        spls.append(float(m[metric_key("spl", 1.0)]))
        sps.append(rec.timings.steps_per_s or 0.0)
    return succ, spls, sps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer frames, 4 episodes, 150 steps")
    ap.add_argument("--configs", default="full", help="agent ablations (comma-separated)")
    ap.add_argument("--split", default="ci", help="ci or val")
    ap.add_argument("--per-house", type=int, default=0, help="first k episodes a house (0: all)")
    ap.add_argument("--no-render", action="store_true", help="skip the render/step timings")
    args = ap.parse_args(argv)
    import numpy as np

    from t2nav.core.contracts import Action
    from t2nav.worlds.config import WorldConfig
    from t2nav.worlds.episodes import load_split
    from t2nav.worlds.mesh.export import export_split
    from t2nav.worlds.mesh.world import MeshWorld
    from t2nav.worlds.minihouse import MiniHouseWorld

    n = 40 if args.quick else 200
    wc = WorldConfig(max_steps=150) if args.quick else WorldConfig()
    tmp = tempfile.TemporaryDirectory()
    out = Path(tmp.name)
    export_split(args.split, out)
    mesh, mds = MeshWorld.from_split(out / "instance_imagenav", args.split, config=wc)
    mini, sds = MiniHouseWorld(wc), load_split(None, args.split)
    eps = list(zip(sds.episodes, mds.episodes))[: 4 if args.quick else None]
    if args.per_house:
        seen: dict = {}
        eps = [e for e in eps if seen.setdefault(e[0].scene_id, []).append(e) or
               len(seen[e[0].scene_id]) <= args.per_house]  # fmt: skip
    s0, m0 = eps[0]
    mini.reset(s0)
    mesh.reset(m0)
    cams = []
    for s, _ in eps:
        p = np.asarray(s.start_position) + [0.0, 0.88, 0.0]
        for k in range(8):
            cams.append((p, s.start_yaw + k * math.pi / 4))
    cams = [c for c in cams][: 8 * 3]
    if args.no_render:
        return _agents(args, wc, eps, mini, mesh, tmp)
    t_mini = _time(lambda i=0: mini.render_view(*cams[i % len(cams)], scene_id=s0.scene_id), n)
    t_mesh = _time(lambda i=0: mesh.render_view(cams[i % len(cams)][0], cams[i % len(cams)][1],
                                                scene_id=m0.scene_id), n)  # fmt: skip
    print(f"mesh_bench: ci, {wc.width_px}x{wc.height_px} px RGB + depth + ids, 2 shared cores")
    print(f"{'render (ms/frame, median)':<34}{'ms':>8}{'ratio':>8}")
    rows = [("MiniWorld (MiniHouseWorld)", t_mini), ("moderngl (MeshWorld)", t_mesh)]
    for name, t in rows:
        print(f"{name:<34}{t:8.2f}{t / t_mini:8.2f}")

    rng = np.random.default_rng(0)
    acts = rng.choice([Action.MOVE_FORWARD] * 3 + [Action.TURN_LEFT, Action.TURN_RIGHT], n)
    step_ms = {}
    for name, world, ep in (("MiniHouseWorld", mini, s0), ("MeshWorld", mesh, m0)):
        world.reset(ep)
        step_ms[name] = _time(lambda i=0, w=world, e=ep: (w.reset(e) if w.episode_over else None,
                                                          w.step(int(acts[i % n]))), n)  # fmt: skip
    line = "".join(f"{k}: {v:.2f}  " for k, v in step_ms.items())
    ratio = step_ms["MeshWorld"] / step_ms["MiniHouseWorld"]
    print(f"{'world step (ms, median)':<34}{line}ratio {ratio:.2f}")

    # pyrender last: PyOpenGL's EGL context stays current and breaks pyglet's afterwards
    t_pyr = _pyrender(mesh.scene_path(m0.scene_id), cams, max(10, n // 5))
    if t_pyr is not None:
        print(f"{'pyrender-maintained render':<34}{t_pyr:8.2f}{t_pyr / t_mini:8.2f}")
    return _agents(args, wc, eps, mini, mesh, tmp)


def _agents(args, wc, eps, mini, mesh, tmp) -> int:
    import numpy as np

    from t2nav.agent import AgentConfig
    from t2nav.perception.encoders import make_encoder

    encoder = make_encoder(AgentConfig().encoder)
    print(f"agent on {len(eps)} {args.split} episodes, <= {wc.max_steps} steps: SR / SPL at 1 m, "
          f"steps/s")  # fmt: skip
    for cfg in args.configs.split(","):
        res, per = {}, {}
        for name, world, k in (("MiniHouseWorld", mini, 0), ("MeshWorld", mesh, 1)):
            succ, spls, sps = _run_agent(world, [e[k] for e in eps], cfg, wc, encoder)
            res[name], per[name] = (np.mean(succ), np.mean(spls), statistics.median(sps)), succ
            print(f"  {cfg:<10}{name:<16}SR {100 * res[name][0]:5.1f}%  SPL {res[name][1]:.3f}"
                  f"  {res[name][2]:6.1f} steps/s", flush=True)  # fmt: skip
        same = sum(a == b for a, b in zip(per["MiniHouseWorld"], per["MeshWorld"]))
        print(f"  {cfg:<10}steps/s ratio MeshWorld / MiniHouseWorld "
              f"{res['MeshWorld'][2] / max(res['MiniHouseWorld'][2], 1e-9):.2f}; same outcome "
              f"in {same}/{len(eps)} episodes; differing: "
              f"{[e[0].episode_id for e, a, b in zip(eps, *per.values()) if a != b]}")  # fmt: skip
    mesh.close()
    tmp.cleanup()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
