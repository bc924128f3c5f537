"""Spatial relations between scene objects and the agent: the vocabulary both graphs share.

- :func:`viewer_relation`: ``left_of`` / ``right_of`` / ``in_front_of`` / ``behind`` of two
  points seen from a viewing pose (the goal graph's relations are viewer-relative too);
- :func:`line_of_sight`: the segment between two points crosses no mapped obstacle (the
  ``same_room`` proxy on the occupancy map);
- :func:`relation_holds`: whether a goal-graph relation holds between two scene nodes;
- :func:`bearing`: the angle of a point relative to the agent's heading.

Positions are episode-frame (x, y, height) metres (:mod:`t2nav.core.frames`).

Introduced in notebook 05.
"""

from __future__ import annotations

import math

import numpy as np

from t2nav.core.frames import wrap_angle

__all__ = ["bearing", "line_of_sight", "relation_holds", "viewer_relation"]


def viewer_relation(view_pose, p_a, p_b) -> str:
    """Where ``p_b`` lies relative to ``p_a`` seen from ``view_pose`` (x, y, theta).

    Returns one of ``left_of``, ``right_of``, ``in_front_of`` (closer to the viewer),
    ``behind``: the dominant axis of (b - a) in the viewer's frame, read as "b is ... a".

    Introduced in notebook 05.
    """
    th = float(view_pose[2])
    d = np.asarray(p_b[:2], float) - np.asarray(p_a[:2], float)
    fwd = d[0] * math.cos(th) + d[1] * math.sin(th)
    left = -d[0] * math.sin(th) + d[1] * math.cos(th)
    if abs(left) >= abs(fwd):
        return "left_of" if left > 0 else "right_of"
    return "behind" if fwd > 0 else "in_front_of"


def line_of_sight(occ, xy_a, xy_b, skip_m: float = 0.4) -> bool:
    """No obstacle cell on the segment a-b farther than ``skip_m`` from either end.

    The cells are the map's :meth:`~t2nav.mapping.occupancy.OccupancyMap.segment_cells`.

    Introduced in notebook 05.
    """
    rr, cc = occ.segment_cells(xy_a, xy_b, skip_m)
    return not bool(occ.obstacle[rr, cc].any())


def relation_holds(
    rel: str, node, n, view_pose, near_m: float = 1.5, support_m: float = 0.6, rise_m: float = 0.15
):
    """Whether goal relation ``rel`` ("``n`` is <rel> ``node``") holds between two scene nodes.

    ``rel`` is ``near`` (3-D distance <= ``near_m``), ``on`` / ``under`` (one centre at least
    ``rise_m`` above the other, horizontally within ``support_m``), ``support_seen`` (within
    ``support_m`` horizontally: a support relation can be judged) or ``left_of`` /
    ``right_of`` (seen from ``view_pose``). Returns None when it cannot be decided (unknown
    relation, or a viewer relation without a pose). Distances in metres.

    Introduced in notebook 05.
    """
    dz = float(n.position[2] - node.position[2])
    dh = float(np.linalg.norm(n.position[:2] - node.position[:2]))
    if rel == "near":
        return bool(np.linalg.norm(n.position - node.position) <= near_m)
    if rel == "on":  # the context object stands on the central one
        return bool(dz > rise_m and dh < support_m)
    if rel == "under":  # the central object stands on the context one
        return bool(-dz > rise_m and dh < support_m)
    if rel == "support_seen":  # close enough horizontally to judge a support relation
        return bool(dh < support_m)
    if rel in ("left_of", "right_of"):
        if view_pose is None:
            return None
        return viewer_relation(view_pose, node.position, n.position) == rel
    return None


def bearing(pose, xy) -> float:
    """Angle (rad) of ``xy`` relative to the agent's heading, in [-pi, pi).

    Introduced in notebook 05.
    """
    d = np.asarray(xy[:2], float) - np.asarray(pose[:2], float)
    return float(wrap_angle(math.atan2(d[1], d[0]) - float(pose[2])))
