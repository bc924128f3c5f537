"""Settings of the re-identification candidates (:mod:`t2nav.perception.reid`).

The dense matcher's settings were chosen on the train split's pairs (``t2nav reid measure
--split train``): a sweep of the Lite0 block (4, 7, 10, 14), the input scale (2, 3), the
cosine floor (0.4-0.6) and the RANSAC threshold (1-2.5 cells) ranked block 4 (40 channels,
stride 8) at 3 x scale first on goal against other and among the first on goal against
twin, nearly flat over the cosine floor and the threshold (twin AUC 0.77-0.79); block 10 at
2 x, the first guess, gave 0.71. Never tuned on ``val``.

Introduced in notebook 04.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ReidConfig"]


@dataclass(frozen=True)
class ReidConfig:
    """Inputs and thresholds of the Lite0 candidates.

    Tags as in :class:`t2nav.agent.config.AgentConfig`.

    Introduced in notebook 04.
    """

    dense_scale: float = 3.0  # train: images are resized by this before the Lite0 pass
    dense_block: int = 4  # train: the Lite0 block whose output is matched (40 ch, stride 8)
    dense_min_cos: float = 0.6  # train: mutual matches need at least this cosine
    dense_ransac_cells: float = 1.5  # train: RANSAC threshold, in cells of the view's grid
    place_scale: float = 2.0  # design: the place descriptor's input scale (320 x 240 views)
    threads: int = 1  # design: torch threads of the Lite0 pass

    def __post_init__(self) -> None:
        if not 0 <= int(self.dense_block) <= 15:
            raise ValueError(f"ReidConfig.dense_block must be in [0, 15], got {self.dense_block!r}")
        if self.dense_scale <= 0 or self.place_scale <= 0:
            raise ValueError(
                f"ReidConfig scales must be > 0, got {self.dense_scale!r} and {self.place_scale!r}"
            )
