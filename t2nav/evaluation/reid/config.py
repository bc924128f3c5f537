"""Settings of the re-identification pair set and its measurement (``t2nav reid measure``).

Introduced in notebook 04.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["KINDS", "ReidPairsConfig"]

#: Pair kinds: the goal's own instance, its twin (same mesh, colour and size), another
#: instance of its category.
KINDS = ("true", "twin", "other")


@dataclass(frozen=True)
class ReidPairsConfig:
    """How the (goal image, close view) pairs are drawn from a split's houses.

    Tags as in :class:`t2nav.agent.config.AgentConfig`.

    Introduced in notebook 04.
    """

    images_per_goal: int = 2  # design: goal images of a goal used (the first ones)
    others_per_goal: int = 1  # design: non-twin same-category instances per goal image
    max_pairs_per_kind: int = 240  # design: a run of minutes on one core
    stop_distance_m: float = 0.8  # design: NavigatorConfig.stop_distance_m, the verify range
    yaw_jitter_deg: float = 15.0  # design: half a 30 deg turn, the agent's heading grain
    verify_max_turns: int = 3  # design: NavigatorConfig.verify_max_turns
    hires_factor: int = 4  # design: the high-resolution view is 4 x 4 times the agent's
    spin_views: int = 12  # design: the look-around whose detections give the baseline context
    seed: int = 0  # design: seeds the view-point and jitter draws

    def __post_init__(self) -> None:
        for name in ("images_per_goal", "max_pairs_per_kind", "hires_factor"):
            if int(getattr(self, name)) < 1:
                raise ValueError(
                    f"ReidPairsConfig.{name} must be >= 1, got {getattr(self, name)!r}"
                )
        if self.stop_distance_m <= 0:
            raise ValueError(
                f"ReidPairsConfig.stop_distance_m must be > 0, got {self.stop_distance_m!r}"
            )
