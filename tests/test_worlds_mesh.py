"""MeshWorld-specific checks on the exported ci houses.

The generic World behaviour (reset, forward, turns, collisions, depth range, goal image,
category table, episode end) is in tests/test_worlds_conformance.py. Here: agreement with
MiniHouseWorld (depth, ids, and the objects' colours that decide re-identification), the
mesh geodesic, the navigability error, and NavMap's sliding on hand-computed geometry.
"""

from __future__ import annotations

import importlib.util
import math
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("trimesh")
pytest.importorskip("moderngl")
if importlib.util.find_spec("miniworld") is None:  # the export reads MiniWorld's assets
    pytest.skip("needs MiniWorld: pip install miniworld", allow_module_level=True)

from t2nav.core.frames import quaternion_to_pitch, quaternion_to_yaw  # noqa: E402
from t2nav.worlds.config import WorldConfig  # noqa: E402
from t2nav.worlds.mesh.navmap import NavMap  # noqa: E402
from t2nav.worlds.mesh.world import MeshWorld  # noqa: E402


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    from t2nav.worlds.mesh.export import export_split

    out = tmp_path_factory.mktemp("mesh_world")
    export_split("ci", out)
    return out


@pytest.fixture(scope="module")
def world_ds(exported):
    cfg = WorldConfig(depth_min_m=0.1, depth_max_m=4.0, max_steps=40)
    world, ds = MeshWorld.from_split(exported / "instance_imagenav", "ci", config=cfg)
    yield world, ds
    world.close()


def test_depth_and_ids_match_minihouse(world_ds):
    from t2nav.worlds.minihouse import MiniHouseWorld

    world, ds = world_ds
    mini = MiniHouseWorld(config=world.config)
    try:
        for ep in ds.episodes[::4]:
            world.reset(ep)
            g = world.goal.image_goals[ep.goal_image_id]
            yaw = world.agent_yaw()
            cam = world.agent_position() + [0.0, 0.88, 0.0]
            sid = ep.scene_id.split("/")[-1][:-4]
            for pos, rot in ((cam, yaw), (g.position, g.rotation)):
                _, d1, i1 = world.render_view(pos, rot)
                y2 = rot if np.ndim(rot) == 0 else quaternion_to_yaw(rot)
                p2 = 0.0 if np.ndim(rot) == 0 else quaternion_to_pitch(rot)  # goal cameras pitch
                _, d2, i2 = mini.render_view(pos, y2, scene_id=sid, pitch_rad=p2)
                assert np.median(np.abs(d1 - d2)) < 1e-3
                assert np.mean(i1 == i2) > 0.99
    finally:
        mini.close()


def test_goal_objects_look_as_in_minihouse(world_ds):
    """The goal object's pixels in the goal image match MiniWorld's (within 0.2 levels here).

    Regression: the export once baked face-normal lighting, so small-scale meshes (trees at
    scale 0.03) came out dark while MiniWorld, which scales them with ``glScalef`` and never
    renormalises normals, draws them bright; the goal and a same-mesh distractor then looked
    alike and the agent stopped at the distractor (ci episodes 1 and 3). Textured meshes
    (barrel, desk, chair) were then off by 4-12 levels until the export kept their UVs.
    """
    from t2nav.worlds.minihouse import MiniHouseWorld

    world, ds = world_ds
    mini = MiniHouseWorld(config=world.config)
    try:
        for ep in ds.episodes:
            world.reset(ep)
            g = world.goal.image_goals[ep.goal_image_id]
            rgb1, _, ids1 = world.render_view(g.position, g.rotation, g.hfov, g.image_dimensions)
            sid = ep.scene_id.split("/")[-1][:-4]
            yaw, pitch = quaternion_to_yaw(g.rotation), quaternion_to_pitch(g.rotation)
            rgb2, _, _ = mini.render_view(
                g.position, yaw, g.hfov, g.image_dimensions, scene_id=sid, pitch_rad=pitch
            )
            obj = ids1 == ep.goal_object_id
            diff = np.abs(rgb1[obj].astype(int) - rgb2[obj]).mean(axis=0)
            assert np.all(diff < 2.0), (ep.episode_id, diff)  # 93 before the fix
    finally:
        mini.close()


def test_geodesic_close_to_the_episode_distance(world_ds):
    world, ds = world_ds
    world.reset(ds.episodes[1])
    assert world.geodesic_distance_to_goal() == pytest.approx(ds.episodes[1].geodesic_distance,
                                                              rel=0.03)  # fmt: skip


def test_start_not_navigable_in_reset(world_ds):
    world, ds = world_ds
    bad = replace(ds.episodes[0], start_position=(-3.0, 0.0, -3.0))
    with pytest.raises(ValueError, match=r"content/minihouse_1000\.json\.gz: episode '0'.*navig"):
        world.reset(bad)


def _room(tmp=None):
    """Triangles of a 4 x 4 m floor with a wall along x = 2 (hand-computed geometry)."""
    floor = np.array([[[0, 0, 0], [0, 0, 4], [4, 0, 4]], [[0, 0, 0], [4, 0, 4], [4, 0, 0]]])
    wall = np.array([[[2, 0, 0], [2, 2, 0], [2, 2, 4]], [[2, 0, 0], [2, 2, 4], [2, 0, 4]]])
    return np.concatenate([floor, wall]).astype(float)


def test_navmap_slides_along_wall():
    nav = NavMap(_room(), 0.0, agent_radius_m=0.1, cell_m=0.02)
    c = float(nav.clearance(np.array([1.5, 2.0])))
    assert 0.5 - 0.02 - 1e-9 <= c <= 0.5 + 1e-9  # a raster: short by at most one cell
    assert nav.navigable(np.array([1.85, 2.0])) and not nav.navigable(np.array([1.95, 2.0]))
    p, d = np.array([1.8, 2.0]), 0.25 * np.array([math.sqrt(0.5), math.sqrt(0.5)])
    end, hit = nav.move(p, d, allow_sliding=True)
    assert hit and end[0] == pytest.approx(1.9, abs=0.03)  # stopped at the wall (x)
    assert end[1] == pytest.approx(2.0 + d[1], abs=0.01)  # kept the along-wall part (z)
    end2, hit2 = nav.move(p, d, allow_sliding=False)
    assert hit2 and end2[1] < end[1] - 0.05  # stopped at contact, no slide
    assert (end2 - p)[0] == pytest.approx((end2 - p)[1])  # along the move's own direction
    end3, hit3 = nav.move(p, np.array([0.0, 0.25]))
    assert not hit3 and np.allclose(end3, [1.8, 2.25])


def test_evaluate_hm3d_world_mesh_on_exported_files(exported, tmp_path, capsys):
    """``t2nav evaluate --dataset hm3d --world mesh`` runs MeshWorld on HM3D-format files."""
    import json

    from t2nav.evaluation.cli.evaluate import main as evaluate_main
    from t2nav.evaluation.runs.job import build_job
    from t2nav.worlds.config import UNIGOAL

    root, scenes = str(exported / "instance_imagenav"), str(exported)
    job = build_job("full", "hm3d", "ci", episodes_root=root, scenes_dir=scenes, world="mesh")
    assert job.world_config == UNIGOAL and job.split == "hm3d-mesh/ci"  # reproduce's profile
    kw = {"episodes_root": root, "scenes_dir": scenes, "world": "mesh", "profile": "habitat"}
    with pytest.raises(
        ValueError, match="--set navigator.inflate_m=0.18"
    ):  # the planner's own rule
        build_job("full", "hm3d", "ci", **kw)
    hab = build_job("full", "hm3d", "ci", agent_overrides={"navigator.inflate_m": "0.18"}, **kw)
    assert hab.world_config.agent_radius_m == 0.18 and hab.agent_config.navigator.inflate_m == 0.18
    out = tmp_path / "mesh.jsonl"
    args = ["--dataset", "hm3d", "--world", "mesh", "--profile", "embedded", "--split", "ci",
            "--config", "baseline", "--limit", "2", "--max-steps", "30", "--episodes-root", root,
            "--scenes-dir", scenes, "--out", str(out), "--no-progress"]  # fmt: skip
    assert evaluate_main(args) == 0, capsys.readouterr().err
    lines = [json.loads(x) for x in out.read_text().splitlines()]
    assert len(lines) == 2 and {ln["split"] for ln in lines} == {"hm3d-mesh/ci"}
    assert evaluate_main(["--split", "ci", "--config", "baseline", "--world", "mesh"]) == 2
    assert "--world and --profile apply to --dataset hm3d" in capsys.readouterr().err
