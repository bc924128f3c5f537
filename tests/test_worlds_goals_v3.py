"""Benchmark v3 goal images: GOAT-bench's InstanceImageNav rules (rings, camera ranges, aim with
jitter, object and frame coverage), the neighbour in view, pitch in the renderers, determinism."""

from __future__ import annotations

import importlib.util
import math
from dataclasses import replace

import numpy as np
import pytest

from t2nav.core.frames import (
    quaternion_to_pitch,
    quaternion_to_yaw,
    wrap_angle,
    yaw_pitch_to_quaternion,
    yaw_to_quaternion,
)
from t2nav.worlds.episodes import load_split
from t2nav.worlds.generate import GenerateConfig
from t2nav.worlds.generate.goals import (
    aim,
    coverages,
    goal_camera,
    image_goals,
    lookalikes,
    min_frame_coverage,
    ring_positions,
    surface_area_m2,
)
from t2nav.worlds.generate.views import main_component, object_centre
from t2nav.worlds.geodesic import GeodesicMap
from t2nav.worlds.scene import generate_scene, load_scene

HAVE_MINIWORLD = importlib.util.find_spec("miniworld") is not None
needs_miniworld = pytest.mark.skipif(not HAVE_MINIWORLD, reason="needs miniworld (./setup.sh)")
CFG = GenerateConfig()
ROUND = 2e-5  # stored positions and angles are rounded to 5 decimals


@pytest.fixture(scope="module", params=["ci", "val", "train"])
def split(request):
    ds = load_split(None, request.param)
    return ds, {s: load_scene(s) for s in ds.scenes()}


def _images(split):
    ds, specs = split
    for key, g in ds.goals.items():
        obj = specs[key.rsplit("_", 1)[0]].object(g.object_id)
        for ig in g.image_goals:
            yield g, obj, ig


def test_frame_coverage_line_by_hand():
    obj = {"size": [1.0, 2.0, 0.5]}  # top 0.5 m^2 + sides 2 * 2 * 1.5 = 6.5 m^2
    assert surface_area_m2(obj) == pytest.approx(6.5)
    assert min_frame_coverage(obj, CFG) == pytest.approx(0.0232 * 6.5 + 0.02)
    a, b = CFG.frame_coverage_line  # GOAT-bench's line through (0, 0.02) and (25 m^2, 0.6)
    assert b == pytest.approx(0.02) and 25 * a + b == pytest.approx(0.6)


def test_yaw_pitch_quaternion_round_trip_and_axes():
    from t2nav.worlds.mesh.render import camera_matrix  # the mesh renderer's own maths

    assert yaw_pitch_to_quaternion(0.7, 0.0) == yaw_to_quaternion(0.7)
    for yaw, pitch in [(0.3, -0.5), (-2.9, 0.4), (3.1, -1.2), (0.0, 0.0)]:
        q = yaw_pitch_to_quaternion(yaw, pitch)
        assert quaternion_to_yaw(q) == pytest.approx(yaw, abs=1e-12)
        assert quaternion_to_pitch(q) == pytest.approx(pitch, abs=1e-12)
        fwd = -camera_matrix((0, 0, 0), q)[:3, 2]
        want = [-math.cos(pitch) * math.sin(yaw), math.sin(pitch), -math.cos(pitch) * math.cos(yaw)]
        np.testing.assert_allclose(fwd, want, atol=1e-12)
        assert camera_matrix((0, 0, 0), q)[1, 0] == pytest.approx(0.0, abs=1e-12)  # no roll


def test_goal_camera_ranges_and_integer_hfov():
    rng = np.random.default_rng(0)
    draws = [goal_camera(rng, CFG) for _ in range(3000)]
    h = np.array([d[0] for d in draws])
    f = [d[1] for d in draws]
    assert all(isinstance(v, int) for v in f)
    assert set(f) == set(range(60, 121))  # every whole degree, both ends
    assert 0.8 <= h.min() < 0.82 and 1.48 < h.max() <= 1.5


def test_aim_points_at_the_centre_within_jitter():
    rng = np.random.default_rng(1)
    cam, centre = (1.0, 1.2, 2.0), np.array([0.0, 0.4, 0.5])
    d = centre - np.array(cam)
    yaw0 = math.atan2(-d[0], -d[2])
    pitch0 = math.atan2(d[1], math.hypot(d[0], d[2]))
    yaws, pitches = zip(*(aim(cam, centre, rng, CFG) for _ in range(2000)))
    dy = np.degrees(wrap_angle(np.array(yaws) - yaw0))
    dp = np.degrees(np.array(pitches) - pitch0)
    for v in (dy, dp):
        assert np.abs(v).max() <= 5.0 + 1e-3 and np.abs(v).max() > 4.9
        assert abs(np.mean(v)) < 0.3  # uniform, centred
    no_jit = aim(cam, centre, rng, replace(CFG, goal_aim_jitter_deg=0.0))
    assert no_jit == pytest.approx((yaw0, pitch0), abs=1e-5)


def test_ring_positions_on_rings_in_free_space():
    spec = generate_scene(1000)
    gm = GeodesicMap.from_scene(spec, CFG.cell_m, CFG.agent_radius_m)
    main = main_component(gm.free)
    n = 0
    for obj in spec.objects[:8]:
        xz = ring_positions(spec, gm, main, obj, CFG)
        c = object_centre(obj)[[0, 2]]
        r = np.hypot(*(xz - c).T)
        assert np.all(np.isin(np.round(r, 9), CFG.goal_ring_radii_m))
        ang = np.degrees(np.arctan2(xz[:, 1] - c[1], xz[:, 0] - c[0])) % 360
        assert np.allclose(np.round(ang / 10) * 10, ang, atol=1e-6)
        assert all(gm.is_navigable(p) and main[tuple(gm.to_cell(p))] for p in xz)
        n += len(xz)
        assert len(xz) < len(CFG.goal_ring_radii_m) * 36  # walls and furniture cut some off
    assert n > 100


def test_shipped_goal_images_follow_the_rules(split):
    """Every stored goal image: ring radius, 10 deg angle, camera ranges, aim within the jitter,
    object coverage > 0.7, frame coverage > GOAT-bench's line, one image size."""
    n = 0
    for _, obj, ig in _images(split):
        cam, centre = np.array(ig.position), object_centre(obj)
        r = math.dist(cam[[0, 2]], centre[[0, 2]])
        assert min(abs(r - v) for v in CFG.goal_ring_radii_m) < 1e-4
        ang = math.degrees(math.atan2(cam[2] - centre[2], cam[0] - centre[0])) % 360
        assert min(abs(ang - 10 * round(ang / 10)), 360 - ang) < 0.01
        assert CFG.goal_camera_height_m[0] <= cam[1] <= CFG.goal_camera_height_m[1]
        assert ig.hfov == int(ig.hfov) and 60 <= ig.hfov <= 120
        assert ig.image_dimensions == (CFG.goal_image_side_px, CFG.goal_image_side_px)
        d = centre - cam
        yaw_err = wrap_angle(quaternion_to_yaw(ig.rotation) - math.atan2(-d[0], -d[2]))
        pitch_err = quaternion_to_pitch(ig.rotation) - math.atan2(d[1], math.hypot(d[0], d[2]))
        assert abs(math.degrees(yaw_err)) <= CFG.goal_aim_jitter_deg + 0.01
        assert abs(math.degrees(pitch_err)) <= CFG.goal_aim_jitter_deg + 0.01
        assert ig.object_coverage > CFG.min_object_coverage
        assert ig.frame_coverage > min_frame_coverage(obj, CFG)
        n += 1
    assert n >= 30


def test_shipped_goal_images_spread(split):
    pitches = [quaternion_to_pitch(ig.rotation) for _, _, ig in _images(split)]
    radii = [
        math.dist(np.array(ig.position)[[0, 2]], np.array(g.position)[[0, 2]])
        for g, _, ig in _images(split)
    ]
    assert len(set(np.round(radii, 2))) >= 3
    assert np.std(np.degrees(pitches)) > 5.0


@needs_miniworld
@pytest.mark.parametrize("seed", [1000, 1001])
def test_stored_coverages_are_remeasured_and_neighbour_in_view(seed):
    """Re-render each ci goal image: object and frame coverage equal the stored values, and a
    neighbour (not the goal or a twin) covers >= 0.5% of the image in the runtime render."""
    from t2nav.worlds.generate.split import default_renderer
    from t2nav.worlds.minihouse import MiniHouseWorld

    ds = load_split(None, "ci")
    spec = load_scene(f"minihouse_{seed}")
    render = default_renderer(spec)
    world = MiniHouseWorld(dataset=ds)
    try:
        for e in [e for e in ds.episodes if e.scene_id.endswith(f"_{seed}")]:
            ig = ds.goal_of(e).image_goals[e.goal_image_id]
            yaw, pitch = quaternion_to_yaw(ig.rotation), quaternion_to_pitch(ig.rotation)
            oc, fc, ids = coverages(
                render, e.goal_object_id, ig.position, yaw, pitch, 128, ig.hfov, 3
            )
            assert (round(oc, 5), round(fc, 5)) == (ig.object_coverage, ig.frame_coverage)
            goal_ids = world.reset(e).goal.instance_ids  # the agent's path, with pitch
            np.testing.assert_array_equal(goal_ids, ids)
            same = {e.goal_object_id} | {
                o["id"] for o in lookalikes(spec, spec.object(e.goal_object_id))
            }
            counts = np.bincount(goal_ids.ravel())
            counts[[i for i in same if i < len(counts)] + [0]] = 0
            assert counts.max() >= CFG.min_neighbour_fraction * goal_ids.size
    finally:
        render.close()
        world.close()


@needs_miniworld
def test_pitch_reaches_the_renderer():
    """Looking down by p from height h over open floor, the centre pixel's depth along the
    optical axis is h / sin(p); level, the same camera sees no floor at the centre."""
    from t2nav.worlds.minihouse import MiniHouseWorld

    spec = generate_scene(1000)
    free, origin, cell = spec.free_space(0.05, 0.6)  # 0.6 m clear around the camera
    r, c = np.argwhere(free)[len(np.argwhere(free)) // 2]
    x, z = origin + (np.array([c, r]) + 0.5) * cell
    world = MiniHouseWorld()
    world.add_scene(spec)
    try:
        p = math.radians(-60.0)
        cam = (x, 1.0, z)
        _, depth, _ = world.render_view(cam, 0.3, 90.0, (64, 64), spec.scene_id, pitch_rad=p)
        assert depth[32, 32] == pytest.approx(1.0 / math.sin(-p), rel=0.02)
        _, level, _ = world.render_view((x, 1.0, z), 0.3, 90.0, (64, 64), spec.scene_id)
        assert level[32, 32] > 1.5 * depth[32, 32]
        mask = world.render_object_mask(1, (x, 1.0, z), 0.3, 90.0, (64, 64), p, spec.scene_id)
        assert mask.dtype == bool and mask.shape == (64, 64)
    finally:
        world.close()


@needs_miniworld
def test_image_goals_deterministic_and_skipped_when_none_pass():
    from t2nav.worlds.generate.split import default_renderer, scene_episodes

    spec = generate_scene(1001)
    gm = GeodesicMap.from_scene(spec, CFG.cell_m, CFG.agent_radius_m)
    main = main_component(gm.free)
    obj = spec.object(9)
    render = default_renderer(spec)
    try:
        runs = [
            image_goals(spec, gm, main, obj, render, np.random.default_rng(s), None, CFG)
            for s in (5, 5, 6)
        ]
        assert runs[0] and runs[0] == runs[1] and runs[0] != runs[2]
        impossible = replace(CFG, min_object_coverage=1.0)  # coverage > 1 never holds
        eps, goals = scene_episodes(spec, 4, render, cfg=impossible)
        assert eps == [] and goals == {}  # every object skipped as a goal
    finally:
        render.close()
