"""Detection metrics on masks: matching, AP50, precision / recall and the confusion matrix.

Definitions (COCO's, at one IoU threshold of 0.5)
-------------------------------------------------
- Per frame and category, predictions are taken by decreasing score and each is matched to
  the unmatched ground-truth mask of its category with the highest mask IoU >= 0.5.
- Ground-truth masks below ``min_pixels`` (the oracle's 0.15% of the frame) are *ignored*:
  they are not counted as misses, and a prediction matched to one is not counted at all.
- AP50: area under the precision-recall curve over all frames (101-point interpolation of the
  precision envelope, as COCO). Precision and recall are also given at the detector's
  operating score threshold.
- Bins (object size as a share of the frame, distance as the median depth of the mask): the
  ground truth outside a bin is ignored; a true positive counts in its ground truth's bin and
  a false positive in the bin of its own mask. (COCO re-matches per bin; with disjoint masks
  the difference is negligible.)
- Confusion matrix: class-agnostic matching (IoU >= 0.5, by score) of the detections above the
  operating threshold; rows are ground-truth categories plus ``"background"`` (detections
  matching nothing), columns predicted categories plus ``"missed"``.

Introduced in notebook 04.
"""

from __future__ import annotations

import numpy as np

__all__ = ["average_precision", "confusion_matrix", "mask_iou", "match_frame"]


def mask_iou(pred: np.ndarray, gt: np.ndarray) -> np.ndarray:
    """(P, G) IoU of boolean masks ``pred`` (P, H, W) and ``gt`` (G, H, W).

    Introduced in notebook 04.
    """
    n = int(np.prod(pred.shape[1:]))
    p = pred.reshape(len(pred), n).astype(np.float32)
    g = gt.reshape(len(gt), n).astype(np.float32)
    inter = p @ g.T
    union = p.sum(1)[:, None] + g.sum(1)[None, :] - inter
    return np.where(union > 0, inter / np.maximum(union, 1), 0.0)


def match_frame(
    pred_labels, pred_scores, iou: np.ndarray, gt_labels, gt_ignore, thr: float = 0.5
) -> tuple[np.ndarray, np.ndarray]:
    """Same-category greedy matching of one frame.

    Parameters
    ----------
    pred_labels : (P,) str; pred_scores : (P,) float; iou : (P, G) float
    gt_labels : (G,) str; gt_ignore : (G,) bool
    thr : float, IoU threshold

    Returns
    -------
    pred_match : (P,) int, matched ground-truth index or -1
    gt_match : (G,) int, matched prediction index or -1

    Introduced in notebook 04.
    """
    n_p, n_g = iou.shape
    pred_match, gt_match = np.full(n_p, -1), np.full(n_g, -1)
    gt_labels, gt_ignore = np.asarray(gt_labels, dtype=object), np.asarray(gt_ignore, bool)
    for i in np.argsort(-np.asarray(pred_scores, dtype=float), kind="stable"):
        best, best_iou = -1, thr - 1e-12
        for prefer_real in (True, False):  # a real ground truth before an ignored one
            for j in range(n_g):
                if gt_match[j] >= 0 or gt_labels[j] != pred_labels[i]:
                    continue
                if gt_ignore[j] == prefer_real or iou[i, j] < best_iou:
                    continue
                best, best_iou = j, iou[i, j]
            if best >= 0:
                break
        if best >= 0:
            pred_match[i], gt_match[best] = best, i
    return pred_match, gt_match


def average_precision(scores, tp, n_gt: int) -> dict:
    """AP (101-point) and the precision-recall curve of a pooled set of predictions.

    Parameters
    ----------
    scores : (P,) float; tp : (P,) bool, true positives (ignored ones already removed)
    n_gt : int, ground-truth instances (not ignored)

    Returns
    -------
    dict ``ap`` (nan without ground truth), ``recall`` (P,), ``precision`` (P,), ``scores``
    (P,) sorted decreasingly

    Introduced in notebook 04.
    """
    scores, tp = np.asarray(scores, dtype=float), np.asarray(tp, bool)
    order = np.argsort(-scores, kind="stable")
    scores, tp = scores[order], tp[order]
    ctp, cfp = np.cumsum(tp), np.cumsum(~tp)
    recall = ctp / n_gt if n_gt > 0 else np.zeros(len(tp))
    precision = ctp / np.maximum(ctp + cfp, 1)
    if n_gt == 0:
        return {"ap": float("nan"), "recall": recall, "precision": precision, "scores": scores}
    env = np.maximum.accumulate(precision[::-1])[::-1] if len(precision) else precision
    ap = 0.0
    for r in np.linspace(0, 1, 101):
        k = np.searchsorted(recall, r, side="left")
        ap += env[k] if k < len(env) else 0.0
    return {"ap": ap / 101, "recall": recall, "precision": precision, "scores": scores}


def confusion_matrix(pairs, categories) -> tuple[np.ndarray, list[str], list[str]]:
    """Counts of (ground-truth row, predicted column) ``pairs``.

    Parameters
    ----------
    pairs : iterable of (gt label or "background", predicted label or "missed")
    categories : the vocabulary

    Returns
    -------
    counts (len(categories) + 1, len(categories) + 1) int, row names, column names

    Introduced in notebook 04.
    """
    rows, cols = list(categories) + ["background"], list(categories) + ["missed"]
    m = np.zeros((len(rows), len(cols)), dtype=np.int64)
    for g, p in pairs:
        m[rows.index(g), cols.index(p)] += 1
    return m, rows, cols
