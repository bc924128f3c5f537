"""The HM3D embodiment profiles against the reference systems' configs, and what sliding does."""

from __future__ import annotations

import math

import numpy as np
import pytest

from t2nav.worlds.config import HABITAT_IIN, UNIGOAL, WorldConfig, profile_differences
from t2nav.worlds.motion import move_forward


def test_unigoal_profile_matches_unigoal_instance_imagenav():
    # UniGoal's task file configs/tasks/instance_imagenav.yaml with the overrides that
    # src/envs/__init__.py takes from configs/config_habitat.yaml
    want = {
        "width_px": 480,  # portrait: 480 wide ...
        "height_px": 640,  # ... 640 tall
        "hfov_deg": 79.0,
        "camera_height_m": 0.88,
        "agent_height_m": 0.88,
        "agent_radius_m": 0.10,
        "forward_step_m": 0.25,
        "turn_angle_deg": 15.0,  # turn_angle listed twice (30, then 15): YAML keeps 15
        "depth_min_m": 0.0,
        "depth_max_m": 30.0,
        "max_steps": 1000,
        "success_distance_m": 1.0,
        "allow_sliding": True,  # the task file's allow_sliding: True, not overridden
    }
    assert {k: getattr(UNIGOAL, k) for k in want} == want
    assert WorldConfig.profile("unigoal") is UNIGOAL


def test_profiles_differ_in_sliding_as_their_sources_do():
    assert UNIGOAL.allow_sliding and WorldConfig().allow_sliding  # UniGoal, the embedded worlds
    assert not HABITAT_IIN.allow_sliding  # habitat-lab's benchmark YAML
    diff = profile_differences(UNIGOAL, HABITAT_IIN)
    assert diff["allow_sliding"] == (True, False)
    assert "allow_sliding" not in profile_differences(UNIGOAL, WorldConfig())


@pytest.mark.parametrize("profile", [UNIGOAL, HABITAT_IIN], ids=["unigoal", "habitat"])
def test_profile_sliding_moves_along_a_wall(profile):
    """A 45 deg step into the wall z = 0 (contact at z = radius) slides only when the profile
    says so: the along-wall part of the rest of the step is kept."""
    r = profile.agent_radius_m

    def is_free(xz):
        return np.asarray(xz)[:, 1] >= r

    pos = np.array([1.0, r + 0.05])
    step = profile.forward_step_m * np.array([math.sqrt(0.5), -math.sqrt(0.5)])
    end, hit = move_forward(is_free, pos, step, profile.allow_sliding)
    assert hit and end[1] == pytest.approx(r, abs=0.25 / 512 + 1e-9)
    along = end[0] - pos[0]
    if profile.allow_sliding:
        assert along == pytest.approx(step[0], abs=1e-6)  # slid the whole x part
    else:
        assert along == pytest.approx(pos[1] - end[1], abs=1e-9)  # stopped on its own ray
