"""Re-identification scores of a goal image against a whole view (issue 19, section 2).

Each candidate is a ``score(goal_rgb, view_rgb) -> float`` in its own module, higher when
the view shows the goal image's place and instance:

- :mod:`~t2nav.perception.reid.local`: OpenCV keypoints (SIFT, ORB, AKAZE), ratio test and
  a RANSAC homography; the score is the inlier count;
- :mod:`~t2nav.perception.reid.dense`: mutual nearest neighbours between EfficientNet-Lite0
  feature maps and a RANSAC affine on the matched cell centres; the inlier count;
- :mod:`~t2nav.perception.reid.place`: the cosine of the whole images' pooled Lite0
  embeddings (what room the goal image shows against what the agent sees).

Submodules are imported on use (OpenCV and torch are optional).
"""
