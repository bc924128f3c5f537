"""Simulator configuration shared by every backend, and the named embodiment profiles."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from t2nav.core.frames import intrinsics_for, vertical_fov_deg

#: Scenes a world keeps loaded (renderers, meshes, maps) before dropping the oldest (design:
#: memory on a 2-core machine; a split visits its scenes in order).
MAX_CACHED_SCENES = 4


@dataclass(frozen=True)
class WorldConfig:
    """Sensor and motion settings of an instance-image-navigation world.

    The defaults are the **embedded** profile (MiniHouseWorld and MeshWorld on the exported
    houses), which shipped results are hashed with. They share the 79 deg HFOV, the 0.88 m
    camera, the 0.25 m step and 30 deg turn with habitat-lab's InstanceImageNav benchmark,
    and differ from it (:data:`HABITAT_IIN`) in:

    ============== ============ ======================= =================================
    setting        embedded     habitat (habitat-lab)   why the embedded world differs
    ============== ============ ======================= =================================
    image          160 x 120    640 x 480               20+ agent steps/s on a 2-core CPU
    agent radius   0.10 m       0.18 m                  the episodes are checked for it
    max steps      500          1000                    starts lie 2-15 m from goals
    depth          [0, 10] m    [0.5, 5] m              10 m covers every house
    sliding        on           off                     habitat-sim's own default is on
    ============== ============ ======================= =================================

    :data:`UNIGOAL` holds the paper's baseline settings (sliding on, as UniGoal runs) and
    :data:`PROFILES` all three;
    :meth:`profile` returns one by name.

    ``allow_sliding``: a blocked forward move advances to the contact point and then slides
    along the wall (habitat-sim's default ``allow_sliding=True``); False stops at contact.
    Either way the step reports ``collided=True``. ``geodesic_cell_m`` is the grid cell of
    the embedded worlds' free-space map and geodesic distances. ``success_distance_m`` is the
    paper's 1.0 m in every profile (habitat-lab's benchmark YAML says 0.1 m; UniGoal, IEVE
    and the paper score at 1.0 m).

    Introduced in notebook 00.
    """

    width_px: int = 160
    height_px: int = 120
    hfov_deg: float = 79.0
    camera_height_m: float = 0.88
    forward_step_m: float = 0.25
    turn_angle_deg: float = 30.0
    agent_radius_m: float = 0.10
    agent_height_m: float = 0.88
    depth_min_m: float = 0.0
    depth_max_m: float = 10.0
    max_steps: int = 500
    success_distance_m: float = 1.0
    allow_sliding: bool = True
    geodesic_cell_m: float = 0.05

    def __post_init__(self) -> None:
        for name in ("width_px", "height_px", "max_steps"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"WorldConfig.{name} must be >= 1, got {getattr(self, name)!r}")
        if not 0.0 < self.hfov_deg < 180.0:
            raise ValueError(f"WorldConfig.hfov_deg must be in (0, 180), got {self.hfov_deg!r}")
        for name in (
            "forward_step_m",
            "turn_angle_deg",
            "agent_radius_m",
            "depth_max_m",
            "geodesic_cell_m",
        ):
            if not float(getattr(self, name)) > 0.0:
                raise ValueError(f"WorldConfig.{name} must be > 0, got {getattr(self, name)!r}")

    @property
    def vfov_deg(self) -> float:
        """Vertical field of view in degrees implied by the HFOV and the aspect ratio."""
        return vertical_fov_deg(self.hfov_deg, self.height_px, self.width_px)

    def intrinsics(self) -> np.ndarray:
        """Pinhole camera matrix (3, 3) in pixels from the HFOV (square pixels).

        ``fx = fy = (W / 2) / tan(HFOV / 2)``, principal point at the image centre
        (:func:`t2nav.core.frames.intrinsics_for`).
        """
        return intrinsics_for(self.height_px, self.width_px, self.hfov_deg)

    @classmethod
    def profile(cls, name: str) -> WorldConfig:
        """The named embodiment profile: "embedded", "habitat" or "unigoal" (:data:`PROFILES`).

        Introduced in notebook 05.
        """
        if name not in PROFILES:
            raise ValueError(
                f"WorldConfig.profile: name must be one of {sorted(PROFILES)}, got {name!r}"
            )
        return PROFILES[name]


#: habitat-lab's ``instance_imagenav_hm3d`` benchmark: 640 x 480 RGB-D at HFOV 79 deg, camera
#: and agent height 0.88 m, radius 0.18 m, forward 0.25 m, turn 30 deg, 1000 steps, depth
#: clipped to [0.5, 5] m, ``allow_sliding: False``. The benchmark's own success radius is
#: 0.1 m; the kit scores at the paper's 1.0 m (and reports others, t2nav.evaluation).
HABITAT_IIN = WorldConfig(
    width_px=640,
    height_px=480,
    hfov_deg=79.0,
    camera_height_m=0.88,
    agent_height_m=0.88,
    agent_radius_m=0.18,
    forward_step_m=0.25,
    turn_angle_deg=30.0,
    max_steps=1000,
    depth_min_m=0.5,
    depth_max_m=5.0,
    allow_sliding=False,
)

#: UniGoal, the paper's baseline, as it runs instance-image nav: its task file
#: ``configs/tasks/instance_imagenav.yaml`` with the values ``src/envs/__init__.py`` overrides
#: from ``configs/config_habitat.yaml``: RGB-D 480 x 640 (portrait: 480 wide, 640 tall) at HFOV
#: 79 deg, sensors and agent 0.88 m high, radius 0.10 m, forward 0.25 m, depth 0-30 m, turn
#: 15 deg (config_habitat.yaml lists ``turn_angle`` twice, 30 then 15, and YAML keeps the last),
#: 1000 steps (plus a 1000 s wall-clock limit the kit does not impose). Sliding is on: the
#: task file sets ``allow_sliding: True`` and nothing overrides it (Mod-IIN and IEVE slide too).
#: ``t2nav reproduce --dataset hm3d`` uses this profile: the paper's T^2-Nav runs on UniGoal,
#: so its Table I numbers come from UniGoal's embodiment, not habitat-lab's benchmark.
UNIGOAL = WorldConfig(
    width_px=480,
    height_px=640,
    hfov_deg=79.0,
    camera_height_m=0.88,
    agent_height_m=0.88,
    agent_radius_m=0.10,
    forward_step_m=0.25,
    turn_angle_deg=15.0,
    max_steps=1000,
    depth_min_m=0.0,
    depth_max_m=30.0,
    allow_sliding=True,
)

#: The named profiles (``WorldConfig.profile(name)``); "embedded" is ``WorldConfig()``.
PROFILES: dict[str, WorldConfig] = {
    "embedded": WorldConfig(),
    "habitat": HABITAT_IIN,
    "unigoal": UNIGOAL,
}


def profile_differences(config: WorldConfig, other: WorldConfig) -> dict[str, tuple]:
    """``{field: (config's value, other's value)}`` for every field where two configs differ.

    Introduced in notebook 05.
    """
    pairs = ((f.name, getattr(config, f.name), getattr(other, f.name)) for f in fields(config))
    return {name: (a, b) for name, a, b in pairs if a != b}
