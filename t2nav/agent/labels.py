"""Labels placed next to their points without overlapping: :func:`place_labels`.

A deterministic greedy layout (no extra dependency): each label takes the first free offset
on rings of growing radius around its point. Used by :mod:`t2nav.agent.plot`.

Introduced in notebook 05.
"""

from __future__ import annotations

import numpy as np

__all__ = ["place_labels"]


def _overlaps(a, b, pad: float = 1.0) -> bool:
    return not (a.x1 + pad < b.x0 or b.x1 + pad < a.x0 or a.y1 + pad < b.y0 or b.y1 + pad < a.y0)


def place_labels(
    ax, xy, texts, fontsize="small", color="black", max_radius_pt: float = 60.0, bbox=None, avoid=()
):
    """Write ``texts`` next to the points ``xy`` (k, 2) (data units) without overlaps.

    Deterministic greedy placement: each label, in order, takes the first of eight offsets on
    rings of growing radius (points) whose box overlaps neither a label already placed nor
    any of the points; a label moved past the first ring gets a thin leader line. ``bbox``
    (matplotlib text box properties) puts a box behind each label; ``avoid`` (m, 2) are
    further points (other markers) no label may cover.

    Introduced in notebook 05.

    Returns
    -------
    list of matplotlib.text.Annotation
    """
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    fig = ax.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    others = np.asarray(avoid, dtype=float).reshape(-1, 2)
    allxy = np.vstack([xy, others])
    pts_px = ax.transData.transform(allxy) if len(allxy) else np.zeros((0, 2))
    px_per_pt = fig.dpi / 72.0
    marker_r = 5.0 * px_per_pt  # half of the largest marker (ms=10)
    dirs = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]
    placed, out = [], []
    colors = color if isinstance(color, (list, tuple)) else [color] * len(texts)
    for k, (p, text) in enumerate(zip(xy, texts)):
        best = None
        for radius in np.arange(6.0, max_radius_pt + 1e-9, 6.0):
            for dx, dy in dirs:
                off = (dx * radius, dy * radius)
                ha = "left" if dx > 0 else "right" if dx < 0 else "center"
                va = "bottom" if dy > 0 else "top" if dy < 0 else "center"
                ann = ax.annotate(
                    text,
                    p,
                    xytext=off,
                    textcoords="offset points",
                    ha=ha,
                    va=va,
                    fontsize=fontsize,
                    color=colors[k],
                    bbox=bbox,
                )
                box = ann.get_window_extent(renderer)
                hits_label = any(_overlaps(box, b) for b in placed)
                hits_point = any(
                    box.x0 - marker_r < q[0] < box.x1 + marker_r
                    and box.y0 - marker_r < q[1] < box.y1 + marker_r
                    for q in pts_px
                )
                if not hits_label and not hits_point:
                    best = (ann, box, radius)
                    break
                ann.remove()
            if best is not None:
                break
        if best is None:  # crowded: the last ring's first offset
            off = (max_radius_pt, 0)
            ann = ax.annotate(
                text,
                p,
                xytext=off,
                textcoords="offset points",
                va="center",
                fontsize=fontsize,
                color=colors[k],
                bbox=bbox,
            )
            best = (ann, ann.get_window_extent(renderer), max_radius_pt)
        ann, box, radius = best
        if radius > 6.0:
            ax.annotate(
                "",
                p,
                xytext=ann.get_position(),
                textcoords=ann.anncoords,
                arrowprops={
                    "arrowstyle": "-",
                    "color": "0.4",
                    "lw": 0.6,
                    "shrinkA": 0,
                    "shrinkB": 2,
                },
            )
        placed.append(box)
        out.append(ann)
    return out
