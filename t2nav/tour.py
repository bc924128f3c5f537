"""The kit's map: the paper's pipeline as one figure and the course as a table.

Introduced in notebook 00.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

#: (package, the box of the paper's Figure 2 it implements), from the bottom layer up.
PACKAGES: tuple[tuple[str, str], ...] = (
    ("core", "contracts between the boxes: observations, actions, frames, the episode record"),
    ("memory", "TeRM: temporal scene-graph memory (orange box)"),
    ("topology", "TSLC: Rips persistence, W2 + landscape loop detection (orange box)"),
    ("worlds", "the environment: RGB-D frame + GPS/compass, goal image, metrics' ground truth"),
    ("perception", "detector + encoder: masks, labels, features"),
    ("mapping", "top-down map: obstacle / free / unknown, frontiers"),
    ("graphs", "scene graph, goal graph, staged matching"),
    ("navigation", "frontiers + blacklist, planner: sub-goal to action"),
    ("agent", "the agent that composes the boxes, its config, the episode loop"),
    ("evaluation", "SR / SPL, resumable runs, Table I and II, figures"),
)

#: (notebook, what it builds, the package module it teaches)
CURRICULUM: tuple[tuple[str, str, str], ...] = (
    ("00_tour", "the kit's map, the pipeline, the environment report", "t2nav.tour, t2nav.doctor"),
    ("01_temporal_memory", "TeRM: snapshots, similarity, temporal edges, velocity", "t2nav.memory"),
    ("02_rips_persistence", "Vietoris-Rips filtrations, boundary reduction, PD1", "t2nav.topology"),
    ("03_signature_matching", "W2, landscapes, Algorithm 1 loop detection", "t2nav.topology"),
    (
        "04_perception",
        "a learned detector: training in miniature, failure modes, oracle vs learned",
        "t2nav.perception",
    ),
    ("05_agent", "the full instance-image-navigation agent in a house", "t2nav.agent"),
    ("06_tables", "Table I and II from result lines, intervals, provenance", "t2nav.evaluation"),
    (
        "07_failures_headroom",
        "why episodes fail, component-oracle headroom, house-clustered intervals",
        "t2nav.evaluation",
    ),
    ("08_readings", "what Table II measures: the readings, TSLC detections", "t2nav.evaluation"),
)


@dataclass(frozen=True)
class _Box:
    key: str
    text: str
    x: float
    y: float
    color: str


_BOXES = (
    _Box("obs", "RGB-D frame\n+ GPS/compass", 0.0, 2.0, "#dddddd"),
    _Box("goal", "goal image", 0.0, 0.0, "#dddddd"),
    _Box("percep", "detector + encoder\nmasks, labels,\nfeatures", 2.6, 2.0, "#cfe2f3"),
    _Box("map", "top-down map\nobstacle / free /\nunknown", 2.6, 4.0, "#cfe2f3"),
    _Box("sg", "scene graph $G_t$\nnodes + relations", 5.2, 2.0, "#cfe2f3"),
    _Box("gg", "goal graph $G_g$", 2.6, 0.0, "#cfe2f3"),
    _Box("term", "TeRM\nK snapshots,\ntemporal edges", 7.8, 2.0, "#f9cb9c"),
    _Box("traj", "trajectory $\\tau_t$\n(x, y, $\\theta$)", 5.2, 4.0, "#cfe2f3"),
    _Box("tslc", "TSLC\nRips PD1, W2 +\nlandscape, loops", 7.8, 4.0, "#f9cb9c"),
    _Box("match", "staged matching\nnone / partial / full", 7.8, 0.0, "#d9ead3"),
    _Box("plan", "frontiers +\nblacklist, planner\non the map", 10.4, 2.0, "#d9ead3"),
    _Box("act", "action\nforward / turn\n/ stop", 13.0, 2.0, "#dddddd"),
)

_ARROWS = (
    ("obs", "percep"),
    ("obs", "map"),
    ("percep", "sg"),
    ("goal", "gg"),
    ("sg", "term"),
    ("map", "traj"),
    ("traj", "tslc"),
    ("gg", "match"),
    ("term", "match"),
    ("tslc", "plan"),
    ("match", "plan"),
    ("term", "plan"),
    ("plan", "act"),
)

_W, _H = 2.3, 1.1


def _anchor(box: _Box, other: _Box) -> tuple[float, float]:
    """Midpoint of the side of ``box`` that faces ``other``."""
    cx, cy = box.x + _W / 2, box.y + _H / 2
    ox, oy = other.x + _W / 2, other.y + _H / 2
    if abs(ox - cx) >= abs(oy - cy) * 1.5:
        return (box.x + _W if ox > cx else box.x, cy)
    return (cx, box.y + _H if oy > cy else box.y)


def plot_pipeline(ax=None):
    """Draw the T²-Nav pipeline (paper Figure 2 as the kit builds it).

    Orange boxes are the paper's two modules, green the decision parts, blue the
    perception and memory structures the agent maintains.

    Parameters
    ----------
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes

    Introduced in notebook 00.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    if ax is None:
        fig, ax = plt.subplots(figsize=(11, 4.2))
        fig.subplots_adjust(left=0.01, right=0.99, bottom=0.01, top=0.92)
    boxes = {b.key: b for b in _BOXES}
    for b in _BOXES:
        ax.add_patch(
            FancyBboxPatch(
                (b.x, b.y), _W, _H, boxstyle="round,pad=0.05", fc=b.color, ec="#444444", lw=1.0
            )
        )
        ax.text(b.x + _W / 2, b.y + _H / 2, b.text, ha="center", va="center", fontsize=10)
    for a, b in _ARROWS:
        start, end = _anchor(boxes[a], boxes[b]), _anchor(boxes[b], boxes[a])
        ax.add_patch(
            FancyArrowPatch(
                start, end, arrowstyle="-|>", mutation_scale=10, color="#555555", lw=0.9
            )
        )
    ax.set_xlim(-0.2, 15.5)
    ax.set_ylim(-0.3, 5.4)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("T²-Nav: one step of the agent (orange: the paper's TeRM and TSLC)")
    return ax


def curriculum() -> list[dict[str, str]]:
    """The course as rows ``{notebook, builds, module}``."""
    return [{"notebook": n, "builds": b, "module": m} for n, b, m in CURRICULUM]


def package_map(root: str | Path | None = None) -> list[dict[str, object]]:
    """The kit's packages as rows ``{package, box, modules, lines, largest}``.

    Counts are read from the source files, so the table is always current: ``modules`` is the
    number of ``.py`` files, ``lines`` their total, ``largest`` the longest module's name and
    length. Introduced in notebook 00.
    """
    base = Path(root) if root is not None else Path(__file__).resolve().parent
    rows = []
    for name, box in PACKAGES:
        files = sorted((base / name).rglob("*.py"))
        sizes = {str(f.relative_to(base / name)): len(f.read_text().splitlines()) for f in files}
        big = max(sizes, key=lambda k: (sizes[k], k)) if sizes else ""
        rows.append(
            {
                "package": f"t2nav.{name}",
                "box": box,
                "modules": len(sizes),
                "lines": sum(sizes.values()),
                "largest": f"{big} ({sizes.get(big, 0)})",
            }
        )
    return rows
