"""A whole-image place descriptor: the cosine of the pooled EfficientNet-Lite0 embeddings.

What room the goal image shows against what room the agent is in: both whole images go
through Lite0 (:func:`~t2nav.perception.reid.maps.lite0_maps`) and their pooled 1280-d heads
are compared by cosine. Wall, floor and furniture colours and the layout in view dominate
the embedding, so a twin in another room scores lower than the goal in its own room.

Introduced in notebook 04.
"""

from __future__ import annotations

import numpy as np

from t2nav.perception.reid.config import ReidConfig
from t2nav.perception.reid.maps import Lite0Maps, lite0_maps

__all__ = ["place_cosine", "place_maps", "place_score"]


def place_cosine(goal: Lite0Maps, view: Lite0Maps) -> float:
    """Cosine of two images' pooled Lite0 heads. Introduced in notebook 04."""
    return float(np.dot(goal.pooled, view.pooled))


def place_maps(rgb, config: ReidConfig | None = None) -> Lite0Maps:
    """The Lite0 pass the place descriptor reads (``place_scale``, with the head).

    Introduced in notebook 04.
    """
    cfg = config if config is not None else ReidConfig()
    return lite0_maps(rgb, cfg.place_scale, 10, cfg.threads, head=True)


def place_score(goal_rgb, view_rgb, config: ReidConfig | None = None) -> float:
    """Cosine of the pooled Lite0 embeddings of two whole RGB images.

    Introduced in notebook 04.
    """
    return place_cosine(place_maps(goal_rgb, config), place_maps(view_rgb, config))
