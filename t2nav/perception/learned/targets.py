"""Training targets and losses of the instance head (Panoptic-DeepLab style).

Targets, from a batch's per-pixel class and instance indices
--------------------------------------------------------------
- Semantic: the class index per pixel; pixels of objects smaller than 1% of the frame get
  cross-entropy weight ``small_object_weight`` (as Panoptic-DeepLab weights small instances).
- Centre heatmap, on the stride-4 grid: for every instance a Gaussian (sigma
  ``centre_sigma_px`` full-res pixels) at its mask centroid; the maximum over instances.
  Cell (i, j) sits at full-res pixel ``(4 i + 1.5, 4 j + 1.5)`` (bilinear, align_corners False).
- Offsets, at full resolution: for each object pixel, (centroid - pixel) / ``offset_scale_px``.

Losses: weighted cross-entropy on the semantic logits upsampled to full resolution, averaged
over the hardest 20% of the pixels (Panoptic-DeepLab's bootstrapping: background is ~85% of
the pixels and easy; without it a 500-step run learned object-vs-background and only the
largest category); mean
squared error on the heatmap times 200 (its targets are mostly 0); L1 on the offsets over
object pixels. :func:`losses` returns the three terms and their sum.

Introduced in notebook 04.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

__all__ = ["STRIDE", "build_targets", "losses", "upsample"]

STRIDE = 4
CENTRE_WEIGHT = 200.0
#: Share of the pixels (the hardest) the semantic loss averages over (Panoptic-DeepLab: 0.2).
HARD_PIXEL_FRACTION = 0.2


def upsample(t: torch.Tensor, size: tuple[int, int]) -> torch.Tensor:
    """Bilinear x4 upsampling of a stride-4 map to the padded frame, cropped to ``size`` (H, W).

    Introduced in notebook 04.
    """
    h4, w4 = t.shape[-2:]
    up = F.interpolate(t, size=(h4 * STRIDE, w4 * STRIDE), mode="bilinear", align_corners=False)
    return up[..., : size[0], : size[1]]


def build_targets(
    sem: torch.Tensor,
    inst: torch.Tensor,
    sigma_px: float,
    offset_scale_px: float,
    grid_hw: tuple[int, int],
    small_object_weight: float = 3.0,
) -> dict:
    """Targets of a batch.

    Parameters
    ----------
    sem : (B, H, W) int64 class indices (0 = background)
    inst : (B, H, W) int64 instance indices within each frame (0 = none)
    sigma_px, offset_scale_px : float, pixels
    grid_hw : (h4, w4), the stride-4 output grid (of the padded frame)
    small_object_weight : float

    Returns
    -------
    dict: ``sem`` (B, H, W) int64, ``weight`` (B, H, W) float, ``heat`` (B, 1, h4, w4) float,
    ``offset`` (B, 2, H, W) float, ``fg`` (B, H, W) bool

    Introduced in notebook 04.
    """
    b, h, w = inst.shape
    flat = (inst + 256 * torch.arange(b).view(b, 1, 1)).reshape(-1)
    ys, xs = torch.meshgrid(
        torch.arange(h, dtype=torch.float32), torch.arange(w, dtype=torch.float32), indexing="ij"
    )
    ys, xs = ys.expand(b, h, w).reshape(-1), xs.expand(b, h, w).reshape(-1)
    n = 256 * b
    count = torch.bincount(flat, minlength=n).float()
    cy = torch.bincount(flat, weights=ys, minlength=n) / count.clamp(min=1)
    cx = torch.bincount(flat, weights=xs, minlength=n) / count.clamp(min=1)
    fg = (inst > 0).reshape(-1)
    off = torch.zeros(2, b * h * w)
    off[0, fg] = (cy[flat[fg]] - ys[fg]) / offset_scale_px
    off[1, fg] = (cx[flat[fg]] - xs[fg]) / offset_scale_px
    small = fg & (count[flat] < 0.01 * h * w)
    weight = torch.ones(b * h * w)
    weight[small] = float(small_object_weight)
    h4, w4 = grid_hw
    gy = torch.arange(h4, dtype=torch.float32) * STRIDE + (STRIDE - 1) / 2
    gx = torch.arange(w4, dtype=torch.float32) * STRIDE + (STRIDE - 1) / 2
    heat = torch.zeros(b, 1, h4, w4)
    ids = torch.nonzero((count > 0) & (torch.arange(n) % 256 > 0)).view(-1)
    for k in ids.tolist():
        g = torch.exp(
            -((gy[:, None] - cy[k]) ** 2 + (gx[None, :] - cx[k]) ** 2) / (2 * sigma_px**2)
        )
        heat[k // 256, 0] = torch.maximum(heat[k // 256, 0], g)
    return {
        "sem": sem,
        "weight": weight.view(b, h, w),
        "heat": heat,
        "offset": off.view(2, b, h, w).permute(1, 0, 2, 3),
        "fg": fg.view(b, h, w),
    }


def losses(out: dict, tgt: dict) -> dict:
    """Loss terms of a batch: ``sem``, ``centre``, ``offset`` and their sum ``total``.

    Parameters
    ----------
    out : the network's outputs (:meth:`LiteSegNet.forward`)
    tgt : :func:`build_targets` of the same batch

    Introduced in notebook 04.
    """
    size = tuple(tgt["sem"].shape[-2:])
    logits = upsample(out["sem"], size)
    ce = (F.cross_entropy(logits, tgt["sem"], reduction="none") * tgt["weight"]).reshape(-1)
    k = max(1, int(HARD_PIXEL_FRACTION * ce.numel()))
    sem = torch.topk(ce, k, sorted=False).values.mean()
    heat = out["centre"][..., : tgt["heat"].shape[-2], : tgt["heat"].shape[-1]]
    centre = CENTRE_WEIGHT * F.mse_loss(heat, tgt["heat"])
    off = upsample(out["offset"], size)
    fg = tgt["fg"].unsqueeze(1).expand_as(off)
    offset = (off - tgt["offset"]).abs()[fg].sum() / fg.sum().clamp(min=1)
    return {"sem": sem, "centre": centre, "offset": offset, "total": sem + centre + offset}
