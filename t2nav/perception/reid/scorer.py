"""The agent's re-identification scorer: the goal image's side computed once per episode (at
its first verification: an episode that never verifies never pays for it), the view's side at
each verification.

``name`` picks the candidate (:data:`REID_SCORES`): ``"off"`` (no score), ``"place"`` (the
whole-image Lite0 cosine, :mod:`~t2nav.perception.reid.place`), ``"dense"`` (Lite0 mutual
nearest-neighbour inliers, :mod:`~t2nav.perception.reid.dense`) or ``"sift"`` / ``"orb"``
(keypoint inliers, :mod:`~t2nav.perception.reid.local`). It reads RGB only: the goal image
and the agent's frame, never depth or world ids. The Lite0 scores need torch and the keypoint
scores OpenCV (the vision extra); without them the agent refuses the configuration (a
torch-free agent sets ``matching.reid=off``, as it sets the ``"histogram"`` encoder).

Introduced in notebook 04.
"""

from __future__ import annotations

import importlib.util

import numpy as np

from t2nav.perception.reid.config import ReidConfig
from t2nav.perception.reid.dense import dense_inliers, dense_maps
from t2nav.perception.reid.local import local_score
from t2nav.perception.reid.place import place_cosine, place_maps

__all__ = ["REID_SCORES", "ReidScorer"]

#: The re-identification scores the agent can run (``MatchingConfig.reid``).
REID_SCORES = ("off", "place", "dense", "sift", "orb")


class ReidScorer:
    """``set_goal(goal_rgb)`` once, then ``score(view_rgb) -> float`` (None when ``"off"``).

    Parameters
    ----------
    name : one of :data:`REID_SCORES`
    config : ReidConfig, the Lite0 candidates' settings

    Introduced in notebook 04.
    """

    def __init__(self, name: str = "off", config: ReidConfig | None = None) -> None:
        if name not in REID_SCORES:
            raise ValueError(f"re-identification score must be one of {REID_SCORES}, got {name!r}")
        if name in ("place", "dense") and importlib.util.find_spec("torch") is None:
            raise ValueError(
                f"MatchingConfig.reid = {name!r} runs EfficientNet-Lite0 and needs torch (the "
                "vision extra); set matching.reid=off to run the agent without it"
            )
        if name in ("sift", "orb") and importlib.util.find_spec("cv2") is None:
            raise ValueError(
                f"MatchingConfig.reid = {name!r} needs OpenCV (opencv-python-headless, the "
                "vision extra); set matching.reid=off to run the agent without it"
            )
        self.name = name
        self.config = config if config is not None else ReidConfig()
        self._goal = None
        self._goal_rgb = None

    def set_goal(self, goal_rgb) -> None:
        """Take the goal image; its side (the Lite0 maps; the image itself for keypoints) is
        computed at the first :meth:`score`."""
        self._goal = None
        self._goal_rgb = None if self.name == "off" else np.array(goal_rgb)

    def _goal_side(self):
        if self._goal is None and self._goal_rgb is not None:
            if self.name == "place":
                self._goal = place_maps(self._goal_rgb, self.config)
            elif self.name == "dense":
                self._goal = dense_maps(self._goal_rgb, self.config)
            else:
                self._goal = self._goal_rgb
        return self._goal

    def score(self, view_rgb) -> float | None:
        """The score of the view (H, W, 3) uint8 against the goal; None when ``"off"``."""
        if self.name == "off":
            return None
        goal = self._goal_side()
        if goal is None:
            raise ValueError("ReidScorer.score: no goal image (call set_goal first)")
        if self.name in ("sift", "orb"):
            return local_score(goal, view_rgb, self.name)
        if self.name == "place":
            return place_cosine(goal, place_maps(view_rgb, self.config))
        cfg = self.config
        view = dense_maps(view_rgb, cfg)
        return float(dense_inliers(goal, view, cfg.dense_min_cos, cfg.dense_ransac_cells)[1])
