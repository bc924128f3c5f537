"""The goal graph, built from the goal image alone.

The goal image goes through the same detector as every frame (masks + labels, no ids). The
**central** object is the detection maximising ``area * exp(-du^2 / (2 (0.15 W)^2))``, ``du``
the horizontal offset of its mask centroid from the image centre, times 0.05 for masks cut by
an image border: goal cameras look at their instance level (no pitch) within a few degrees of
yaw, so a small object on the floor or on a desk sits near the horizontal centre but not at
the vertical one; goal images show (almost) the whole instance (habitat's ``object_coverage``,
>= 0.95 in the embedded splits), while the furniture it stands on or next to is often cut by
the frame and may be much larger. Every other detection is a **context** node with
image-plane relations to the central object, read as "context is <relation> central":

- ``left_of`` / ``right_of``: horizontal centroid offset larger than the vertical one;
- ``on`` (the context object rests on the central one) or ``under`` (the central object rests
  on it), from mask contact: the lower mask lies just beneath the upper mask's lowest pixels
  along at least 30% of its columns;
- ``near``: the gap between the two bounding boxes is smaller than the central box's size.

Only the goal RGB and masks are used; the goal depth is *not* read (in the benchmark the agent
receives only an image), so goal-graph relations are viewer-relative image relations, and the
scene graph evaluates the same relations from the agent's own viewpoint at matching time.

Introduced in notebook 05.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from t2nav.perception.encoders import colour_descriptor, masked_crop

__all__ = ["GoalGraph", "GoalNode", "build_goal_graph"]


@dataclass
class GoalNode:
    """A goal-graph node: label, image centroid (u, v) in pixels, mask area, relations.

    Introduced in notebook 05.
    """

    label: str
    centroid_uv: tuple[float, float]
    area: int
    bbox: tuple[int, int, int, int]
    relations: list[str] = field(default_factory=list)  # to the central object


@dataclass
class GoalGraph:
    """Central object, its feature and the surrounding objects with their relations.

    Introduced in notebook 05.
    """

    central: GoalNode | None
    feature: np.ndarray | None
    context: list[GoalNode]
    image_shape: tuple[int, int]
    colour: np.ndarray | None = None

    @property
    def label(self) -> str | None:
        return None if self.central is None else self.central.label

    def context_labels(self) -> list[str]:
        return [c.label for c in self.context]

    def edges(self) -> list[tuple[str, str, str]]:
        """(context label, relation, central label) triples."""
        if self.central is None:
            return []
        return [(c.label, r, self.central.label) for c in self.context for r in c.relations]

    def to_dict(self) -> dict:
        return {
            "central": None if self.central is None else self.central.label,
            "central_area": None if self.central is None else self.central.area,
            "context": [{"label": c.label, "relations": c.relations} for c in self.context],
        }


def _node(det) -> GoalNode:
    rows, cols = np.nonzero(det.mask)
    return GoalNode(det.label, (float(cols.mean()), float(rows.mean())), int(len(rows)), det.bbox())


def _contact(upper: np.ndarray, lower: np.ndarray, gap_px: int = 4) -> float:
    """Fraction of ``upper``'s columns whose lowest pixel has ``lower`` just beneath it."""
    cols = np.flatnonzero(upper.any(axis=0))
    if len(cols) == 0:
        return 0.0
    H = upper.shape[0]
    bottom = H - 1 - np.argmax(upper[::-1, cols], axis=0)
    hits = 0
    for c, r in zip(cols, bottom):
        if lower[r + 1 : min(r + 1 + gap_px, H), c].any():
            hits += 1
    return hits / len(cols)


def image_relations(ctx: GoalNode, cen: GoalNode, ctx_mask=None, cen_mask=None) -> list[str]:
    """Image-plane relations of ``ctx`` to ``cen`` (see the module docstring).

    With both masks, ``on`` / ``under`` are decided by contact: at least 30% of the upper
    mask's columns have the lower mask within 4 px below their lowest pixel (a duck on a
    desk whose shelves rise above it is still *on* it); without masks, by the bounding boxes.

    Introduced in notebook 05.
    """
    rel = []
    du = ctx.centroid_uv[0] - cen.centroid_uv[0]
    dv = ctx.centroid_uv[1] - cen.centroid_uv[1]
    if abs(du) >= abs(dv):
        rel.append("left_of" if du < 0 else "right_of")
    r0, c0, r1, c1 = ctx.bbox
    R0, C0, R1, C1 = cen.bbox
    if ctx_mask is not None and cen_mask is not None:
        if _contact(ctx_mask, cen_mask) >= 0.3:
            rel.append("on")
        if _contact(cen_mask, ctx_mask) >= 0.3:
            rel.append("under")
    else:
        overlap_cols = min(c1, C1) - max(c0, C0) > 0
        if overlap_cols and abs(r1 - R0) <= max(3, 0.15 * (R1 - R0)) and dv < 0:
            rel.append("on")
        if overlap_cols and abs(R1 - r0) <= max(3, 0.15 * (r1 - r0)) and dv > 0:
            rel.append("under")
    gap_u = max(c0 - C1, C0 - c1, 0)
    gap_v = max(r0 - R1, R0 - r1, 0)
    if max(gap_u, gap_v) <= max(R1 - R0, C1 - C0):
        rel.append("near")
    return rel


def build_goal_graph(goal, detector, encoder=None, depth=None, instance_ids=None) -> GoalGraph:
    """Goal graph from a :class:`~t2nav.core.contracts.GoalImage`.

    Parameters
    ----------
    goal : GoalImage (rgb, hfov_deg)
    detector : Detector
    encoder : Encoder, optional; the central object's masked crop feature (its chromaticity
        histogram is always computed)
    depth : (H, W) float metres or None, the goal camera's depth (world truth: given to an
        id-reading detector only; the goal graph itself never reads it)
    instance_ids : (H, W) int or None, the goal image's id pass (world truth, for a detector
        that reads ids)

    Returns
    -------
    GoalGraph; ``central`` is None when the detector finds nothing.

    Introduced in notebook 05.
    """
    dets = detector.detect(goal.rgb, depth, instance_ids)
    H, W = np.asarray(goal.rgb).shape[:2]
    if not dets:
        return GoalGraph(None, None, [], (H, W))
    sigma = 0.15 * W
    best, best_s = 0, -1.0
    for i, d in enumerate(dets):
        n = _node(d)
        du = n.centroid_uv[0] - (W - 1) / 2
        s = n.area * float(np.exp(-(du**2) / (2 * sigma**2)))
        r0, c0, r1, c1 = n.bbox
        if c0 == 0 or c1 == W or r0 == 0 or r1 == H:
            s *= 0.05  # cut by the frame: goal images show (almost) their whole instance
        if s > best_s:
            best, best_s = i, s
    central = _node(dets[best])
    feat = None
    colour = colour_descriptor(goal.rgb, dets[best].mask)
    if encoder is not None:
        feat = encoder.encode([masked_crop(goal.rgb, dets[best].mask)])[0]
    ctx = []
    for i, d in enumerate(dets):
        if i == best:
            continue
        n = _node(d)
        n.relations = image_relations(n, central, d.mask, dets[best].mask)
        ctx.append(n)
    return GoalGraph(central, feat, ctx, (H, W), colour)
