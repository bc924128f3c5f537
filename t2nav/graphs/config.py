"""Matching configuration: how candidates are scored against the goal graph, and the stages.

The appearance / context weights and the ramps were set once by looking at the final node
scores of the ``ci`` split's 12 episodes (true instance against same-category distractors:
EfficientNet cosines overlap, 0.51-0.94 against 0.36-0.85, chromaticity coefficients do not,
>= 0.95 against <= 0.87, except for instances the renderer makes look alike), never on
``val``. The re-identification score of the verification view (``reid``, its weight and ramp)
was chosen on the train split's pairs (``t2nav reid measure --split train``,
``data/reid/train_pairs.md``): dense Lite0 matching was the only candidate that, blended with
the appearance + context score, raised goal-against-twin AUC on both held-out halves of the
houses, on benchmark v2's goal images and again on v3's. The weight and ramp come from a
5-fold cross-validation grouped by house on v3's train pairs (``t2nav reid cv``,
``data/reid/blend_cv.md``): the folds' fits (0.35-0.45, ramps 6-20 to 7-35.7) did not agree
by the rule of :mod:`t2nav.evaluation.reid.cv`, which then adopts the flattest value within one
standard error of the best mean held-out score. Before it, the fit on all train pairs was
shipped: 0.35 and 6-20 inliers on v3 (v2's fit was 0.35 and 7-18).

Introduced in notebook 05.
"""

from __future__ import annotations

from dataclasses import dataclass

from t2nav.perception.reid.scorer import REID_SCORES

__all__ = ["MatchingConfig"]


@dataclass(frozen=True)
class MatchingConfig:
    """Candidate scores (:mod:`t2nav.graphs.scores`) and stages (:mod:`t2nav.graphs.matching`).

    Tags as in :class:`t2nav.agent.config.AgentConfig`.

    Introduced in notebook 05.
    """

    w_feature: float = 0.7  # ci: weight of appearance (vs context) in a candidate's score
    cos_lo: float = 0.5  # ci: cosine mapped to feature score 0
    cos_hi: float = 0.9  # ci: cosine mapped to feature score 1
    w_colour: float = 0.7  # ci: weight of the chromaticity histogram in the appearance
    colour_lo: float = 0.85  # ci: Bhattacharyya coefficient mapped to colour score 0
    colour_hi: float = 0.95  # ci: ... and to colour score 1
    context_radius_m: float = 2.5  # design: goal-context objects are looked for this close
    full_score: float = 0.55  # ci: stage "full" from this score / belief on
    # --- re-identification of the verification view (t2nav.perception.reid, issue 19)
    reid: str = "dense"  # train: the score `t2nav reid measure` adopted ("off": none)
    # w_reid / reid_lo / reid_hi: `t2nav reid cv` at commit 0ecaf38, data/reid/blend_cv.json
    # ("adopted", rule 2: the folds did not agree); 0.35 / 6 / 20 until then
    w_reid: float = 0.25  # train: its weight beside the appearance + context score
    reid_lo: float = 6.0  # train: raw score (dense: RANSAC inliers) mapped to 0
    reid_hi: float = 34.0  # train: ... and to 1

    def __post_init__(self) -> None:
        if self.reid not in REID_SCORES:
            raise ValueError(f"MatchingConfig.reid must be one of {REID_SCORES}, got {self.reid!r}")
        for name in ("w_feature", "w_colour", "w_reid"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"MatchingConfig.{name} must lie in [0, 1], got {value!r}")
        for lo, hi in (("cos_lo", "cos_hi"), ("colour_lo", "colour_hi"), ("reid_lo", "reid_hi")):
            if not getattr(self, lo) < getattr(self, hi):
                raise ValueError(
                    f"MatchingConfig.{lo} must be < {hi}, got {getattr(self, lo)!r} and "
                    f"{getattr(self, hi)!r}"
                )
