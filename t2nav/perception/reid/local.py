"""Local features with geometric verification: OpenCV SIFT / ORB / AKAZE, ratio test, RANSAC.

The goal image and the view are turned to grey, keypoints detected and described by one of
OpenCV's detectors, matched with a 2-nearest-neighbour search (L2 for SIFT, Hamming for the
binary ORB and AKAZE descriptors; AKAZE only where the OpenCV build has it, see
:func:`available_methods`) and kept by Lowe's ratio test (``ratio``). With at least 4
matches a homography is fitted by RANSAC (``ransac_px`` reprojection threshold); the score is
its inlier count, 0 with fewer matches. A homography is exact for a plane seen from two
cameras and a common approximation for a room seen from near view points (UniGoal accepts a
LightGlue match count; Mod-IIN projects keypoint matches).

Introduced in notebook 04.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["LocalMatch", "available_methods", "local_match", "local_score"]

_METHODS = ("sift", "orb", "akaze")


@dataclass(frozen=True)
class LocalMatch:
    """Keypoints in each image, ratio-test matches and RANSAC inliers.

    Introduced in notebook 04.
    """

    keypoints_goal: int
    keypoints_view: int
    matches: int
    inliers: int


def _detector(method: str):
    import cv2

    if method == "sift":
        return cv2.SIFT_create(), cv2.NORM_L2
    if method == "orb":
        return cv2.ORB_create(nfeatures=1000, edgeThreshold=15, patchSize=15), cv2.NORM_HAMMING
    if method == "akaze":
        if not hasattr(cv2, "AKAZE_create"):
            raise ValueError(
                f"local feature method 'akaze': OpenCV {cv2.__version__} has no AKAZE "
                "(OpenCV 5 moved it out of the main modules)"
            )
        return cv2.AKAZE_create(threshold=1e-4), cv2.NORM_HAMMING
    raise ValueError(f"local feature method must be one of {_METHODS}, got {method!r}")


def available_methods() -> tuple[str, ...]:
    """The methods this OpenCV build offers (AKAZE is gone from OpenCV 5's main modules).

    Introduced in notebook 04.
    """
    import cv2

    return tuple(m for m in _METHODS if m != "akaze" or hasattr(cv2, "AKAZE_create"))


def local_match(
    goal_rgb, view_rgb, method: str = "sift", ratio: float = 0.8, ransac_px: float = 5.0
) -> LocalMatch:
    """Keypoints, ratio-test matches and RANSAC-homography inliers of two RGB images.

    Parameters
    ----------
    goal_rgb, view_rgb : (h, w, 3) uint8 images (any sizes)
    method : ``"sift"``, ``"orb"`` or ``"akaze"``
    ratio : float, Lowe's ratio test (best distance < ratio x second best)
    ransac_px : float, RANSAC reprojection threshold in view pixels

    Introduced in notebook 04.
    """
    import cv2

    det, norm = _detector(method)
    grey = [
        cv2.cvtColor(np.ascontiguousarray(im, dtype=np.uint8), cv2.COLOR_RGB2GRAY)
        for im in (goal_rgb, view_rgb)
    ]
    (kg, dg), (kv, dv) = (det.detectAndCompute(g, None) for g in grey)
    if dg is None or dv is None or len(kg) < 2 or len(kv) < 2:
        return LocalMatch(len(kg), len(kv), 0, 0)
    knn = cv2.BFMatcher(norm).knnMatch(dg, dv, k=2)
    good = [p[0] for p in knn if len(p) == 2 and p[0].distance < ratio * p[1].distance]
    if len(good) < 4:
        return LocalMatch(len(kg), len(kv), len(good), 0)
    src = np.float32([kg[m.queryIdx].pt for m in good]).reshape(-1, 1, 2)
    dst = np.float32([kv[m.trainIdx].pt for m in good]).reshape(-1, 1, 2)
    cv2.setRNGSeed(0)
    _, inl = cv2.findHomography(src, dst, cv2.RANSAC, float(ransac_px))
    n_in = 0 if inl is None else int(inl.sum())
    return LocalMatch(len(kg), len(kv), len(good), n_in)


def local_score(goal_rgb, view_rgb, method: str = "sift", ratio: float = 0.8) -> float:
    """RANSAC inlier count of :func:`local_match` (0 without a model). Introduced in notebook 04."""
    return float(local_match(goal_rgb, view_rgb, method, ratio).inliers)
