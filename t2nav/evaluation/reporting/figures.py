"""The kit's own versions of the paper's Figures 6 and 7, and an episode animation.

- **Figure 6 (frontier choices)**: for each selected episode, the baseline and T²-Nav side by
  side on the house's top-down map, each with its trajectory and the frontier goals it chose,
  numbered in the order chosen.
- **Figure 7 (trajectories)**: both trajectories overlaid on one map per episode.
- **Summary**: SR and SPL per configuration with bootstrap intervals (:func:`plot_summary`).

The episode animation is in :mod:`t2nav.evaluation.reporting.animation`.

Episode selection is a stated rule, not a hand pick: among the episodes both configurations
ran, the ones with the largest absolute difference in path length (ties by key), so cases
where T²-Nav does worse are shown as readily as cases where it does better.

Trajectories and frontier goals come from the per-episode records the runner writes with
``log_dir`` (:func:`t2nav.evaluation.runs.logs.read_log`): ``record.positions`` (world metres) and
``record.agent.frontier_goals()``, which the agent logs in the episode frame (x along the start
heading, y to the left, metres) and :func:`t2nav.core.frames.episode_to_world` maps to world x-z.

Introduced in notebook 06.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from t2nav.core.frames import episode_to_world
from t2nav.core.record import EpisodeRecord
from t2nav.evaluation.reporting.stats import METRICS, summarize
from t2nav.evaluation.runs.datasets import episode_key
from t2nav.evaluation.runs.files import read_results
from t2nav.evaluation.runs.lines import line_key
from t2nav.evaluation.runs.logs import log_path, read_log
from t2nav.worlds.topdown import plot_topdown

COLORS = {"baseline": "tab:orange", "full": "tab:blue", "term": "tab:green", "tslc": "tab:purple"}
LABELS = {"baseline": "Baseline (UniGoal-like)", "full": "T²-Nav", "term": "+TeRM", "tslc": "+TSLC"}


def _axes(ax, figsize: tuple[float, float]):
    """``ax``, or the axes of a new figure of ``figsize`` inches."""
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=figsize)[1] if ax is None else ax


def pick_episodes(
    lines_a: Sequence[dict[str, Any]], lines_b: Sequence[dict[str, Any]], n: int = 3
) -> list[str]:
    """Keys of the ``n`` shared episodes with the largest |path length difference|.

    Ties are broken by key, so the choice is a stated rule, never a hand pick.

    Introduced in notebook 08.
    """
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


def plot_run_on_map(
    spec,
    episode,
    goal,
    record: EpisodeRecord,
    line=None,
    config="full",
    ax=None,
    frontiers=True,
    base=True,
):
    """One configuration's trajectory (and frontier goals) on the house map.

    Parameters
    ----------
    spec : :class:`t2nav.worlds.scene.SceneSpec`
    episode, goal : the episode and its :class:`InstanceImageGoal`
    record : :class:`t2nav.core.record.EpisodeRecord` (``positions`` (T + 1, 3) world metres)
    line : optional result line, for the legend
    base : draw the map first (False to overlay on an existing map)

    Returns
    -------
    matplotlib.axes.Axes

    Introduced in notebook 08.
    """
    ax = _axes(ax, (5, 5))
    if base:
        plot_topdown(spec, episode=episode, goal=goal, ax=ax, labels=False)
    pos = record.positions
    color = COLORS.get(config, "black")
    label = LABELS.get(config, config) + (f" ({_outcome(line)})" if line else "")
    # the baseline wide and under, the others dashed on top: both stay visible where they agree
    wide = {"ls": "-", "lw": 3.0, "alpha": 0.75}
    style = wide if config == "baseline" else {"ls": "--", "lw": 1.8}
    z = 7 if config == "baseline" else 8
    ax.plot(pos[:, 0], pos[:, 2], color=color, label=label, zorder=z, **style)
    ax.plot(
        pos[-1, 0],
        pos[-1, 2],
        "o",
        color=color,
        mec="k",
        ms=7,
        zorder=z + 2,
        label=f"{LABELS.get(config, config)}: stop",
    )
    if frontiers:
        fw = episode_to_world(
            episode.start_position, episode.start_yaw, record.agent.frontier_goals()
        )
        if len(fw):
            ax.scatter(
                fw[:, 0],
                fw[:, 1],
                marker="X",
                s=40,
                color=color,
                edgecolor="k",
                linewidth=0.5,
                zorder=9,
                label="frontier goals (in order)",
            )
            for i, (x, z) in enumerate(fw[:12], start=1):
                ax.annotate(
                    str(i),
                    (x, z),
                    fontsize="small",
                    color=color,
                    zorder=9,
                    xytext=(3, 3),
                    textcoords="offset points",
                )
    # below the map, so it covers neither house nor path
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize="small", framealpha=0.85)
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

    Introduced in notebook 08.
    """
    import matplotlib.pyplot as plt

    run_dir = Path(run_dir)
    lines = {c: {line_key(ln): ln for ln in read_results(run_dir / f"{c}.jsonl")} for c in configs}
    if keys is None:
        keys = pick_episodes(list(lines[configs[0]].values()), list(lines[configs[1]].values()), n)
    keys = [k for k in keys if all(log_path(run_dir / "logs" / c, k).exists() for c in configs)]
    if not keys:
        raise ValueError(f"run_dir {str(run_dir)!r}: no episode has logs of {list(configs)}")
    eps = {episode_key(e): e for e in dataset.episodes}
    fig6, ax6 = plt.subplots(
        len(keys), len(configs), figsize=(4.2 * len(configs), 6.2 * len(keys)), squeeze=False
    )
    width = min(max(4.4 * len(keys), 6.4), 10.0)  # wider figures are shrunk below legible text
    fig7, ax7 = plt.subplots(
        1, len(keys), figsize=(width, min(width / len(keys), 4.4) + 2.8), squeeze=False
    )
    for i, k in enumerate(keys):
        ep = eps[k]
        goal = dataset.goal_of(ep)
        spec = scene_spec_of(ep.scene_id)
        for j, c in enumerate(configs):
            record = read_log(log_path(run_dir / "logs" / c, k))
            plot_run_on_map(spec, ep, goal, record, lines[c].get(k), c, ax=ax6[i, j])
            ax6[i, j].set_title(f"{LABELS.get(c, c)}: {k}", fontsize=10)
            plot_run_on_map(
                spec,
                ep,
                goal,
                record,
                lines[c].get(k),
                c,
                ax=ax7[0, i],
                frontiers=False,
                base=(j == 0),
            )
        ax7[0, i].set_title(k, fontsize=10)
    rule = "episodes with the largest |path-length difference| between the two"
    fig6.suptitle(
        f"Frontier choices (X, numbered in order) of {' vs '.join(configs)}\n{rule}", fontsize=10
    )
    fig7.suptitle(f"Trajectories of {' vs '.join(configs)}\n{rule}", fontsize=10)
    for fig in (fig6, fig7):
        fig.set_layout_engine("constrained")
    return fig6, fig7


def plot_summary(runs: dict[str, list], ax=None, n_resamples: int = 10_000, seed: int = 0):
    """SR and SPL (1.0 m and 0.1 m) per configuration with 95% bootstrap intervals.

    Parameters
    ----------
    runs : {config: result lines}, from :func:`t2nav.evaluation.reporting.paper_tables.load_runs`

    Returns
    -------
    matplotlib.axes.Axes

    Introduced in notebook 06.
    """
    ax = _axes(ax, (7, 3.6))
    names = list(runs)
    width = 0.8 / len(names)
    for i, name in enumerate(names):
        s = summarize(runs[name], n_resamples=n_resamples, seed=seed)
        x = np.arange(len(METRICS)) + (i - (len(names) - 1) / 2) * width
        means = np.array([s[f].mean for f, _ in METRICS])
        err = np.array([[s[f].mean - s[f].low, s[f].high - s[f].mean] for f, _ in METRICS]).T
        ax.bar(
            x,
            means,
            width,
            yerr=err,
            capsize=3,
            color=COLORS.get(name, None),
            label=f"{LABELS.get(name, name)} (N={s.n})",
        )
    ax.set_xticks(np.arange(len(METRICS)))
    ax.set_xticklabels([label for _, label in METRICS])
    ax.set_ylabel("percent")
    ax.set_ylim(0, 100)
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))  # off the bars
    ax.set_title("Kit runs: means with 95% bootstrap intervals", fontsize=10)
    return ax
