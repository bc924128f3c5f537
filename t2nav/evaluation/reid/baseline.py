"""The baseline to beat: the agent's own crop-embedding + graph-context score of a close view.

The goal graph is built from the goal image by the agent's detector (learned perception: RGB
only) and encoder (:func:`t2nav.graphs.goal_graph.build_goal_graph`). The scene graph is what
the agent would know standing at the pair's view point: a look-around of ``spin_views``
frames (30 deg apart) and then the framed view, detected, merged and encoded as the agent
does (:meth:`~t2nav.graphs.scene_graph.SceneGraph.update`); the framed view of the candidate
is re-encoded as the verifier does. The candidate is the goal-label node whose mask in the
framed view overlaps the instance's pixels most; its score is
:func:`t2nav.graphs.scores.candidate_scores`' (appearance and context blended,
``MatchingConfig``). Without such a node (the detector missed the instance or gave it another
label) the agent could not verify it: score 0, ``found`` False.

Introduced in notebook 04.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from t2nav.core.contracts import GoalImage
from t2nav.core.frames import intrinsics_for
from t2nav.graphs.config import MatchingConfig
from t2nav.graphs.goal_graph import build_goal_graph
from t2nav.graphs.scene_graph import SceneGraph
from t2nav.graphs.scores import candidate_scores

__all__ = ["BaselineScore", "baseline_score", "goal_graph_of"]


@dataclass(frozen=True)
class BaselineScore:
    """The candidate's decision score and its parts (0 / 0 / 0 when not found).

    Introduced in notebook 04.
    """

    score: float
    feat: float
    ctx: float
    found: bool


def goal_graph_of(goal_rgb, goal_depth, hfov_deg: float, detector, encoder):
    """The goal graph of a goal image under ``detector`` (no world ids are passed).

    Introduced in notebook 04.
    """
    goal = GoalImage(rgb=goal_rgb, hfov_deg=float(hfov_deg))
    return build_goal_graph(goal, detector, encoder, depth=goal_depth)


def baseline_score(
    goal_graph,
    frames,
    mask,
    detector,
    encoder,
    world_cfg,
    matching: MatchingConfig | None = None,
) -> BaselineScore:
    """The crop-embedding + context score of the instance under ``mask`` in the last frame.

    Parameters
    ----------
    goal_graph : GoalGraph
    frames : list of (rgb (H, W, 3) uint8, depth (H, W) m, yaw rad) from one view point,
        the framed view last
    mask : (H, W) bool, the instance's pixels in the last frame
    detector, encoder : the agent's
    world_cfg : WorldConfig (camera height, field of view)
    matching : MatchingConfig

    Introduced in notebook 04.
    """
    cfg = matching if matching is not None else MatchingConfig()
    label = goal_graph.label
    if label is None:
        return BaselineScore(0.0, 0.0, 0.0, False)
    sg = SceneGraph()
    yaw0 = frames[-1][2]
    seen, pose = [], None
    for step, (rgb, depth, yaw) in enumerate(frames):
        H, W = np.shape(depth)
        K = intrinsics_for(H, W, world_cfg.hfov_deg)
        pose = np.array([0.0, 0.0, math.remainder(yaw - yaw0, 2 * math.pi)])
        dets = detector.detect(rgb, depth, None)
        seen = sg.update(
            dets,
            depth,
            K,
            pose,
            world_cfg.camera_height_m,
            step,
            rgb=rgb,
            encoder=encoder,
            encode_labels=(label,),
        )
    best, overlap = None, 0
    for nid, det in seen:
        inter = int(np.logical_and(det.mask, mask).sum())
        if sg.nodes[nid].label == label and inter > overlap:
            best, overlap = nid, inter
    if best is None:
        return BaselineScore(0.0, 0.0, 0.0, False)
    sg.reencode(best, frames[-1][0], encoder)
    score, feat, ctx, _ = candidate_scores(goal_graph, sg, None, pose, (), cfg)[best]
    return BaselineScore(float(score), float(feat), float(ctx), True)
