"""Cramped starts (``t2nav.worlds.generate.starts``): the check ``t2nav episodes verify`` runs."""

from __future__ import annotations

import importlib.util
from types import SimpleNamespace

import numpy as np
import pytest

from t2nav.navigation.planner import Planner
from t2nav.worlds.cli.episodes import main as verify_main
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.episodes import load_split, scene_basename
from t2nav.worlds.generate import GenerateConfig, scene_episodes
from t2nav.worlds.generate.split import default_renderer
from t2nav.worlds.generate.starts import (
    OPEN_RADIUS_M,
    PLAN_CLEARANCE_M,
    cramped_starts,
    roomy_start_cells,
)
from t2nav.worlds.scene import SceneSpec, load_scene

needs_miniworld = pytest.mark.skipif(
    importlib.util.find_spec("miniworld") is None, reason="needs miniworld (./setup.sh)"
)


def _room_and_nook() -> SceneSpec:
    """Room a (3 m x 3 m) and, above it, room b: a dead end 0.25 m wide and 1.2 m long whose
    whole width opens on room a (door x in [1.0, 1.25] on z = 3)."""
    tex = dict(wall_tex="drywall_1", floor_tex="wood_1", ceil_tex="white_1")
    rooms = [
        dict(id=0, name="a", min_x=0.0, max_x=3.0, min_z=0.0, max_z=3.0, **tex),
        dict(id=1, name="b", min_x=1.0, max_x=1.25, min_z=3.0, max_z=4.2, **tex),
    ]
    doors = [dict(room_a=0, room_b=1, axis="x", at=3.0, min=1.0, max=1.25)]
    return SceneSpec(scene_id="nook", rooms=rooms, doors=doors, objects=[])


def _at(mask, x, z, cell=0.05):
    return bool(mask[int(z // cell), int(x // cell)])


def test_the_constants_are_the_planners_margin():
    p = Planner()  # the agent's planner with its defaults (NavigatorConfig, WorldConfig)
    margin = p.hard_cells * p.cell_m + p.factor * p.cell_m  # radius + one planning cell
    assert PLAN_CLEARANCE_M == pytest.approx(margin) == pytest.approx(0.20)
    # the forced-open 3 x 3 planning cells reach 1.5 planning cells from the agent's centre
    assert OPEN_RADIUS_M == pytest.approx(1.5 * p.factor * p.cell_m)


def test_a_start_in_the_nook_is_cramped_and_one_in_the_room_is_not():
    spec = _room_and_nook()
    roomy = roomy_start_cells(spec)
    # clearance 0.125 m in the nook: navigable for the 0.10 m agent, never planner-open
    assert spec.clearance(np.array([[1.125, 3.6]]))[0] == pytest.approx(0.125)
    assert spec.navigable((1.125, 0.0, 3.6), WorldConfig.agent_radius_m)
    assert not _at(roomy, 1.125, 3.625)  # 0.825 m from room a's open cells (z <= 2.8)
    assert not _at(roomy, 1.125, 3.025)  # 0.225 m from them: beyond OPEN_RADIUS_M
    assert _at(roomy, 1.125, 2.925)  # 0.125 m from them: within it
    assert _at(roomy, 1.525, 1.525)  # the room's centre
    # room a's open piece is (3 - 2 * 0.2)^2 = 6.76 m^2; at 7 m^2 nothing counts as a way out
    assert not roomy_start_cells(spec, pocket_min_m2=7.0).any()
    assert roomy_start_cells(spec, pocket_min_m2=6.5)[30, 30]
    with pytest.raises(ValueError, match="plan_clearance_m"):
        roomy_start_cells(spec, plan_clearance_m=0.0)


def test_the_check_flags_the_val_starts_that_never_moved():
    """minihouse_0000 ep 1, 0016 ep 161, 0020 ep 203 never moved in any v3 run; 0020 ep 200
    (0.5 m in 500 steps in the learned baseline) starts in the same gap."""
    ds = load_split(None, "val")
    houses = ("minihouse_0000", "minihouse_0016", "minihouse_0020")
    sub = SimpleNamespace(episodes=[e for e in ds.episodes if scene_basename(e.scene_id) in houses])
    found = cramped_starts(sub)
    assert {(s, e) for s, e, _ in found} == {
        ("minihouse_0000", "1"),
        ("minihouse_0016", "161"),
        ("minihouse_0020", "200"),
        ("minihouse_0020", "203"),
    }
    assert all(c < PLAN_CLEARANCE_M for _, _, c in found)
    assert cramped_starts(load_split(None, "ci")) == []


@needs_miniworld
def test_the_generator_option_moves_cramped_starts_and_is_off_for_the_shipped_splits():
    spec = load_scene("minihouse_0020")
    render = default_renderer(spec)
    try:
        shipped, _ = scene_episodes(spec, 10, render)
        avoided, _ = scene_episodes(spec, 10, render, cfg=GenerateConfig(avoid_cramped_starts=True))
    finally:
        render.close()
    val = load_split(None, "val").episodes
    val = [e for e in val if scene_basename(e.scene_id) == "minihouse_0020"]
    np.testing.assert_allclose(  # the shipped files round to 5 decimals
        [e.start_position for e in shipped], [e.start_position for e in val], atol=1e-9
    )
    cramped = {e for _, e, _ in cramped_starts(SimpleNamespace(episodes=shipped))}
    assert cramped == {"0", "3"}  # val episodes 200 and 203 (renumbered by generate_split)
    assert cramped_starts(SimpleNamespace(episodes=avoided)) == []
    # the same draws: only the cramped starts move (to the nearest roomy cell in distance)
    moved = {a.episode_id for a, b in zip(shipped, avoided) if a.start_position != b.start_position}
    assert moved == cramped


@needs_miniworld
def test_verify_reports_the_cramped_starts_of_a_split(capsys):
    assert verify_main(["verify", "--split", "ci", "--strict-starts"]) == 0  # ci has none
    out = capsys.readouterr().out
    assert "ok   ci: 0/12 cramped starts" in out
