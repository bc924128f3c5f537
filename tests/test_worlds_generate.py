"""The episode generator's guarantees, checked on the shipped splits, and bit-for-bit rebuilds.

Regenerating ``ci`` runs here (about 5 s); regenerating ``val`` and ``train`` is the command
``t2nav episodes verify --split all``.
"""

from __future__ import annotations

import importlib.util
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from t2nav.core.frames import quaternion_to_yaw  # noqa: E402
from t2nav.worlds.cli.episodes import main  # noqa: E402
from t2nav.worlds.config import WorldConfig  # noqa: E402
from t2nav.worlds.episodes import load_split, split_path  # noqa: E402
from t2nav.worlds.generate import (  # noqa: E402
    SPLITS,
    GenerateConfig,
    generate_split,
    line_of_sight,
    navigability_checker,
    project_box_iou,
)
from t2nav.worlds.generate.goals import min_frame_coverage  # noqa: E402
from t2nav.worlds.geodesic import GeodesicMap  # noqa: E402
from t2nav.worlds.minihouse import MiniHouseWorld  # noqa: E402
from t2nav.worlds.scene import load_scene, scenes_dir  # noqa: E402
from t2nav.worlds.topdown import plot_topdown  # noqa: E402

HAVE_MINIWORLD = importlib.util.find_spec("miniworld") is not None
needs_miniworld = pytest.mark.skipif(not HAVE_MINIWORLD, reason="needs miniworld (./setup.sh)")
CFG = GenerateConfig()


MAPS: dict[str, GeodesicMap] = {}  # scene -> grid, shared by the tests of this module


@pytest.fixture(scope="module", params=["ci", "val", "train"])
def split(request):
    ds = load_split(None, request.param, navigable=navigability_checker(maps=MAPS))
    specs = {s: load_scene(s) for s in ds.scenes()}
    return request.param, ds, specs


def test_split_sizes(split):
    name, ds, specs = split
    if name == "ci":
        assert 2 <= len(specs) <= 3 and len(ds.episodes) >= 10
    else:
        assert len(specs) >= 20 and len(ds.episodes) >= 200
    if name == "train":
        assert len(specs) == 40 and len(ds.episodes) == 400
    assert len({(e.scene_id, e.episode_id) for e in ds.episodes}) == len(ds.episodes)
    assert [s.seed for s in specs.values()] == list(SPLITS[name].seeds)


def test_view_points_within_1m_and_navigable(split):
    _, ds, specs = split
    for e in ds.episodes:
        g, spec = ds.goal_of(e), specs[e.scene_id]
        obj = spec.object(g.object_id)
        assert obj["category"] == g.object_category == e.object_category
        vp = np.array([v.agent_state.position for v in g.view_points])
        assert len(vp) >= CFG.min_view_points
        assert np.all(spec.object_distance(vp[:, [0, 2]], obj) <= CFG.view_radius_m + 1e-6)
        assert all(spec.navigable(p, CFG.agent_radius_m) for p in vp[:: max(1, len(vp) // 20)])
        assert all(0.0 < v.iou <= 1.0 for v in g.view_points)


def test_starts_spread_and_not_trivially_close(split):
    name, ds, _ = split
    d = np.array([e.geodesic_distance for e in ds.episodes])
    eu = np.array([e.info["euclidean_distance"] for e in ds.episodes])
    assert np.all(d >= CFG.min_start_distance_m) and np.all(d <= CFG.max_start_distance_m)
    assert np.all(d >= eu - 0.08)  # geodesic >= straight line (up to a grid cell)
    assert np.std(d) > 1.0
    if name != "ci":
        lo, hi = np.percentile(d, [10, 90])
        assert lo < 4.0 and hi > 9.0


def test_several_same_category_instances_in_most_episodes(split):
    _, ds, specs = split
    counts = [len(specs[e.scene_id].categories()[e.object_category]) for e in ds.episodes]
    assert np.mean(np.array(counts) >= 2) >= 0.7
    assert counts == [e.info["same_category_instances"] for e in ds.episodes]


def test_image_goals_meet_coverage_thresholds(split):
    """Benchmark v3: GOAT-bench's bars (object coverage > 0.7, frame coverage > the area line);
    the camera rules themselves are checked in test_worlds_goals_v3."""
    _, ds, specs = split
    wc = WorldConfig()
    for key, g in ds.goals.items():
        spec = specs[key.rsplit("_", 1)[0]]
        obj = spec.object(g.object_id)
        for ig in g.image_goals:
            assert ig.frame_coverage > min_frame_coverage(obj, CFG)
            assert ig.object_coverage > CFG.min_object_coverage
            # goal cameras are the generator's own, not the agent's (test_benchmark_v2)
            assert CFG.goal_hfov_deg[0] <= ig.hfov <= CFG.goal_hfov_deg[1]
            assert CFG.goal_camera_height_m[0] <= ig.position[1] <= CFG.goal_camera_height_m[1]
            assert ig.image_dimensions != (wc.height_px, wc.width_px)
            d = math.dist(np.array(ig.position)[[0, 2]], np.array(g.position)[[0, 2]])
            assert min(CFG.goal_ring_radii_m) - 1e-4 <= d <= max(CFG.goal_ring_radii_m) + 1e-4


def test_start_distances_recomputed(split):
    _, ds, specs = split
    seen = set()
    for e in ds.episodes:
        if e.scene_id in seen:
            continue
        seen.add(e.scene_id)
        gm = MAPS.get(e.scene_id) or GeodesicMap.from_scene(
            specs[e.scene_id], CFG.cell_m, CFG.agent_radius_m
        )
        vp = np.array([v.agent_state.position for v in ds.goal_of(e).view_points])
        d = gm.distance(gm.field_to(vp), e.start_position)
        assert d == pytest.approx(e.geodesic_distance, abs=1e-4)


@needs_miniworld
def test_goal_images_show_the_goal_instance():
    # the runtime path: MiniHouseWorld renders each episode's goal image from its camera
    ds = load_split(None, "ci")
    world = MiniHouseWorld(dataset=ds)
    try:
        for e in ds.episodes:
            obs = world.reset(e)
            ig = ds.goal_of(e).image_goals[e.goal_image_id]
            ids = obs.goal.instance_ids
            assert ids.shape == tuple(ig.image_dimensions)
            assert float(np.mean(ids == e.goal_object_id)) == pytest.approx(
                ig.frame_coverage, abs=0.01
            )
            # the start is reachable: the world's geodesic distance is the episode's d0
            assert world.geodesic_distance_to_goal() == pytest.approx(e.geodesic_distance, abs=1e-4)
    finally:
        world.close()


@needs_miniworld
def test_view_points_see_the_goal_instance():
    ds = load_split(None, "ci")
    world = MiniHouseWorld(dataset=ds)
    seen = []
    try:
        for key, g in ds.goals.items():
            scene = key.rsplit("_", 1)[0]
            for v in g.view_points[::15]:
                yaw = quaternion_to_yaw(v.agent_state.rotation)
                _, _, ids = world.render_agent_view(v.agent_state.position, yaw, scene_id=scene)
                seen.append(bool(np.any(ids == g.object_id)))
    finally:
        world.close()
    assert len(seen) > 50 and np.mean(seen) >= 0.95


@needs_miniworld
def test_regenerating_ci_reproduces_shipped_bytes(tmp_path):
    files = generate_split("ci", root=tmp_path / "episodes", scenes_folder=tmp_path / "scenes")
    shipped = split_path("ci").parent
    n = 0
    for f in files:
        if f.is_relative_to(tmp_path / "scenes"):
            ref = scenes_dir() / f.name
        else:
            ref = shipped / f.relative_to(tmp_path / "episodes")
        assert ref.read_bytes() == f.read_bytes(), ref
        n += 1
    assert n == 2 + 1 + 2  # two scene specs, the split file, two content files


def test_line_of_sight_and_iou_helpers():
    wall = np.array([[[1.0, -1.0], [1.0, 1.0]]])
    a = np.array([[0.0, 0.0], [0.0, 2.0], [2.0, 0.0]])
    assert line_of_sight(wall, a, np.array([2.0, 0.5])).tolist() == [False, True, True]
    # a 0.5 m cube 2 m straight ahead fills a centred square; camera looks along -z
    corners = np.array([[x, y, z] for x in (-0.25, 0.25) for y in (0.63, 1.13)
                        for z in (-2.25, -1.75)])  # fmt: skip
    f = WorldConfig().intrinsics()[0, 0]
    cam = np.array([0.0, 0.88, 0.0])
    iou = project_box_iou(cam, 0.0, corners, 160, 120, f)
    side = 2 * f * 0.25 / 1.75  # the near face spans this many pixels
    assert iou == pytest.approx(side * side / (80 * 60), rel=1e-6)
    assert project_box_iou(cam, math.pi, corners, 160, 120, f) == 0.0  # behind the camera


def test_load_scene_spec_unknown_names_scene(tmp_path):
    with pytest.raises(ValueError, match="nope"):
        load_scene("nope", tmp_path)


def test_topdown_plot():
    ds = load_split(None, "ci")
    e = ds.episodes[0]
    spec = load_scene(e.scene_id)
    traj = np.array([e.start_position, [e.start_position[0] + 0.25, 0.0, e.start_position[2]]])
    ax = plot_topdown(spec, e, ds.goal_of(e), trajectory=traj)
    assert ax.get_xlabel() == "x (m)" and ax.get_ylim()[0] > ax.get_ylim()[1]
    assert len(ax.patches) >= len(spec.objects)
    with pytest.raises(ValueError, match="trajectory"):
        plot_topdown(spec, trajectory=np.zeros(3), ax=ax)
    plt.close("all")


def test_cli_validate(capsys, tmp_path):
    assert main(["validate", "--split", "ci"]) == 0
    out = capsys.readouterr().out
    assert "every start and view point is navigable" in out and "12 episodes" in out
    assert main(["validate", "--split", "nope", "--root", str(tmp_path)]) == 1
    assert "split file not found" in capsys.readouterr().err
