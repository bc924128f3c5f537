"""The online scene graph: object nodes merged across frames and their spatial relations.

Each step the per-frame detections become nodes with a label, a 3-D position (median of the
mask's back-projected depth points, episode frame) and, for objects that matter to the goal,
a visual feature. A detection merges into the nearest existing node with the same label
within ``merge_radius_m``; detections of one frame are assigned one-to-one (nearest pairs
first), so two chairs in one view never collapse into one node.

Relations (edges), computed on demand between nodes closer than ``relation_radius_m``:

- ``near``: 3-D distance below ``near_m`` (1.5 m);
- ``on``: horizontal distance below 0.35 m and one centre at least 0.2 m above the other;
- ``same_room``: the segment between them crosses no mapped obstacle away from the two
  objects themselves (line of sight on the occupancy map, a training-free room proxy);
- ``left_of`` / ``right_of`` / ``in_front_of`` / ``behind``: viewer-relative, from a given
  viewing pose (the goal graph's relations are viewer-relative too).

Feature cache: a node's feature (and the chromaticity histogram of the same view,
:func:`t2nav.perception.encoders.colour_descriptor`) is (re)computed only when it carries a label
of interest (the goal category) and its mask grew to ``reencode_growth`` (1.5x) the area of
the view that produced the cached feature, at most ``max_encodes`` times per node; views
touching the image border (truncated objects) are not re-encoded (the first view always is).
Verification before STOP bypasses these rules: :meth:`SceneGraph.reencode` encodes the
current frame's view of one node on request.

Introduced in notebook 05.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from t2nav.core.frames import camera_points, to_episode_frame
from t2nav.graphs.relations import line_of_sight, viewer_relation
from t2nav.perception.encoders import colour_descriptor, masked_crop

__all__ = ["ObjectNode", "SceneGraph", "detection_position"]


@dataclass
class ObjectNode:
    """One object in the scene graph (agent-assigned id, never a world id).

    Introduced in notebook 05.
    """

    node_id: int
    label: str
    position: np.ndarray
    n_obs: int = 1
    first_seen: int = 0
    last_seen: int = 0
    feature: np.ndarray | None = None
    colour: np.ndarray | None = None  # chromaticity histogram of the encoded view
    feature_area: int = 0
    n_encodes: int = 0
    best_area: int = 0
    visible_area: int = 0  # area in the current frame, 0 if not seen now
    visible_truncated: bool = False
    visible_centroid_u: float = 0.0  # column of the mask centroid in the current frame
    visible_bbox: tuple[int, int, int, int] | None = None  # (r0, c0, r1, c1) in this frame
    encoded_step: int = -1  # step of the view behind the cached feature
    reid: float | None = None  # re-identification score of its last verification view

    def to_dict(self) -> dict:
        return {
            "id": self.node_id,
            "label": self.label,
            "position": [round(float(v), 3) for v in self.position],
            "n_obs": self.n_obs,
            "first_seen": self.first_seen,
            "last_seen": self.last_seen,
            "has_feature": self.feature is not None,
        }


def detection_position(mask, depth, K, pose, camera_height_m, max_points: int = 400):
    """Median episode-frame (x, y, height) of a mask's depth points, or None if no depth.

    Introduced in notebook 05.
    """
    area = int(mask.sum())
    stride = max(int(math.sqrt(area / max_points)), 1)
    pc = camera_points(depth, K, stride=stride, mask=mask)
    if len(pc) == 0:
        pc = camera_points(depth, K, stride=1, mask=mask)
        if len(pc) == 0:
            return None
    pts = to_episode_frame(pc, pose, camera_height_m)
    return np.median(pts, axis=0)


class SceneGraph:
    """Objects and relations seen so far in one episode.

    Parameters
    ----------
    merge_radius_m : float, same-label detections closer than this are one object
    near_m : float, distance of the ``near`` relation
    relation_radius_m : float, no relation is considered beyond this distance

    Introduced in notebook 05.
    """

    def __init__(
        self,
        merge_radius_m: float = 0.8,
        near_m: float = 1.5,
        relation_radius_m: float = 3.0,
        reencode_growth: float = 1.5,
        max_encodes: int = 6,
        min_encode_area: int = 60,
    ) -> None:
        self.merge_radius_m = float(merge_radius_m)
        self.near_m = float(near_m)
        self.relation_radius_m = float(relation_radius_m)
        self.reencode_growth = float(reencode_growth)
        self.max_encodes = int(max_encodes)
        self.min_encode_area = int(min_encode_area)
        self.nodes: dict[int, ObjectNode] = {}
        self._next = 0
        self.n_encoded = 0
        self.frame_hw: tuple[int, int] = (0, 0)
        self._views: dict[int, np.ndarray] = {}  # node id -> its mask in the current frame
        self._step = -1

    # ------------------------------------------------------------------ update
    def update(
        self,
        detections,
        depth,
        K,
        pose,
        camera_height_m: float,
        step: int,
        rgb=None,
        encoder=None,
        encode_labels=(),
    ) -> list[tuple[int, object]]:
        """Merge one frame's detections; return ``[(node_id, detection), ...]`` for this frame.

        Nodes with a label in ``encode_labels`` get a (cached) feature from ``encoder``.
        """
        for node in self.nodes.values():
            node.visible_area = 0
            node.visible_bbox = None
        self._views = {}
        self._step = int(step)
        obs = []
        for det in detections:
            p = detection_position(det.mask, depth, K, pose, camera_height_m)
            if p is not None:
                obs.append((det, p))
        # one-to-one assignment, nearest (node, detection) pairs first
        pairs = []
        for j, (det, p) in enumerate(obs):
            for nid, node in self.nodes.items():
                if node.label != det.label:
                    continue
                d = float(np.linalg.norm(node.position - p))
                if d <= self.merge_radius_m:
                    pairs.append((d, nid, j))
        pairs.sort()
        assigned: dict[int, int] = {}
        used: set[int] = set()
        for _, nid, j in pairs:
            if j in assigned or nid in used:
                continue
            assigned[j] = nid
            used.add(nid)
        out = []
        to_encode = []
        H, W = np.shape(depth)
        self.frame_hw = (int(H), int(W))
        for j, (det, p) in enumerate(obs):
            area = det.area
            if j in assigned:
                node = self.nodes[assigned[j]]
                w = min(node.n_obs, 20)
                node.position = (node.position * w + p) / (w + 1)
                node.n_obs += 1
                node.last_seen = step
            else:
                node = ObjectNode(self._next, det.label, p.copy(), first_seen=step, last_seen=step)
                self.nodes[self._next] = node
                self._next += 1
            r0, c0, r1, c1 = det.bbox()
            node.visible_area = area
            node.visible_truncated = r0 == 0 or c0 == 0 or r1 == H or c1 == W
            node.visible_bbox = (r0, c0, r1, c1)
            self._views[node.node_id] = det.mask
            node.visible_centroid_u = float(np.nonzero(det.mask)[1].mean())
            node.best_area = max(node.best_area, area)
            out.append((node.node_id, det))
            if encoder is not None and det.label in encode_labels and self._wants(node, area):
                to_encode.append((node, det))
        if to_encode and rgb is not None:
            feats = encoder.encode([masked_crop(rgb, d.mask) for _, d in to_encode])
            for (node, det), f in zip(to_encode, feats):
                self._store(node, f, rgb, det.mask, step)
        return out

    def _store(self, node: ObjectNode, feature, rgb, mask, step: int) -> None:
        node.feature = feature
        node.colour = colour_descriptor(rgb, mask)
        node.feature_area = int(mask.sum())
        node.encoded_step = int(step)
        node.n_encodes += 1
        self.n_encoded += 1

    def reencode(self, node_id: int, rgb, encoder) -> bool:
        """Encode the current frame's view of ``node_id`` (the last :meth:`update`'s frame),
        whatever the caching rules say; False when the node is not in that frame.

        Verification uses it (:mod:`t2nav.navigation.verification`): the score judged before
        STOP is that of the close, framed view. A view already encoded by this frame's update
        is not encoded twice.
        """
        mask = self._views.get(int(node_id))
        if mask is None or encoder is None:
            return False
        node = self.nodes[int(node_id)]
        if node.encoded_step != self._step:
            feat = encoder.encode([masked_crop(rgb, mask)])[0]
            self._store(node, feat, rgb, mask, self._step)
        return True

    def _wants(self, node: ObjectNode, area: int) -> bool:
        if area < self.min_encode_area or node.n_encodes >= self.max_encodes:
            return False
        if node.feature is None:
            return True
        if node.visible_truncated:
            return False
        return area >= self.reencode_growth * node.feature_area

    # ------------------------------------------------------------------ queries
    def of_label(self, label: str) -> list[ObjectNode]:
        return [n for n in self.nodes.values() if n.label == label]

    def labels(self) -> set[str]:
        return {n.label for n in self.nodes.values()}

    def neighbours(self, node_id: int, radius_m: float | None = None) -> list[ObjectNode]:
        """Nodes within ``radius_m`` (default ``relation_radius_m``) of ``node_id``."""
        r = self.relation_radius_m if radius_m is None else radius_m
        a = self.nodes[node_id]
        return [
            n
            for n in self.nodes.values()
            if n.node_id != node_id and np.linalg.norm(n.position[:2] - a.position[:2]) <= r
        ]

    def relations(self, a: ObjectNode, b: ObjectNode, occ=None, view_pose=None) -> set[str]:
        """Relation names between ``a`` and ``b`` (see the module docstring)."""
        rel: set[str] = set()
        d3 = float(np.linalg.norm(a.position - b.position))
        if d3 > self.relation_radius_m:
            return rel
        if d3 <= self.near_m:
            rel.add("near")
        dh = float(np.linalg.norm(a.position[:2] - b.position[:2]))
        if dh < 0.35 and abs(a.position[2] - b.position[2]) > 0.2:
            rel.add("on")
        if occ is not None and line_of_sight(occ, a.position[:2], b.position[:2]):
            rel.add("same_room")
        if view_pose is not None:
            rel.add(viewer_relation(view_pose, a.position, b.position))
        return rel

    def edges(self, occ=None, view_pose=None) -> list[tuple[int, int, list[str]]]:
        """All (a, b, relations) with a < b and at least one relation."""
        ids = sorted(self.nodes)
        out = []
        for i, a in enumerate(ids):
            for b in ids[i + 1 :]:
                rel = self.relations(self.nodes[a], self.nodes[b], occ, view_pose)
                if rel:
                    out.append((a, b, sorted(rel)))
        return out

    def snapshot(self) -> dict:
        """JSON-friendly node table."""
        return {"nodes": [self.nodes[k].to_dict() for k in sorted(self.nodes)]}
