"""The generator's constants and the shipped splits (house seeds, episodes per house).

Introduced in notebook 05.
"""

from __future__ import annotations

from dataclasses import dataclass

from t2nav.worlds.config import WorldConfig

__all__ = ["SALT", "SPLITS", "GenerateConfig", "SplitSpec"]

#: Second word of every house's generator seed, ``default_rng((scene seed, SALT))``.
SALT = 0x7A11


@dataclass(frozen=True)
class SplitSpec:
    """A shipped split: house seeds and episodes per house. Introduced in notebook 05."""

    name: str
    seeds: tuple[int, ...]
    episodes_per_scene: int


#: The shipped splits (``t2nav episodes generate --split ci|val|train``). House seeds are
#: disjoint: val 0-23, ci 1000-1001, train 100000-100039 (perception training and every
#: threshold of the agent are set on train or ci, never on val).
SPLITS: dict[str, SplitSpec] = {
    "ci": SplitSpec("ci", seeds=(1000, 1001), episodes_per_scene=6),
    "val": SplitSpec("val", seeds=tuple(range(24)), episodes_per_scene=10),
    "train": SplitSpec("train", seeds=tuple(range(100000, 100040)), episodes_per_scene=10),
}


@dataclass(frozen=True)
class GenerateConfig:
    """Generator constants (see :mod:`t2nav.worlds.generate` for the reasons).

    ``cell_m`` and ``agent_radius_m`` are the embedded worlds' own
    (:attr:`WorldConfig.geodesic_cell_m`, :attr:`WorldConfig.agent_radius_m`), so the
    episodes' geodesic distances and navigability are those the worlds measure.

    Introduced in notebook 05.
    """

    cell_m: float = WorldConfig.geodesic_cell_m
    agent_radius_m: float = WorldConfig.agent_radius_m
    view_radius_m: float = 1.0
    view_spacing_m: float = 0.10
    min_view_points: int = 10
    min_start_distance_m: float = 2.0
    max_start_distance_m: float = 15.0
    # Goal images, GOAT-bench's InstanceImageNav rules (iin_goal_generator.py, pose_sampler.py):
    goal_ring_radii_m: tuple[float, ...] = (0.5, 1.0, 1.5, 2.0)  # design, GOAT-bench: its rings
    goal_ring_step_deg: float = 10.0  # design, GOAT-bench:, a position every 10 deg
    goal_camera_height_m: tuple[float, float] = (0.8, 1.5)  # design, GOAT-bench: U[0.8, 1.5]
    goal_hfov_deg: tuple[int, int] = (60, 120)  # design, GOAT-bench:, whole degrees
    goal_aim_jitter_deg: float = 5.0  # design, GOAT-bench:, yaw and pitch +-5 deg uniform
    min_object_coverage: float = 0.7  # design, GOAT-bench:, object coverage > 0.7
    frame_coverage_line: tuple[float, float] = (0.0232, 0.02)  # design, GOAT-bench: a * m^2 + b
    goal_image_side_px: int = 128  # design: GOAT-bench's 512 px over 4, as 640 x 480 -> 160 x 120
    coverage_render_scale: int = 3  # design: the wide render measuring the full projection
    min_neighbour_fraction: float = 0.005  # design: v2's neighbour-in-view guarantee
    image_goals_per_object: int = 3  # design: v2's
    goals_per_scene: int = 5
    lookalike_goals: int = 2
    # design (issue 25): skip cramped starts (t2nav.worlds.generate.starts); False for the
    # shipped splits (v3), True changes episodes: a new benchmark version
    avoid_cramped_starts: bool = False
