"""The shared InstanceImageNav loader on hand-made files in habitat-lab's real format."""

from __future__ import annotations

import copy
import gzip
import json
import math

import numpy as np
import pytest

from t2nav.core.frames import heading_vector, quaternion_to_yaw, yaw_to_quaternion
from t2nav.worlds.episodes import (
    FormatError,
    load_split,
    save_split,
    scene_basename,
    split_path,
)

SCENE = "hm3d_v0.2/val/00800-TEEsavR23oF/TEEsavR23oF.basis.glb"


def _goal(oid=166, category="chair"):
    return {
        "position": [1.5, 0.4, -2.0],
        "radius": None,
        "object_id": oid,
        "object_name": f"{category}_{oid}",
        "object_name_id": None,
        "object_category": category,
        "room_id": None,
        "room_name": None,
        "view_points": [
            {
                "agent_state": {"position": [1.0, 0.0, -1.2], "rotation": [0, 0.0, 0, 1.0]},
                "iou": 0.4,
            },
            {
                "agent_state": {
                    "position": [2.2, 0.0, -2.0],
                    "rotation": [0, 0.7071068, 0, 0.7071068],
                },
                "iou": 0.2,
            },
        ],
        "image_goals": [
            {
                "position": [1.0, 0.88, -0.5],
                "rotation": [0.0, 0.0, 0.0, 1.0],
                "hfov": 79,
                "image_dimensions": [480, 640],
                "frame_coverage": 0.12,
                "object_coverage": 0.95,
            }
        ],
        "object_surface_area": 1.7,
    }


def _episode(eid="0", oid="166", category="chair"):
    return {
        "episode_id": eid,
        "scene_id": SCENE,
        "scene_dataset_config": "./data/scene_datasets/hm3d_v0.2/"
        "hm3d_annotated_basis.scene_dataset_config.json",
        "additional_obj_config_paths": [],
        "start_position": [4.0, 0.0, 3.0],
        "start_rotation": [0.0, 0.3826834, 0.0, 0.9238795],
        "info": {
            "geodesic_distance": 7.25,
            "euclidean_distance": 5.8,
            "closest_goal_object_id": 166,
        },
        "goals": [],
        "start_room": None,
        "shortest_paths": None,
        "object_category": category,
        "goal_object_id": oid,
        "goal_image_id": 0,
    }


def write_split(root, content, split="val", scene="TEEsavR23oF"):
    folder = root / split
    (folder / "content").mkdir(parents=True, exist_ok=True)
    with gzip.open(folder / f"{split}.json.gz", "wt") as fh:
        json.dump({"episodes": []}, fh)
    with gzip.open(folder / "content" / f"{scene}.json.gz", "wt") as fh:
        json.dump(content, fh)
    return folder / "content" / f"{scene}.json.gz"


def split_content():
    return {
        "episodes": [_episode("0"), _episode("1", oid=166)],
        "goals": {"TEEsavR23oF_166": _goal()},
    }


def test_loads_habitat_v3_style_file(tmp_path):
    write_split(tmp_path, split_content())
    ds = load_split(tmp_path, "val")
    assert len(ds.episodes) == 2
    ep = ds.episodes[0]
    assert ep.goal_key == "TEEsavR23oF_166"
    assert ep.goal_object_id == 166 and ep.goal_image_id == 0
    assert ep.geodesic_distance == pytest.approx(7.25)
    assert ep.start_yaw == pytest.approx(math.radians(45.0), abs=1e-6)
    g = ds.goal_of(ep)
    assert g.object_category == "chair" and len(g.view_points) == 2
    assert g.image_goals[0].image_dimensions == (480, 640)
    assert g.extra["object_surface_area"] == 1.7
    assert ep.extra["scene_dataset_config"].endswith(".json")


def test_round_trip_is_deterministic(tmp_path):
    write_split(tmp_path / "a", split_content())
    ds = load_split(tmp_path / "a", "val")
    save_split(ds, tmp_path / "b", "val")
    save_split(load_split(tmp_path / "b", "val"), tmp_path / "c", "val")
    for rel in ("val/val.json.gz", "val/content/TEEsavR23oF.json.gz"):
        assert (tmp_path / "b" / rel).read_bytes() == (tmp_path / "c" / rel).read_bytes()
    with gzip.open(tmp_path / "b/val/content/TEEsavR23oF.json.gz", "rt") as fh:
        back = json.load(fh)
    orig = split_content()
    vb = back["goals"]["TEEsavR23oF_166"]["view_points"][1]
    vo = orig["goals"]["TEEsavR23oF_166"]["view_points"][1]
    assert vb["agent_state"]["rotation"] == pytest.approx(vo["agent_state"]["rotation"], abs=1e-5)
    assert vb["agent_state"]["position"] == vo["agent_state"]["position"]
    assert back["episodes"][0]["info"] == orig["episodes"][0]["info"]
    assert (
        back["episodes"][0]["scene_dataset_config"] == orig["episodes"][0]["scene_dataset_config"]
    )
    # gzip header carries mtime 0
    assert (tmp_path / "b/val/val.json.gz").read_bytes()[4:8] == b"\0\0\0\0"


def _broken(mutate):
    c = split_content()
    mutate(c)
    return c


@pytest.mark.parametrize(
    ("mutate", "needles"),
    [
        (
            lambda c: c["episodes"][1].pop("start_rotation"),
            ["episode '1'", "'start_rotation'", "missing"],
        ),
        (
            lambda c: c["episodes"][0]["info"].pop("geodesic_distance"),
            ["episode '0'", "info.geodesic_distance", "missing"],
        ),
        (
            lambda c: c["episodes"][1].__setitem__("start_position", [1.0, "a", 2.0]),
            ["episode '1'", "start_position[1]", "number"],
        ),
        (
            lambda c: c["episodes"][0].__setitem__("goal_image_id", "0"),
            ["episode '0'", "goal_image_id"],
        ),
        (
            lambda c: c["episodes"][0].__setitem__("goal_image_id", 3),
            ["episode '0'", "goal_image_id", "index"],
        ),
        (
            lambda c: c["episodes"][1].__setitem__("goal_object_id", "99"),
            ["episode '1'", "goal_object_id", "TEEsavR23oF_99", "not found"],
        ),
        (
            lambda c: c["episodes"][0].__setitem__("start_rotation", [0, 0, 0, 2.0]),
            ["episode '0'", "start_rotation", "unit norm"],
        ),
        (
            lambda c: c["episodes"][0].__setitem__("object_category", "sofa"),
            ["episode '0'", "object_category"],
        ),
        (
            lambda c: c["goals"]["TEEsavR23oF_166"]["view_points"][1]["agent_state"].pop(
                "position"
            ),
            ["goal 'TEEsavR23oF_166'", "view_points[1].agent_state.position", "missing"],
        ),
        (
            lambda c: c["goals"]["TEEsavR23oF_166"]["image_goals"][0].__setitem__(
                "image_dimensions", [480]
            ),
            ["goal 'TEEsavR23oF_166'", "image_goals[0].image_dimensions"],
        ),
        (lambda c: c["goals"]["TEEsavR23oF_166"].__setitem__("object_id", 7), ["object_id", "key"]),
        (lambda c: c.pop("goals"), ["'goals'", "missing"]),
    ],
)
def test_invalid_files_name_file_episode_and_field(tmp_path, mutate, needles):
    path = write_split(tmp_path, _broken(mutate))
    with pytest.raises(FormatError) as info:
        load_split(tmp_path, "val")
    msg = str(info.value)
    assert str(path) in msg
    for n in needles:
        assert n in msg, (n, msg)
    assert isinstance(info.value, ValueError)


def test_non_navigable_start_is_rejected(tmp_path):
    path = write_split(tmp_path, split_content())

    def navigable(scene_id, xyz):
        assert scene_id == SCENE
        return not np.allclose(xyz, [4.0, 0.0, 3.0])

    with pytest.raises(FormatError) as info:
        load_split(tmp_path, "val", navigable=navigable)
    msg = str(info.value)
    assert str(path) in msg and "episode '0'" in msg and "'start_position'" in msg
    assert "not navigable" in msg
    load_split(tmp_path, "val", navigable=lambda s, x: True)


def test_non_navigable_view_point_is_rejected(tmp_path):
    write_split(tmp_path, split_content())
    with pytest.raises(FormatError, match=r"view_points\[1\]\.agent_state\.position"):
        load_split(tmp_path, "val", navigable=lambda s, x: x[0] < 2.0 or x[0] > 3.0)


def test_repeated_episode_id_is_rejected(tmp_path):
    c = split_content()
    c["episodes"][1]["episode_id"] = "0"
    write_split(tmp_path, c)
    with pytest.raises(FormatError, match="episode '0': field 'episode_id' repeats"):
        load_split(tmp_path, "val")


def test_missing_split_file(tmp_path):
    with pytest.raises(FormatError, match="split file not found"):
        load_split(tmp_path, "nope")


def test_quaternion_yaw_helpers():
    for yaw in np.linspace(-3.0, 3.0, 13):
        q = yaw_to_quaternion(yaw)
        assert quaternion_to_yaw(q) == pytest.approx(yaw, abs=1e-9)
        assert np.linalg.norm(q) == pytest.approx(1.0)
    # identity looks along -z; +90 deg about +y looks along -x
    assert np.allclose(heading_vector(0.0), [0, 0, -1])
    assert np.allclose(heading_vector(math.pi / 2), [-1, 0, 0])
    # a non-normalised quaternion gives the same heading
    assert quaternion_to_yaw([0, 2 * math.sin(0.3), 0, 2 * math.cos(0.3)]) == pytest.approx(0.6)
    with pytest.raises(ValueError, match="q"):
        quaternion_to_yaw([0, 0, 0, 0])


def test_scene_basename_and_split_path(tmp_path):
    assert scene_basename(SCENE) == "TEEsavR23oF"
    assert scene_basename("house_ci_000") == "house_ci_000"
    assert scene_basename("scenes/house_ci_000.json") == "house_ci_000"
    assert split_path("ci", tmp_path) == tmp_path / "ci"
    assert split_path("ci").name == "ci"
    assert split_path("ci").parent.name == "instance_imagenav"


def test_goal_of_unknown_key_names_episode(tmp_path):
    write_split(tmp_path, split_content())
    ds = load_split(tmp_path, "val")
    ep = copy.copy(ds.episodes[0])
    ep.goal_object_id = 5
    with pytest.raises(ValueError, match="episode '0'.*TEEsavR23oF_5"):
        ds.goal_of(ep)


def test_start_off_the_map_names_the_file_and_episode():
    """MiniHouseWorld.reset rejects a start off the free map, naming the content file and the
    episode (it used to surface as "start_distance_m must be finite and >= 0, got inf")."""
    import importlib.util
    from dataclasses import replace

    if importlib.util.find_spec("miniworld") is None:
        pytest.skip("needs MiniWorld: pip install miniworld")
    from t2nav.worlds.config import WorldConfig
    from t2nav.worlds.episodes import episode_origin
    from t2nav.worlds.minihouse import MiniHouseWorld

    ds = load_split(None, "ci")
    ep = ds.episodes[0]
    assert episode_origin(ep).endswith(f"ci/content/{ep.scene_id}.json.gz: episode '0'")
    stranger = replace(ep, episode_id="no-such-episode")
    assert episode_origin(stranger) == f"episode 'no-such-episode' of scene {ep.scene_id!r}"
    world = MiniHouseWorld(WorldConfig())
    try:
        for start in ((-50.0, 0.0, -50.0), (float(ep.start_position[0]) + 40.0, 0.0, 0.0)):
            bad = replace(ep, start_position=start)
            with pytest.raises(ValueError, match=r"ci/content/minihouse_\d+\.json\.gz: episode "
                               r"'0': field 'start_position' .* is not navigable"):  # fmt: skip
                world.reset(bad)
            assert world.episode_over
        world.reset(ep)  # a good episode still runs afterwards
        assert not world.episode_over
    finally:
        world.close()
