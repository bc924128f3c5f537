"""Benchmark v2's guarantees, kept by v3 (scene version 3): spec colours, look-alikes,
neighbours in goal images, goal cameras independent of the agent (v3: GOAT-bench's rules,
test_worlds_goals_v3), household categories, the train split, no id pass."""

from __future__ import annotations

import importlib.util
import math
from collections import Counter

import numpy as np
import pytest

from t2nav.core.frames import quaternion_to_pitch
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.episodes import load_split
from t2nav.worlds.generate import SPLITS, GenerateConfig
from t2nav.worlds.generate.goals import lookalikes
from t2nav.worlds.scene import (
    GOAL_CATEGORIES,
    SCENE_VERSION,
    generate_scene,
    load_scene,
    object_parts,
)
from t2nav.worlds.scene.catalog import PALETTE

HAVE_MINIWORLD = importlib.util.find_spec("miniworld") is not None
needs_miniworld = pytest.mark.skipif(not HAVE_MINIWORLD, reason="needs miniworld (./setup.sh)")
CFG = GenerateConfig()
CAM = 0.88


@pytest.fixture(scope="module", params=["ci", "val", "train"])
def split(request):
    ds = load_split(None, request.param)
    return request.param, ds, {s: load_scene(s) for s in ds.scenes()}


def test_splits_disjoint_and_train_seeds():
    seeds = {k: set(v.seeds) for k, v in SPLITS.items()}
    assert seeds["train"] == set(range(100000, 100040))
    assert SPLITS["train"].episodes_per_scene == 10
    assert not (seeds["train"] & seeds["val"]) and not (seeds["train"] & seeds["ci"])
    assert not (seeds["ci"] & seeds["val"])


def test_version_recorded_in_specs_and_episodes(split):
    _, ds, specs = split
    assert SCENE_VERSION == 3
    assert all(s.version == 3 for s in specs.values())
    assert all(e.info["scene_version"] == 3 for e in ds.episodes)


def test_lookalike_share_and_twins_are_real(split):
    name, ds, specs = split
    flags = [e.info["lookalike"] for e in ds.episodes]
    if name != "ci":
        assert np.mean(flags) >= 1 / 3, np.mean(flags)
    for e in ds.episodes:
        spec = specs[e.scene_id.split("/")[-1].split(".")[0]]
        goal = spec.object(e.goal_object_id)
        twins = lookalikes(spec, goal)
        assert bool(twins) == e.info["lookalike"]
        for t in twins:  # same mesh and colour (and size), elsewhere
            assert (t["category"], t["mesh"], t["color"]) == (
                goal["category"],
                goal["mesh"],
                goal["color"],
            )
            assert t["size"] == goal["size"]
            far = math.dist(t["position"][::2], goal["position"][::2])
            assert t["room"] != goal["room"] or far > 1.0


def test_goal_categories_are_household(split):
    name, ds, _ = split
    counts = Counter(e.object_category for e in ds.episodes)
    assert set(counts) <= set(GOAL_CATEGORIES)
    if name != "ci":
        assert len(counts) >= 6, counts


def test_goal_cameras_independent_of_agent(split):
    _, ds, _ = split
    agent = WorldConfig()
    heights, hfovs, pitches = [], [], []
    for g in ds.goals.values():
        for ig in g.image_goals:
            h, w = ig.image_dimensions
            assert h == w == CFG.goal_image_side_px  # v3: one size, as GOAT-bench's 512 x 512
            assert CFG.goal_camera_height_m[0] <= ig.position[1] <= CFG.goal_camera_height_m[1]
            assert CFG.goal_hfov_deg[0] <= ig.hfov <= CFG.goal_hfov_deg[1]
            heights.append(ig.position[1])
            hfovs.append(ig.hfov)
            pitches.append(quaternion_to_pitch(ig.rotation))
    assert np.mean(np.isclose(heights, agent.camera_height_m, atol=0.01)) < 0.2
    assert np.std(heights) > 0.1 and np.std(hfovs) > 8.0
    assert np.std(np.degrees(pitches)) > 5.0  # the agent's camera is level, goal cameras tilt
    assert (w, w) != (agent.height_px, agent.width_px)


@needs_miniworld
def test_goal_images_show_a_neighbour():
    """Every ci goal image shows the goal and another instance (not a look-alike) with at least
    ``min_neighbour_fraction`` of the pixels."""
    from t2nav.worlds.minihouse import MiniHouseWorld

    ds = load_split(None, "ci")
    world = MiniHouseWorld(dataset=ds)
    try:
        for e in ds.episodes:
            obs = world.reset(e)
            spec = world.scene
            ids = obs.goal.instance_ids
            same = {e.goal_object_id} | {
                o["id"] for o in lookalikes(spec, spec.object(e.goal_object_id))
            }
            counts = Counter(ids.ravel().tolist())
            assert counts[e.goal_object_id] > 0
            others = [n for i, n in counts.items() if i and i not in same]
            assert others and max(others) >= CFG.min_neighbour_fraction * ids.size
            assert obs.goal.rgb.shape[:2] == tuple(
                e_ig for e_ig in world.goal.image_goals[e.goal_image_id].image_dimensions
            )
    finally:
        world.close()


def test_household_furniture_from_boxes():
    spec = generate_scene(2)
    cats = {o["category"] for o in spec.objects}
    assert {"bed", "couch", "tv"} <= cats
    for o in spec.objects:
        if o["kind"] != "box":
            continue
        parts = object_parts(o)
        assert len(parts) == {"bed": 4, "couch": 5, "tv": 3}.get(o["category"], 1)
        x0, x1, z0, z1 = o["footprint"]
        for p in parts:  # inside the footprint and the height, shades darken only
            assert x0 - 1e-9 <= p[0] < p[1] <= x1 + 1e-9 and z0 - 1e-9 <= p[4] < p[5] <= z1 + 1e-9
            assert 0.0 <= p[2] < p[3] <= o["size"][1] + 1e-9 and 0.0 < p[6] <= 1.0


def _chroma(rgb):
    rgb = np.asarray(rgb, dtype=float)
    return rgb[..., :2] / np.maximum(rgb.sum(-1, keepdims=True), 1e-9)


@needs_miniworld
@pytest.mark.parametrize("seed", [2, 5])
def test_every_instance_renders_in_its_spec_colour(seed):
    """Mean chromaticity (r, g) / (r + g + b) of each instance's id-mask pixels matches its
    spec colour's within 0.05 (white and grey: the pixels are near-neutral)."""
    from t2nav.worlds.minihouse import MiniHouseWorld

    spec = generate_scene(seed)
    world = MiniHouseWorld()
    world.add_scene(spec)
    free, origin, cell = spec.free_space()
    cells = np.argwhere(free)
    rng = np.random.default_rng(seed)
    sums: dict[int, np.ndarray] = {}
    try:
        for _ in range(40):
            x, z = origin + (cells[rng.integers(len(cells))][::-1] + 0.5) * cell
            rgb, _, ids = world.render_view((x, CAM, z), rng.uniform(-math.pi, math.pi),
                                            scene_id=spec.scene_id)  # fmt: skip
            for i in np.unique(ids[ids > 0]):
                px = rgb[ids == i].astype(float)
                acc = sums.setdefault(int(i), np.zeros(4))
                acc[:3] += px.sum(0)
                acc[3] += len(px)
    finally:
        world.close()
    checked = 0
    for i, acc in sums.items():
        if acc[3] < 50:
            continue
        o = spec.object(i)
        got = _chroma(acc[:3] / acc[3])
        want = _chroma(PALETTE[o["color"]])
        assert np.abs(got - want).max() <= 0.05, (o["category"], o["color"], got, want)
        checked += 1
    assert checked >= 8


@needs_miniworld
def test_no_id_pass_gives_none_ids_and_same_images():
    from t2nav.core.contracts import Action
    from t2nav.worlds.minihouse import MiniHouseWorld

    ds = load_split(None, "ci")
    ep = ds.episodes[0]
    a, b = MiniHouseWorld(dataset=ds), MiniHouseWorld(dataset=ds, render_ids=False)
    try:
        oa, ob = a.reset(ep), b.reset(ep)
        assert ob.instance_ids is None and ob.goal.instance_ids is None
        assert oa.instance_ids is not None and oa.goal.instance_ids is not None
        np.testing.assert_array_equal(oa.goal.rgb, ob.goal.rgb)
        for act in [Action.MOVE_FORWARD, Action.TURN_LEFT, Action.MOVE_FORWARD] * 3:
            oa, ob = a.step(int(act)), b.step(int(act))
            assert ob.instance_ids is None and ob.categories == oa.categories and ob.categories
            np.testing.assert_array_equal(oa.rgb, ob.rgb)
            np.testing.assert_array_equal(oa.depth, ob.depth)
    finally:
        a.close()
        b.close()


def test_mesh_export_draws_objects_as_the_minihouse_renderer():
    """The export's colour constants are the renderer's (the two worlds look alike)."""
    from t2nav.worlds.mesh import export
    from t2nav.worlds.minihouse import render

    assert export.OBJECT_GAIN == render.OBJECT_GAIN
    np.testing.assert_allclose(export.LUMA, render.LUMA, rtol=1e-6)
    assert render.OBJECT_GAIN * 1.25 <= 1.0  # brightest lighting never clips a channel
