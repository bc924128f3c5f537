"""Figures of one episode: detections, the map with frontiers, the two graphs, trajectories.

Every function takes ``ax=None`` (a new figure) and returns the axes; none calls ``show``.
Text uses the style's relative sizes (``"small"`` is 9 pt with :func:`t2nav.notebook_setup`),
every marker and colour is in a legend, and labels that would collide are spread apart by
:func:`place_labels`.

Introduced in notebook 05.
"""

from __future__ import annotations

import numpy as np

from t2nav.agent.labels import place_labels

__all__ = [
    "map_image",
    "place_labels",
    "plot_detections",
    "plot_goal_graph",
    "plot_map",
    "plot_scene_graph",
    "plot_trajectory",
]

#: white box behind labels drawn on images, so a label reads on any colour
LABEL_BOX = {"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8}


def _ax(ax, figsize=(5, 4)):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=figsize)
    return ax


def _segment(ax, p, q, **style) -> None:
    ax.plot([p[0], q[0]], [p[1], q[1]], "-", **style)


def plot_detections(rgb, detections, ax=None, title=None):
    """An RGB frame with each detection's mask outline and label. Introduced in notebook 05."""
    ax = _ax(ax)
    ax.imshow(rgb)
    tops, texts, colors = [], [], []
    for k, d in enumerate(detections):
        ax.contour(d.mask.astype(float), levels=[0.5], colors=[f"C{k % 10}"], linewidths=1.5)
        r0, c0, _, c1 = d.bbox()
        tops.append((0.5 * (c0 + c1), r0))
        texts.append(d.label)
        colors.append(f"C{k % 10}")
    if texts:
        place_labels(ax, tops, texts, color=colors, bbox=LABEL_BOX, max_radius_pt=36.0)
    ax.set_axis_off()
    if title:
        ax.set_title(title)
    return ax


def map_image(occ, window=None):
    """(h, w, 3) float RGB of the map: white free, black obstacle, grey unknown; and extent.

    Introduced in notebook 05.
    """
    rs, cs = window if window is not None else occ.bbox(10)
    img = np.full((rs.stop - rs.start, cs.stop - cs.start, 3), 0.6)
    img[occ.free[rs, cs]] = 1.0
    img[occ.obstacle[rs, cs]] = 0.0
    c = occ.n // 2
    extent = [
        (cs.start - c) * occ.cell_m,
        (cs.stop - c) * occ.cell_m,
        (rs.start - c) * occ.cell_m,
        (rs.stop - c) * occ.cell_m,
    ]
    return img, extent


def _mark_start_goal(ax, start_xy, goal_xy) -> None:
    if start_xy is not None:
        ax.plot(
            *np.asarray(start_xy)[:2],
            "s",
            color="tab:green",
            mec="k",
            ms=9,
            zorder=8,
            label="start",
        )
    if goal_xy is not None:
        ax.plot(
            *np.asarray(goal_xy)[:2],
            "*",
            color="gold",
            mec="k",
            ms=15,
            zorder=8,
            label="goal object",
        )


def plot_map(
    occ,
    frontiers=(),
    poses=None,
    subgoal=None,
    blacklist=None,
    ax=None,
    title=None,
    goal_xy=None,
    legend=True,
):
    """The occupancy map (episode frame, metres) with frontiers, path, sub-goal, blacklist.

    The start is the first of ``poses`` (or the origin of the episode frame); ``goal_xy``
    (2,) marks the goal object when given. Every marker is in the legend.

    Introduced in notebook 05.
    """
    import matplotlib.patches as mpatches

    ax = _ax(ax, (6, 5))
    img, extent = map_image(occ)
    ax.imshow(img, origin="lower", extent=extent, interpolation="nearest")
    for k, f in enumerate(frontiers):
        xy = np.asarray(f.cells_xy if hasattr(f, "cells_xy") else f)
        ax.plot(
            xy[:, 0],
            xy[:, 1],
            ".",
            ms=2,
            color="tab:orange",
            label="frontier cells" if k == 0 else None,
        )
    start = (0.0, 0.0)
    if poses is not None and len(poses):
        p = np.asarray(poses)
        start = p[0, :2]
        ax.plot(p[:, 0], p[:, 1], "-", color="tab:blue", lw=1.5, label="path")
        ax.plot(p[-1, 0], p[-1, 1], "o", color="tab:blue", mec="k", ms=7, label="final pose")
    if subgoal is not None:
        ax.plot(subgoal[0], subgoal[1], "P", color="tab:red", ms=10, label="sub-goal")
    regions = list(blacklist.regions) if blacklist is not None else []
    for c, r, _ in regions:
        ax.add_patch(mpatches.Circle(c, r, color="tab:purple", alpha=0.25))
    _mark_start_goal(ax, start, goal_xy)
    ax.set_xlabel("x (m, start heading)")
    ax.set_ylabel("y (m, left)")
    ax.set_aspect("equal")
    ax.grid(False)
    if legend:
        handles, labels = ax.get_legend_handles_labels()
        if blacklist is not None:
            handles.append(mpatches.Patch(color="tab:purple", alpha=0.25))
            count = f"{len(regions)} discs" if regions else "none in this run"
            labels.append(f"TSLC blacklist ({count})")
        ax.legend(
            handles,
            labels,
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
            fontsize="small",
            markerscale=1.0,
        )
    if title:
        ax.set_title(title)
    return ax


def plot_scene_graph(
    sg,
    occ=None,
    highlight=(),
    ax=None,
    title=None,
    max_edge_m=1.5,
    goal_xy=None,
    start_xy=(0.0, 0.0),
):
    """Scene-graph nodes at their (x, y) with labels; ``near`` edges as thin lines.

    Labels are spread by :func:`place_labels`; candidates (``highlight``) are red, start and
    goal (when ``goal_xy`` is given) are marked.

    Introduced in notebook 05.
    """
    from matplotlib.lines import Line2D

    ax = _ax(ax, (6, 5))
    if occ is not None:
        img, extent = map_image(occ)
        ax.imshow(img, origin="lower", extent=extent, interpolation="nearest", alpha=0.5)
    nodes = list(sg.nodes.values())
    edges = False
    for i, a in enumerate(nodes):
        for b in nodes[i + 1 :]:
            if np.linalg.norm(a.position - b.position) <= max_edge_m:
                _segment(ax, a.position, b.position, color="0.5", lw=0.8)
                edges = True
    hot = [n.node_id in highlight for n in nodes]
    for n, h in zip(nodes, hot):
        ax.plot(
            n.position[0],
            n.position[1],
            "o",
            color="tab:red" if h else "tab:green",
            mec="k",
            mew=0.5,
            ms=8 if h else 6,
            zorder=5,
        )
    _mark_start_goal(ax, start_xy, goal_xy)
    ax.set_aspect("equal")
    ax.grid(False)
    if nodes:
        xy = np.array([n.position[:2] for n in nodes])
        pad = 0.8
        lo, hi = xy.min(0) - pad, xy.max(0) + pad
        if goal_xy is not None:
            g = np.asarray(goal_xy, dtype=float)[:2]
            lo, hi = np.minimum(lo, g - pad), np.maximum(hi, g + pad)
        if start_xy is not None:
            s0 = np.asarray(start_xy, dtype=float)[:2]
            lo, hi = np.minimum(lo, s0 - pad), np.maximum(hi, s0 + pad)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        texts = [f"{n.label}#{n.node_id}" for n in nodes]
        colors = ["tab:red" if h else "black" for h in hot]
        marks = [m for m in (start_xy, goal_xy) if m is not None]
        avoid = [np.asarray(m)[:2] for m in marks]
        place_labels(ax, xy, texts, color=colors, avoid=avoid, bbox=LABEL_BOX)
    handles = [
        Line2D([], [], marker="o", ls="", color="tab:red", mec="k", ms=8, label="candidate"),
        Line2D([], [], marker="o", ls="", color="tab:green", mec="k", ms=6, label="other node"),
    ]
    if edges:
        handles.append(Line2D([], [], color="0.5", lw=0.8, label=f"near (<= {max_edge_m} m)"))
    marks, names = ax.get_legend_handles_labels()
    ax.legend(
        handles + marks,
        [h.get_label() for h in handles] + names,
        fontsize="small",
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
    )
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title:
        ax.set_title(title)
    return ax


def plot_goal_graph(goal_graph, rgb=None, ax=None, title=None):
    """The goal image with the central node and the context nodes linked by their relations.

    Labels sit on a white box (readable on any object colour); an empty context is said in
    the axes.

    Introduced in notebook 05.
    """
    from matplotlib.lines import Line2D

    ax = _ax(ax)
    if rgb is not None:
        ax.imshow(rgb)
    cen = goal_graph.central
    if cen is None:
        ax.set_axis_off()
        return ax
    ax.plot(*cen.centroid_uv, "o", color="tab:red", mec="white", ms=9)
    ax.annotate(
        cen.label,
        cen.centroid_uv,
        xytext=(6, 6),
        textcoords="offset points",
        color="tab:red",
        fontsize="small",
        bbox=LABEL_BOX,
        weight="bold",
    )
    xy = [c.centroid_uv for c in goal_graph.context]
    for c in goal_graph.context:
        _segment(ax, cen.centroid_uv, c.centroid_uv, color="yellow", lw=1.5)
        ax.plot(*c.centroid_uv, "o", color="tab:cyan", mec="k", ms=7)
    if xy:
        texts = [f"{c.label}: {', '.join(c.relations)}" for c in goal_graph.context]
        place_labels(ax, xy, texts, bbox=LABEL_BOX)
    else:
        ax.text(
            0.5,
            0.04,
            "no context objects",
            transform=ax.transAxes,
            ha="center",
            fontsize="small",
            bbox=LABEL_BOX,
        )
    handles = [Line2D([], [], marker="o", ls="", color="tab:red", ms=8, label="central (goal)")]
    if xy:
        handles.append(
            Line2D(
                [], [], marker="o", ls="", color="tab:cyan", mec="k", ms=7, label="context object"
            )
        )
        handles.append(Line2D([], [], color="yellow", lw=1.5, label="relation"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    ax.set_axis_off()
    if title:
        ax.set_title(title)
    return ax


def plot_trajectory(
    log, ax=None, label=None, color="tab:blue", loops=True, lw=1.5, ls="-", zorder=3
):
    """An agent log's poses (episode frame) with its loop detections and the final pose.

    ``log`` is a :class:`t2nav.core.record.AgentLog` (``EpisodeRecord.agent``). Markers carry
    legend labels in the trajectory's colour: start (square), final pose (circle) and, with
    ``loops``, loop detections (x) and the places they matched (+). Draw a second agent with
    another ``ls``/``lw``/``zorder`` (e.g. dashed on top) so both stay visible.

    Introduced in notebook 05.
    """
    ax = _ax(ax)
    p = np.array([s.pose for s in log.steps])
    if len(p) == 0:
        return ax
    name = label or "agent"
    ax.plot(p[:, 0], p[:, 1], ls, color=color, lw=lw, label=label, zorder=zorder)
    ax.plot(
        p[0, 0], p[0, 1], "s", color=color, mec="k", ms=8, zorder=zorder + 1, label=f"{name}: start"
    )
    ax.plot(
        p[-1, 0],
        p[-1, 1],
        "o",
        color=color,
        mec="k",
        ms=7,
        zorder=zorder + 1,
        label=f"{name}: stop",
    )
    if loops and log.loop_detections:
        here = np.array([p[ev.t, :2] for ev in log.loop_detections if ev.t < len(p)])
        there = np.array([ev.matched_xy[:2] for ev in log.loop_detections])
        if len(here):
            ax.plot(
                here[:, 0],
                here[:, 1],
                "x",
                color=color,
                mew=2,
                ms=9,
                zorder=zorder + 2,
                label=f"{name}: loop detected",
            )
        ax.plot(
            there[:, 0],
            there[:, 1],
            "+",
            color=color,
            mew=2,
            ms=11,
            zorder=zorder + 2,
            label=f"{name}: matched place",
        )
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return ax
