"""EfficientNet-Lite0 feature maps of a whole image: a mid-level grid and the pooled head.

One forward pass of the kit's ImageNet EfficientNet-Lite0 (:func:`t2nav.perception.lite0.
efficientnet_lite0`, no new weights) over the whole image, resized by ``scale`` (3 x: a
160 x 120 view becomes 480 x 360), gives

- the output of block ``block`` (4: the last 40-channel block, stride 8; 10: the last
  112-channel block, stride 16), a (h, w, C) grid of L2-normalised cell descriptors with
  each cell's centre in the original image's pixels (the dense matcher's input,
  :mod:`~t2nav.perception.reid.dense`), and
- with ``head``, ``extract_features`` averaged over space (1280-d, L2-normalised), the
  whole-image place descriptor (:mod:`~t2nav.perception.reid.place`); without it the pass
  stops after ``block``.

Introduced in notebook 04.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from t2nav.perception.lite0 import efficientnet_lite0
from t2nav.perception.reid.config import ReidConfig

__all__ = ["Lite0Maps", "lite0_grids", "lite0_maps"]

_MEAN = np.array([0.485, 0.456, 0.406], dtype=np.float32)
_STD = np.array([0.229, 0.224, 0.225], dtype=np.float32)


@dataclass(frozen=True)
class Lite0Maps:
    """A whole image's Lite0 descriptors.

    Attributes
    ----------
    cells : (n, C) float32, L2-normalised mid-level descriptors, row-major over the grid
    centres : (n, 2) float32, (u, v) cell centres in the original image, pixels
    grid : (h, w), the grid's shape
    pooled : (1280,) float32, the L2-normalised pooled head, or None (``head=False``)

    Introduced in notebook 04.
    """

    cells: np.ndarray
    centres: np.ndarray
    grid: tuple[int, int]
    pooled: np.ndarray | None


def _l2(x: np.ndarray) -> np.ndarray:
    return x / np.maximum(np.linalg.norm(x, axis=-1, keepdims=True), 1e-12)


def lite0_maps(
    rgb,
    scale: float = ReidConfig.dense_scale,
    block: int = ReidConfig.dense_block,
    threads: int = ReidConfig.threads,
    head: bool = True,
) -> Lite0Maps:
    """Mid-level grid and pooled head of ``rgb`` (H, W, 3) uint8 (see the module docstring).

    Introduced in notebook 04.
    """
    return lite0_grids(rgb, scale, (block,), threads, head)[int(block)]


def lite0_grids(
    rgb, scale: float, blocks, threads: int = ReidConfig.threads, head: bool = False
) -> dict[int, Lite0Maps]:
    """:func:`lite0_maps` of several blocks from one forward pass: block -> Lite0Maps.

    Introduced in notebook 04.
    """
    import torch
    import torch.nn.functional as F

    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"lite0_maps: rgb must be (H, W, 3), got shape {rgb.shape}")
    blocks = sorted({int(b) for b in blocks})
    model = efficientnet_lite0()
    if not blocks or blocks[0] < 0 or blocks[-1] >= len(model._blocks):
        raise ValueError(
            f"lite0_maps: blocks must lie in [0, {len(model._blocks) - 1}], got {blocks}"
        )
    H, W = rgb.shape[:2]
    size = (max(32, int(round(H * scale))), max(32, int(round(W * scale))))
    prev = torch.get_num_threads()
    torch.set_num_threads(int(threads))
    mids, pooled = {}, None
    try:
        with torch.inference_mode():
            x = torch.from_numpy(np.ascontiguousarray(rgb)).permute(2, 0, 1).float()[None] / 255
            x = F.interpolate(x, size=size, mode="bilinear", antialias=True, align_corners=False)
            x = (x - torch.from_numpy(_MEAN).view(1, 3, 1, 1)) / torch.from_numpy(_STD).view(
                1, 3, 1, 1
            )
            y = model._swish(model._bn0(model._conv_stem(x)))
            for i, b in enumerate(model._blocks):
                y = b(y)
                if i in blocks:
                    mids[i] = y[0].permute(1, 2, 0).numpy().astype(np.float32)
                    if not head and i == blocks[-1]:
                        break
            if head:
                pooled = model._swish(model._bn1(model._conv_head(y))).mean((2, 3))[0].numpy()
    finally:
        torch.set_num_threads(prev)
    pooled = None if pooled is None else _l2(pooled.astype(np.float32))
    out = {}
    for i, m in mids.items():
        h, w, c = m.shape
        vv, uu = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
        centres = np.stack([(uu.ravel() + 0.5) * W / w, (vv.ravel() + 0.5) * H / h], axis=1)
        out[i] = Lite0Maps(_l2(m.reshape(h * w, c)), centres.astype(np.float32), (h, w), pooled)
    return out
