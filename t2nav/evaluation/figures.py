"""The kit's own versions of the paper's Figures 6 and 7, and an episode animation.

- **Figure 6 (frontier choices)**: for each selected episode, the baseline and T²-Nav side by
  side on the house's top-down map, each with its trajectory and the frontier goals it chose,
  numbered in the order chosen.
- **Figure 7 (trajectories)**: both trajectories overlaid on one map per episode.
- **Animation**: a GIF of one episode, the agent's RGB view beside the goal image.

Episode selection is a stated rule, not a hand pick: among the episodes both configurations
ran, the ones with the largest absolute difference in path length (ties by key), so cases
where T²-Nav does worse are shown as readily as cases where it does better.

Trajectories and frontier goals come from the per-episode logs the runner writes with
``log_dir`` (:func:`t2nav.evaluation.episode_run.read_log`). Frontier goals are logged by the agent
in the episode frame (x along the start heading, y to the left, metres) and mapped to world
x-z with :func:`episode_to_world`.

Introduced in notebook 05.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from t2nav.evaluation.results import line_key

COLORS = {"baseline": "tab:orange", "full": "tab:blue", "term": "tab:green", "tslc": "tab:purple"}
LABELS = {"baseline": "Baseline (UniGoal-like)", "full": "T²-Nav", "term": "+TeRM",
          "tslc": "+TSLC"}  # fmt: skip


def episode_to_world(episode, xy) -> np.ndarray:
    """Episode-frame points (n, 2) (x forward at start, y left; m) to world x-z (n, 2).

    The episode frame's origin is the start position and its x axis the start heading
    ``(-sin yaw, -cos yaw)`` in world x-z (habitat's convention, y up); its y axis (left) is
    ``(-cos yaw, sin yaw)``.
    """
    p = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    yaw = float(episode.start_yaw)
    fwd = np.array([-math.sin(yaw), -math.cos(yaw)])
    left = np.array([-math.cos(yaw), math.sin(yaw)])
    start = np.array([episode.start_position[0], episode.start_position[2]], dtype=np.float64)
    return start + p[:, :1] * fwd + p[:, 1:2] * left


def frontier_goals(log: dict[str, Any]) -> np.ndarray:
    """Frontier goals an agent log records, (k, 2) episode-frame metres, in the order chosen.

    Reads ``log["frontier_goals"]`` when present (the runner's slim logs), otherwise derives it
    from the per-step records of :class:`t2nav.agent.T2NavAgent`: the step's ``subgoal`` while
    no candidate is targeted (``target`` is None) is a frontier; repeats are dropped.
    """
    if log.get("frontier_goals"):
        return np.asarray(log["frontier_goals"], dtype=np.float64).reshape(-1, 2)
    pts: list[list[float]] = []
    steps = log.get("steps", ())
    for rec in steps if isinstance(steps, list) else ():
        sub = rec.get("subgoal")
        if sub is None or rec.get("target") is not None:
            continue
        xy = [float(sub[0]), float(sub[1])]
        if not pts or np.hypot(pts[-1][0] - xy[0], pts[-1][1] - xy[1]) > 1e-6:
            pts.append(xy)
    return np.asarray(pts, dtype=np.float64).reshape(-1, 2)


def pick_episodes(
    lines_a: Sequence[dict[str, Any]], lines_b: Sequence[dict[str, Any]], n: int = 3
) -> list[str]:
    """Keys of the ``n`` shared episodes with the largest |path length difference|."""
    by_b = {line_key(ln): ln for ln in lines_b}
    scored = []
    for ln in lines_a:
        k = line_key(ln)
        if k in by_b:
            scored.append((-abs(ln["path_length_m"] - by_b[k]["path_length_m"]), k))
    return [k for _, k in sorted(scored)[:n]]


def _outcome(line: dict[str, Any]) -> str:
    ok = "success" if line["success_1m"] else "failure"
    return f"{ok}, {line['path_length_m']:.1f} m, SPL {100 * line['spl_1m']:.0f}"


def plot_run_on_map(spec, episode, goal, log, line=None, config="full", ax=None,
                    frontiers=True, base=True):  # fmt: skip
    """One configuration's trajectory (and frontier goals) on the house map.

    Parameters
    ----------
    spec : :class:`t2nav.worlds.scene.SceneSpec`
    episode, goal : the episode and its :class:`InstanceImageGoal`
    log : episode log (``positions`` (T + 1, 3) world metres, ``log`` the agent's)
    line : optional result line, for the legend
    base : draw the map first (False to overlay on an existing map)

    Returns
    -------
    matplotlib.axes.Axes

    Introduced in notebook 05.
    """
    import matplotlib.pyplot as plt

    from t2nav.worlds.topdown import plot_topdown

    if ax is None:
        _, ax = plt.subplots(figsize=(5, 5))
    if base:
        plot_topdown(spec, episode=episode, goal=goal, ax=ax, labels=False)
    pos = np.asarray(log["positions"], dtype=np.float64)
    color = COLORS.get(config, "black")
    label = LABELS.get(config, config) + (f" ({_outcome(line)})" if line else "")
    ax.plot(pos[:, 0], pos[:, 2], "-", color=color, lw=1.8, label=label, zorder=7)
    ax.plot(pos[-1, 0], pos[-1, 2], "o", color=color, ms=6, zorder=8)
    if frontiers:
        fw = episode_to_world(episode, frontier_goals(log.get("log", {})))
        if len(fw):
            ax.scatter(fw[:, 0], fw[:, 1], marker="X", s=40, color=color, edgecolor="k",
                       linewidth=0.5, zorder=9)  # fmt: skip
            for i, (x, z) in enumerate(fw[:12], start=1):
                ax.annotate(str(i), (x, z), fontsize=7, color=color, zorder=9,
                            xytext=(3, 3), textcoords="offset points")  # fmt: skip
    ax.legend(loc="best", fontsize=6, framealpha=0.85)
    return ax


def comparison_figures(
    run_dir: str | Path,
    dataset,
    scene_spec_of,
    keys: Sequence[str] | None = None,
    configs: Sequence[str] = ("baseline", "full"),
    n: int = 3,
):
    """Figure 6 (frontier choices, side by side) and Figure 7 (trajectories overlaid).

    Parameters
    ----------
    run_dir : folder with ``<config>.jsonl`` and ``logs/<config>/``
    dataset : the :class:`t2nav.worlds.episodes.Dataset` the run used
    scene_spec_of : callable ``scene_id -> SceneSpec``
    keys : episode keys to draw (default :func:`pick_episodes`)

    Returns
    -------
    (fig6, fig7) : matplotlib figures
    """
    import matplotlib.pyplot as plt

    from t2nav.evaluation.episode_run import episode_key, log_path, read_log
    from t2nav.evaluation.results import read_results

    run_dir = Path(run_dir)
    lines = {c: {line_key(ln): ln for ln in read_results(run_dir / f"{c}.jsonl")} for c in configs}
    if keys is None:
        keys = pick_episodes(list(lines[configs[0]].values()), list(lines[configs[1]].values()), n)
    keys = [k for k in keys if all(log_path(run_dir / "logs" / c, k).exists() for c in configs)]
    if not keys:
        raise ValueError(f"run_dir {str(run_dir)!r}: no episode has logs of {list(configs)}")
    eps = {episode_key(e): e for e in dataset.episodes}
    fig6, ax6 = plt.subplots(len(keys), len(configs), figsize=(4.2 * len(configs), 4.2 * len(keys)),
                             squeeze=False)  # fmt: skip
    fig7, ax7 = plt.subplots(1, len(keys), figsize=(4.4 * len(keys), 4.4), squeeze=False)
    for i, k in enumerate(keys):
        ep = eps[k]
        goal = dataset.goal_of(ep)
        spec = scene_spec_of(ep.scene_id)
        for j, c in enumerate(configs):
            log = read_log(log_path(run_dir / "logs" / c, k))
            plot_run_on_map(spec, ep, goal, log, lines[c].get(k), c, ax=ax6[i, j])
            ax6[i, j].set_title(f"{LABELS.get(c, c)}: {k}", fontsize=9)
            plot_run_on_map(spec, ep, goal, log, lines[c].get(k), c, ax=ax7[0, i],
                            frontiers=False, base=(j == 0))  # fmt: skip
        ax7[0, i].set_title(k, fontsize=9)
    rule = "episodes with the largest |path-length difference| between the two"
    fig6.suptitle(f"Frontier choices (X, numbered in order) of {' vs '.join(configs)}\n{rule}",
                  fontsize=9)  # fmt: skip
    fig7.suptitle(f"Trajectories of {' vs '.join(configs)}\n{rule}", fontsize=9)
    fig6.tight_layout()
    fig7.tight_layout()
    return fig6, fig7


class RecordingWorld:
    """Wraps a World and keeps every observation's RGB (and the goal image) for an animation."""

    def __init__(self, world):
        self.world = world
        self.frames: list[np.ndarray] = []
        self.goal_rgb: np.ndarray | None = None

    def reset(self, episode):
        obs = self.world.reset(episode)
        self.frames = [np.asarray(obs.rgb).copy()]
        self.goal_rgb = np.asarray(obs.goal.rgb).copy()
        return obs

    def step(self, action):
        obs = self.world.step(action)
        self.frames.append(np.asarray(obs.rgb).copy())
        return obs

    def __getattr__(self, name):
        return getattr(self.world, name)

    @property
    def episode_over(self) -> bool:
        return self.world.episode_over


def _side_by_side(frame: np.ndarray, goal: np.ndarray | None, scale: int) -> np.ndarray:
    f = np.repeat(np.repeat(frame, scale, axis=0), scale, axis=1)
    if goal is None:
        return f
    g = np.repeat(np.repeat(goal, scale, axis=0), scale, axis=1)
    h = max(f.shape[0], g.shape[0])
    pad = lambda a: np.pad(a, ((0, h - a.shape[0]), (0, 4), (0, 0)))  # noqa: E731
    return np.concatenate([pad(f), pad(g)], axis=1)[:, :-4]


def write_gif(frames: Sequence[np.ndarray], path: str | Path, goal_rgb=None, fps: int = 8,
              scale: int = 1, every: int = 1) -> Path:  # fmt: skip
    """Write RGB frames (T, H, W, 3) uint8 as a looping GIF, the goal image on the right."""
    import imageio.v3 as iio

    if len(frames) == 0:
        raise ValueError("frames is empty")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    seq = [_side_by_side(np.asarray(f, np.uint8), goal_rgb, scale) for f in frames[::every]]
    iio.imwrite(path, np.stack(seq), duration=int(1000 / fps), loop=0)
    return path


def episode_gif(world, episode, agent, path, episode_fn=None, seed: int = 0, **kw) -> Path:
    """Run ``episode`` once with ``agent`` and write its animation to ``path`` (GIF).

    Introduced in notebook 05.
    """
    if episode_fn is None:
        from t2nav.agent.episode import run_episode as episode_fn
    rec = RecordingWorld(world)
    episode_fn(rec, episode, agent, seed=seed)
    return write_gif(rec.frames, path, goal_rgb=rec.goal_rgb, **kw)


def plot_summary(runs: dict[str, list], ax=None, n_resamples: int = 10_000, seed: int = 0):
    """SR and SPL (1.0 m and 0.1 m) per configuration with 95% bootstrap intervals.

    Parameters
    ----------
    runs : {config: result lines}, from :func:`t2nav.evaluation.tables.load_runs`

    Returns
    -------
    matplotlib.axes.Axes

    Introduced in notebook 05.
    """
    import matplotlib.pyplot as plt

    from t2nav.evaluation.stats import METRICS, summarize

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.6))
    names = list(runs)
    width = 0.8 / len(names)
    for i, name in enumerate(names):
        s = summarize(runs[name], n_resamples=n_resamples, seed=seed)
        x = np.arange(len(METRICS)) + (i - (len(names) - 1) / 2) * width
        means = np.array([s[f].mean for f, _ in METRICS])
        err = np.array([[s[f].mean - s[f].low, s[f].high - s[f].mean] for f, _ in METRICS]).T
        ax.bar(x, means, width, yerr=err, capsize=3, color=COLORS.get(name, None),
               label=f"{LABELS.get(name, name)} (N={s.n})")  # fmt: skip
    ax.set_xticks(np.arange(len(METRICS)))
    ax.set_xticklabels([label for _, label in METRICS])
    ax.set_ylabel("percent")
    ax.set_ylim(0, 100)
    ax.legend(fontsize=8)
    ax.set_title("Kit runs: means with 95% bootstrap intervals", fontsize=10)
    return ax
