"""Top-down map of a house: walls, free space, objects, start, goal, view points, trajectory.

Used by notebooks 05-06 and by figures. The map is drawn in world metres, x to the right
and z downwards (looking down from +y: this keeps habitat's right-handed frame un-mirrored).

Choices
-------
- Free space (eroded by the agent radius) is shaded light grey, so unreachable corners and
  the agent-radius margin round furniture are visible.
- Objects are their footprint rectangles filled with their spec colour; the goal instance has
  a thick red outline and the *other instances of its category* a dashed one, since telling
  them apart is the task.
- Start and goal-image cameras are arrows along their heading; view points are small green
  dots; the trajectory is a blue line from a hollow start marker to a filled end marker.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon

from t2nav.core.frames import heading_vector, quaternion_to_yaw
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.scene import object_to_world

__all__ = ["plot_topdown"]


def _footprint_corners(obj: dict) -> np.ndarray:
    """(4, 2) world (x, z) corners of an object's footprint rectangle."""
    x0, x1, z0, z1 = obj["footprint"]
    local = np.array([[x0, z0], [x1, z0], [x1, z1], [x0, z1]], dtype=float)
    return np.stack(object_to_world(obj, local[:, 0], local[:, 1]), axis=1)


def _arrow(ax, xz, yaw, color, length=0.5, **kw):
    h = heading_vector(yaw)
    ax.annotate(
        "",
        xy=(xz[0] + length * h[0], xz[1] + length * h[2]),
        xytext=(xz[0], xz[1]),
        arrowprops=dict(arrowstyle="-|>", color=color, lw=2, **kw),
        zorder=6,
    )


def plot_topdown(
    spec,
    episode=None,
    goal=None,
    trajectory=None,
    ax=None,
    show_free: bool = True,
    labels: bool = True,
    agent_radius_m: float = WorldConfig.agent_radius_m,
):
    """Draw a house from above.

    Parameters
    ----------
    spec : :class:`t2nav.worlds.scene.SceneSpec`.
    episode : optional :class:`t2nav.worlds.episodes.Episode`: start pose (arrow).
    goal : optional :class:`t2nav.worlds.episodes.InstanceImageGoal`: goal instance outline,
        its view points and goal-image cameras.
    trajectory : optional (T, 3) or (T, 2) agent positions in metres.
    ax : matplotlib axes; a new figure if None.
    show_free, labels : shade free space; write category/id labels.

    Returns
    -------
    matplotlib.axes.Axes

    Introduced in notebook 05.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    x0, x1, z0, z1 = spec.bounds()
    if show_free:
        free, origin, cell = spec.free_space(
            cell_m=WorldConfig.geodesic_cell_m, agent_radius_m=agent_radius_m
        )
        h, w = free.shape
        extent = (origin[0], origin[0] + w * cell, origin[1] + h * cell, origin[1])
        ax.imshow(
            np.where(free, 0.93, 1.0),
            cmap="gray",
            vmin=0,
            vmax=1,
            extent=extent,
            zorder=0,
            interpolation="nearest",
        )
    for seg in spec.wall_segments():
        ax.plot(seg[:, 0], seg[:, 1], color="k", lw=2.0, solid_capstyle="butt", zorder=2)
    if labels:
        for r in spec.rooms:
            ax.text(
                0.5 * (r["min_x"] + r["max_x"]),
                r["min_z"] + 0.25,
                r.get("name", str(r["id"])),
                ha="center",
                va="top",
                fontsize=8,
                color="0.45",
                zorder=1,
            )
    goal_id = getattr(goal, "object_id", None)
    goal_cat = getattr(goal, "object_category", None)
    for o in spec.objects:
        rgb = o.get("rgb") or (0.6, 0.6, 0.6)
        is_goal = goal_id is not None and o["id"] == goal_id
        same = goal_cat is not None and o["category"] == goal_cat and not is_goal
        ax.add_patch(
            Polygon(
                _footprint_corners(o),
                closed=True,
                facecolor=tuple(rgb),
                edgecolor="red" if is_goal else ("darkred" if same else "0.3"),
                lw=2.5 if is_goal else (1.5 if same else 0.6),
                ls="--" if same else "-",
                alpha=0.9,
                label="goal object" if is_goal else None,
                zorder=3 + (o.get("support") is not None),
            )
        )
        if labels:
            ax.text(
                o["position"][0],
                o["position"][2],
                f"{o['category']}\n{o['id']}",
                ha="center",
                va="center",
                fontsize=8,
                zorder=5,
            )
    if goal is not None:
        vp = np.array([v.agent_state.position for v in goal.view_points], dtype=float)
        if len(vp):
            ax.scatter(vp[:, 0], vp[:, 2], s=6, c="green", zorder=6, label="view points")
        for ig in goal.image_goals:
            _arrow(ax, (ig.position[0], ig.position[2]), quaternion_to_yaw(ig.rotation), "m")
    if trajectory is not None:
        t = np.asarray(trajectory, dtype=float)
        if t.ndim != 2 or t.shape[1] not in (2, 3):
            raise ValueError(f"trajectory must be (T, 2) or (T, 3), got shape {t.shape}")
        tz = t[:, 2] if t.shape[1] == 3 else t[:, 1]
        ax.plot(t[:, 0], tz, color="tab:blue", lw=1.2, zorder=7, label="trajectory")
        ax.scatter(t[-1:, 0], tz[-1:], s=25, color="tab:blue", zorder=8)
    if episode is not None:
        sx, sz = episode.start_position[0], episode.start_position[2]
        ax.scatter(
            [sx],
            [sz],
            s=60,
            marker="s",
            facecolors="none",
            edgecolors="tab:green",
            lw=2,
            zorder=8,
            label="start",
        )
        _arrow(ax, (sx, sz), episode.start_yaw, "tab:green")
        ax.set_title(
            f"{episode.scene_id} ep {episode.episode_id}: {episode.object_category} "
            f"(d0 = {episode.geodesic_distance:.1f} m)",
            fontsize=8,
        )
    pad = 0.3
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(z1 + pad, z0 - pad)  # z downwards
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    return ax
