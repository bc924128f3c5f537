"""Head outputs to :class:`~t2nav.perception.types.Detection` s (Panoptic-DeepLab grouping).

Steps, for one frame:

1. Semantic logits and offsets are upsampled (bilinear) to the frame; a pixel is an object
   pixel when its most likely class is not background.
2. Instance centres are the local maxima of the stride-4 heatmap in a 5 x 5 cell window
   (about 20 px) above ``centre_threshold``, the ``max_instances`` strongest; of peaks within
   2 cells of each other (plateaus) only the first by score and raster order is kept.
3. Each object pixel votes for the centre nearest to ``pixel + offset``; the pixels of a
   centre form its mask (masks never overlap).
4. A mask's label is the class with the highest mean probability over its pixels; its score is
   that mean probability times the (clipped) centre peak. Masks below the frame share
   ``min_pixels_fraction`` or with scores below ``score_threshold`` are dropped.

Detections are ordered by the raster index of their first pixel, as the oracle's.

Introduced in notebook 04.
"""

from __future__ import annotations

import math

import numpy as np
import torch
import torch.nn.functional as F

from t2nav.perception.learned.config import ModelConfig
from t2nav.perception.learned.targets import STRIDE, upsample
from t2nav.perception.types import Detection

__all__ = ["decode", "find_centres"]


def find_centres(heat: torch.Tensor, threshold: float, top_k: int) -> tuple:
    """Peaks of a (h4, w4) heatmap: ``(scores (k,), rows (k,), cols (k,))`` in grid cells.

    Introduced in notebook 04.
    """
    pooled = F.max_pool2d(heat[None, None], 5, stride=1, padding=2)[0, 0]
    peaks = (heat == pooled) & (heat > threshold)
    w4 = heat.shape[1]
    flat = torch.nonzero(peaks.reshape(-1)).view(-1)
    scores = heat.reshape(-1)[flat]
    order = torch.argsort(-scores, stable=True)
    cells = flat.tolist()
    kept: list[int] = []
    kept_cells: list[tuple[int, int]] = []
    for i in order.tolist():  # plateaus (equal neighbours) give one centre, not several
        r, c = divmod(cells[i], w4)
        if all(max(abs(r - rr), abs(c - cc)) > 2 for rr, cc in kept_cells):
            kept.append(i)
            kept_cells.append((r, c))
        if len(kept) == top_k:
            break
    keep = torch.tensor(kept, dtype=torch.long)
    scores, flat = scores[keep], flat[keep]
    return scores, flat // w4, flat % w4


def decode(
    out: dict,
    size: tuple[int, int],
    categories,
    cfg: ModelConfig | None = None,
    index: int = 0,
) -> list[Detection]:
    """Detections of frame ``index`` of a batch of network outputs.

    Parameters
    ----------
    out : dict of stride-4 maps (:meth:`~t2nav.perception.learned.model.LiteSegNet.forward`)
    size : (H, W) of the frame in pixels
    categories : sequence of str, the vocabulary (class k >= 1 is ``categories[k - 1]``)
    cfg : ModelConfig (thresholds)
    index : frame of the batch

    Returns
    -------
    list of Detection, masks (H, W) bool, disjoint

    Introduced in notebook 04.
    """
    cfg = cfg if cfg is not None else ModelConfig()
    h, w = int(size[0]), int(size[1])
    heat = out["centre"][index, 0, : math.ceil(h / STRIDE), : math.ceil(w / STRIDE)]
    cscore, rows, cols = find_centres(heat, cfg.centre_threshold, cfg.max_instances)
    if len(cscore) == 0:  # no centre, no detection: skip the full-resolution maps
        return []
    logits = upsample(out["sem"][index : index + 1], (h, w))[0].reshape(len(categories) + 1, -1)
    # "most likely class is not background", without an argmax over classes (slow on CPU)
    fg = torch.nonzero(logits[1:].amax(0) > logits[0]).view(-1)
    if len(fg) == 0:
        return []
    cy = rows.float() * STRIDE + (STRIDE - 1) / 2
    cx = cols.float() * STRIDE + (STRIDE - 1) / 2
    off = upsample(out["offset"][index : index + 1], (h, w))[0].reshape(2, -1)[:, fg]
    py = (fg // w).float() + off[0] * cfg.offset_scale_px
    px = (fg % w).float() + off[1] * cfg.offset_scale_px
    assign = ((py[:, None] - cy[None]) ** 2 + (px[:, None] - cx[None]) ** 2).argmin(1)
    fg_np, assign_np = fg.numpy(), assign.numpy()
    prob = torch.softmax(logits[:, fg], dim=0)[1:].t()  # (n_fg, n_classes) object pixels
    n_k = len(cscore)
    count = torch.bincount(assign, minlength=n_k)
    mean = torch.zeros(n_k, len(categories)).index_add_(0, assign, prob)
    mean /= count.clamp(min=1)[:, None]
    conf, best = mean.max(1)
    min_px = max(int(cfg.min_pixels_fraction * h * w), 4)
    counts, confs, bests, peaks = count.tolist(), conf.tolist(), best.tolist(), cscore.tolist()
    found = []
    for k in range(n_k):
        if counts[k] < min_px:
            continue
        c = bests[k]
        score = confs[k] * min(max(peaks[k], 0.0), 1.0)
        if score < cfg.score_threshold:
            continue
        pix = fg_np[assign_np == k]
        mask = np.zeros(h * w, bool)
        mask[pix] = True
        found.append((int(pix[0]), Detection(mask.reshape(h, w), str(categories[c]), score)))
    found.sort(key=lambda t: t[0])
    return [d for _, d in found]
