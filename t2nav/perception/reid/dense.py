"""Dense matching of EfficientNet-Lite0 feature maps with a geometric consistency check.

The goal image's and the view's grids (:func:`dense_maps`: block 4 of Lite0 at 3 x scale,
:class:`~t2nav.perception.reid.config.ReidConfig`, chosen on train) are matched cell to
cell by **mutual nearest neighbours** in cosine similarity (cell a's best match in the view
is b and b's best match in the goal is a), kept when the cosine is at least ``min_cos``.
The matched cell centres must then agree on one motion: a RANSAC similarity transform
(rotation, uniform scale, translation; OpenCV's ``estimateAffinePartial2D``) with a
threshold of ``ransac_cells`` view cells. The score is the inlier count: matches that a
single camera change explains, not look-alike textures scattered over the frame.

Introduced in notebook 04.
"""

from __future__ import annotations

import threading

import numpy as np

from t2nav.perception.reid.config import ReidConfig
from t2nav.perception.reid.maps import Lite0Maps, lite0_maps

__all__ = ["dense_inliers", "dense_maps", "dense_score", "mutual_matches"]

#: The similarity matrix's buffer, one per thread (2,700 x 2,700 float32 cells: 29 MB).
_BUFFER = threading.local()


def mutual_matches(
    a: np.ndarray, b: np.ndarray, min_cos: float = ReidConfig.dense_min_cos
) -> np.ndarray:
    """(k, 2) index pairs (row of ``a``, row of ``b``) that are mutual nearest neighbours.

    ``a`` (n, C), ``b`` (m, C): L2-normalised rows. Ties go to the lower index (numpy's
    ``argmax``). The similarity matrix is written into a buffer kept between calls, and the
    best row of ``a`` is looked up only for the columns that some row picked (the ``argmax``
    over the other axis of the whole matrix reads it column by column, the slow way): the
    same pairs as the whole-matrix ``argmax`` in both directions.

    Introduced in notebook 04.
    """
    if len(a) == 0 or len(b) == 0:
        return np.zeros((0, 2), dtype=int)
    sim = _similarity(a, b)
    ab = sim.argmax(1)
    cols, inv = np.unique(ab, return_inverse=True)
    back = sim.T[cols].argmax(1)  # for each picked column, its best row (first of ties)
    i = np.flatnonzero(back[inv.reshape(-1)] == np.arange(len(a)))
    keep = sim[i, ab[i]] >= min_cos
    return np.stack([i[keep], ab[i][keep]], axis=1)


def _similarity(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b.T`` (n, m), computed into this thread's buffer (valid until its next call)."""
    a, b = np.asarray(a), np.asarray(b)
    dtype = np.result_type(a, b)
    shape = (len(a), len(b))
    buf = getattr(_BUFFER, "sim", None)
    if buf is None or buf.shape != shape or buf.dtype != dtype:
        buf = _BUFFER.sim = np.empty(shape, dtype=dtype)
    return np.matmul(a, b.T, out=buf)


def dense_inliers(
    goal: Lite0Maps,
    view: Lite0Maps,
    min_cos: float = ReidConfig.dense_min_cos,
    ransac_cells: float = ReidConfig.dense_ransac_cells,
) -> tuple[int, int]:
    """(mutual matches, RANSAC similarity inliers) between two images' Lite0 grids.

    Introduced in notebook 04.
    """
    import cv2

    pairs = mutual_matches(goal.cells, view.cells, min_cos)
    if len(pairs) < 3:
        return len(pairs), 0
    src = goal.centres[pairs[:, 0]].reshape(-1, 1, 2)
    dst = view.centres[pairs[:, 1]].reshape(-1, 1, 2)
    cell_px = float(view.centres[1, 0] - view.centres[0, 0]) if len(view.centres) > 1 else 16.0
    cv2.setRNGSeed(0)
    _, inl = cv2.estimateAffinePartial2D(
        src, dst, method=cv2.RANSAC, ransacReprojThreshold=ransac_cells * cell_px
    )
    return len(pairs), 0 if inl is None else int(inl.sum())


def dense_maps(rgb, config: ReidConfig | None = None) -> Lite0Maps:
    """The Lite0 grid the dense matcher reads (``config``'s scale and block, no head).

    Introduced in notebook 04.
    """
    cfg = config if config is not None else ReidConfig()
    return lite0_maps(rgb, cfg.dense_scale, cfg.dense_block, cfg.threads, head=False)


def dense_score(goal_rgb, view_rgb, config: ReidConfig | None = None) -> float:
    """RANSAC inlier count of the mutual Lite0 matches of two RGB images.

    Introduced in notebook 04.
    """
    cfg = config if config is not None else ReidConfig()
    g, v = dense_maps(goal_rgb, cfg), dense_maps(view_rgb, cfg)
    return float(dense_inliers(g, v, cfg.dense_min_cos, cfg.dense_ransac_cells)[1])
