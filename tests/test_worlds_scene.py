"""Scene specs and the house generator (numpy/scipy only, no rendering)."""

from __future__ import annotations

import importlib.util
import itertools
import json
import math
import os

import numpy as np
import pytest
from scipy import ndimage

from t2nav.worlds.scene import (
    CATEGORIES,
    DESK_SURFACE_Y,
    MESH_EXTENTS,
    SceneSpec,
    generate_scene,
    load_scene,
)

SEEDS = (0, 3, 11)


def box(oid, x, z, sx=0.5, sy=0.5, sz=0.5, yaw=0.0, color="red", room=0):
    return dict(
        id=oid, category="box", kind="box", mesh=None, position=[x, 0.0, z], yaw_rad=yaw,
        size=[sx, sy, sz], scale=1.0, footprint=[-sx / 2, sx / 2, -sz / 2, sz / 2],
        color=color, rgb=[1.0, 0.25, 0.2], room=room, support=None,
    )  # fmt: skip


def two_rooms(door=True, objects=()):
    rooms = [
        dict(id=0, name="a", min_x=0.0, max_x=2.0, min_z=0.0, max_z=1.0,
             wall_tex="drywall_1", floor_tex="wood_1", ceil_tex="white_1"),
        dict(id=1, name="b", min_x=2.0, max_x=4.0, min_z=0.0, max_z=1.0,
             wall_tex="stucco_1", floor_tex="marble_1", ceil_tex="white_1"),
    ]  # fmt: skip
    doors = [dict(room_a=0, room_b=1, axis="z", at=2.0, min=0.2, max=0.8)] if door else []
    return SceneSpec(scene_id="two", rooms=rooms, doors=doors, objects=list(objects))


@pytest.fixture(scope="module")
def houses():
    return {s: generate_scene(s) for s in SEEDS}


def test_free_space_grid_convention_hand_counted():
    spec = two_rooms(door=False)
    spec.rooms = spec.rooms[:1]
    free, origin, cell = spec.free_space(cell_m=0.05, agent_radius_m=0.10)
    assert free.shape == (20, 40) and cell == 0.05
    np.testing.assert_allclose(origin, [0.0, 0.0])
    # centres 0.025 + 0.05 k; free iff 0.1 <= x <= 1.9 and 0.1 <= z <= 0.9
    assert free.sum() == 36 * 16
    rows, cols = np.nonzero(free)
    assert rows.min() == 2 and rows.max() == 17 and cols.min() == 2 and cols.max() == 37
    centre = origin + (np.array([cols.min(), rows.min()]) + 0.5) * cell
    np.testing.assert_allclose(centre, [0.125, 0.125])


def test_door_connects_rooms_and_wall_separates_them():
    for door, n_expected in ((True, 1), (False, 2)):
        free, _, _ = two_rooms(door=door).free_space()
        _, n = ndimage.label(free)
        assert n == n_expected


def test_wall_segments_cut_by_door():
    segs = two_rooms().wall_segments()
    at_wall = [s for s in segs if np.allclose(s[:, 0], 2.0)]
    spans = sorted(tuple(sorted(s[:, 1])) for s in at_wall)
    # each room cuts its copy of the shared wall: [0, 0.2] and [0.8, 1.0] twice
    assert spans == [(0.0, 0.2), (0.0, 0.2), (0.8, 1.0), (0.8, 1.0)]


def test_object_footprint_blocks_cells_and_collides():
    spec = two_rooms(objects=[box(1, 1.0, 0.5, sx=0.4, sz=0.2, yaw=math.pi / 2)])
    # rotated by 90 deg: the box spans x in [0.9, 1.1], z in [0.3, 0.7]
    assert spec.collides((1.0, 0.5), 0.1)
    assert spec.collides((1.19, 0.5), 0.1) and not spec.collides((1.21, 0.5), 0.1)
    assert spec.collides((1.0, 0.79), 0.1) and not spec.collides((1.0, 0.81), 0.1)
    np.testing.assert_allclose(spec.object_distance(np.array([1.3, 0.5]), spec.objects[0]), 0.2)
    np.testing.assert_allclose(spec.object_distance(np.array([1.0, 0.9]), spec.objects[0]), 0.2)
    assert spec.navigable([3.0, 0.0, 0.5], 0.1)  # open floor in room b
    assert not spec.navigable([5.0, 0.0, 0.5])  # outside the house


def test_generate_is_deterministic_and_round_trips(tmp_path, houses):
    a = houses[3]
    b = generate_scene(3)
    assert a.to_dict() == b.to_dict()
    assert generate_scene(4).to_dict() != a.to_dict()
    path = a.save(tmp_path / f"{a.scene_id}.json")
    c = SceneSpec.load(path)
    assert c.to_dict() == a.to_dict()
    assert load_scene(a.scene_id, tmp_path).to_dict() == a.to_dict()
    assert load_scene(f"some/dir/{a.scene_id}.json", tmp_path).scene_id == a.scene_id
    with pytest.raises(ValueError, match="no scene spec"):
        load_scene("missing", tmp_path)


def test_rooms_tile_house_with_own_textures(houses):
    for spec in houses.values():
        assert 3 <= len(spec.rooms) <= 8
        x0, x1, z0, z1 = spec.bounds()
        areas = [(r["max_x"] - r["min_x"]) * (r["max_z"] - r["min_z"]) for r in spec.rooms]
        assert math.isclose(sum(areas), (x1 - x0) * (z1 - z0), rel_tol=1e-9)
        for r in spec.rooms:
            assert min(r["max_x"] - r["min_x"], r["max_z"] - r["min_z"]) >= 2.4 - 1e-9
            assert r["wall_tex"] != r["floor_tex"]
        assert len({r["wall_tex"] for r in spec.rooms}) == len(spec.rooms)
        assert len({r["floor_tex"] for r in spec.rooms}) == len(spec.rooms)
        for ra, rb in itertools.combinations(spec.rooms, 2):
            ox = min(ra["max_x"], rb["max_x"]) - max(ra["min_x"], rb["min_x"])
            oz = min(ra["max_z"], rb["max_z"]) - max(ra["min_z"], rb["min_z"])
            assert ox <= 1e-9 or oz <= 1e-9  # no overlap


def test_doors_on_shared_walls_and_house_connected(houses):
    for spec in houses.values():
        rooms = {r["id"]: r for r in spec.rooms}
        for d in spec.doors:
            a, b = rooms[d["room_a"]], rooms[d["room_b"]]
            lo, hi = ("min_z", "max_z") if d["axis"] == "z" else ("min_x", "max_x")
            wall = ("min_x", "max_x") if d["axis"] == "z" else ("min_z", "max_z")
            assert d["at"] in (a[wall[0]], a[wall[1]]) and d["at"] in (b[wall[0]], b[wall[1]])
            assert max(a[lo], b[lo]) <= d["min"] < d["max"] <= min(a[hi], b[hi])
            assert 0.9 - 1e-9 <= d["max"] - d["min"] <= 1.1 + 1e-9
        free, origin, cell = spec.free_space()
        lab, _ = ndimage.label(free)
        comps = set()
        for d in spec.doors:  # both sides of every door in one component
            mid = 0.5 * (d["min"] + d["max"])
            for off in (-0.4, 0.4):
                xz = (d["at"] + off, mid) if d["axis"] == "z" else (mid, d["at"] + off)
                rc = ((np.array(xz) - origin) / cell).astype(int)[::-1]
                comps.add(int(lab[rc[0], rc[1]]))
        assert len(comps) == 1 and 0 not in comps
        main = lab == comps.pop()
        xs = origin[0] + (np.arange(free.shape[1]) + 0.5) * cell
        zs = origin[1] + (np.arange(free.shape[0]) + 0.5) * cell
        cells = np.stack(np.meshgrid(xs, zs), -1)
        for o in spec.objects:  # every object has a reachable cell within 1 m
            assert (main & (spec.object_distance(cells, o) < 1.0)).any(), o["id"]


def test_objects_do_not_overlap_and_stay_in_rooms(houses):
    for spec in houses.values():
        rooms = {r["id"]: r for r in spec.rooms}
        floor = [o for o in spec.objects if o["support"] is None]
        ids = [o["id"] for o in spec.objects]
        assert ids == list(range(1, len(ids) + 1))
        for o in floor:
            r = rooms[o["room"]]
            c, s = math.cos(o["yaw_rad"]), math.sin(o["yaw_rad"])
            x0, x1, z0, z1 = o["footprint"]
            for lx, lz in itertools.product((x0, x1), (z0, z1)):
                wx, wz = o["position"][0] + c * lx + s * lz, o["position"][2] - s * lx + c * lz
                assert r["min_x"] < wx < r["max_x"] and r["min_z"] < wz < r["max_z"]
        for a, b in itertools.combinations(floor, 2):
            # distance between two convex footprints: min over a's boundary samples
            x0, x1, z0, z1 = a["footprint"]
            t = np.linspace(0, 1, 21)
            loc = np.concatenate([
                np.stack([x0 + t * (x1 - x0), np.full_like(t, z0)], 1),
                np.stack([x0 + t * (x1 - x0), np.full_like(t, z1)], 1),
                np.stack([np.full_like(t, x0), z0 + t * (z1 - z0)], 1),
                np.stack([np.full_like(t, x1), z0 + t * (z1 - z0)], 1),
                [[0.5 * (x0 + x1), 0.5 * (z0 + z1)]],
            ])  # fmt: skip
            c, s = math.cos(a["yaw_rad"]), math.sin(a["yaw_rad"])
            w = np.stack([a["position"][0] + c * loc[:, 0] + s * loc[:, 1],
                          a["position"][2] - s * loc[:, 0] + c * loc[:, 1]], 1)  # fmt: skip
            assert spec.object_distance(w, b).min() > 0.15, (a["id"], b["id"])
        for o in spec.objects:
            if o["support"] is not None:
                desk = spec.object(o["support"])
                assert desk["category"] == "table"
                assert o["position"][1] == pytest.approx(DESK_SURFACE_Y * desk["scale"], abs=1e-4)
                assert 0.69 < o["position"][1] < 0.81
                assert spec.object_distance(np.array(o["position"])[[0, 2]], desk) == 0.0


def test_several_instances_per_category_differ(houses):
    """Same-category instances differ in colour or size, except twins (same mesh, colour and
    size), of which every house has at least one pair."""
    for spec in houses.values():
        multi = {c: ids for c, ids in spec.categories().items() if len(ids) >= 2}
        assert len(multi) >= 2
        n_twins = 0
        for ids in multi.values():
            objs = [spec.object(i) for i in ids]
            for k, a in enumerate(objs):
                for b in objs[k + 1 :]:
                    if (a["color"], a["size"]) == (b["color"], b["size"]):
                        assert a["mesh"] == b["mesh"] and a["rgb"] == b["rgb"]
                        n_twins += 1
                    else:
                        assert (a["color"], round(a["size"][1], 2)) != (
                            b["color"],
                            round(b["size"][1], 2),
                        )
        assert n_twins >= 1
        assert set(spec.categories()) <= set(CATEGORIES)


def test_scale_is_habitat_like(houses):
    for spec in houses.values():
        for o in spec.objects:
            lo, hi = CATEGORIES[o["category"]]["h"]
            assert lo - 1e-3 <= o["size"][1] <= hi + 1e-3
        chairs = [o for o in spec.objects if o["category"] == "chair"]
        for c in chairs:
            assert 0.3 < c["size"][0] < 0.8
    assert spec.wall_height_m == pytest.approx(2.7)


def test_validation_errors_name_field(houses):
    d = houses[0].to_dict()
    del d["objects"][0]["footprint"]
    with pytest.raises(ValueError, match=r"objects\[0\].*footprint"):
        SceneSpec.from_dict(d, source="x.json")
    d = houses[0].to_dict()
    d["objects"][1]["id"] = d["objects"][0]["id"]
    with pytest.raises(ValueError, match="unique"):
        SceneSpec.from_dict(d)
    with pytest.raises(ValueError, match="n_rooms"):
        generate_scene(0, n_rooms=9)
    for n in (3, 8):
        assert len(generate_scene(5, n_rooms=n).rooms) == n


def test_mesh_extent_table_matches_miniworld_files():
    spec = importlib.util.find_spec("miniworld")
    if spec is None:
        pytest.skip("miniworld not installed (pip install miniworld)")
    folder = os.path.join(spec.submodule_search_locations[0], "meshes")
    for name, ext in MESH_EXTENTS.items():
        verts, faces = [], []
        with open(os.path.join(folder, name + ".obj")) as fh:
            for line in fh:
                t = line.split()
                if t and t[0] == "v":
                    verts.append([float(x) for x in t[1:4]])
                elif t and t[0] == "f":
                    faces.append([int(x.split("/")[0]) - 1 for x in t[1:]])
        lv = np.array(verts)[np.array(faces)]
        mn, mx = lv.min(0).min(0), lv.max(0).min(0)  # as MiniWorld's ObjMesh centres
        lv[..., 1] -= mn[1]
        lv[..., [0, 2]] -= 0.5 * (mn + mx)[[0, 2]]
        a, b = lv.min(0).min(0), lv.max(0).max(0)
        np.testing.assert_allclose([a[0], b[0], b[1], a[2], b[2]], ext, atol=1e-3)


def test_validation_checks_every_field_and_names_the_file(houses, tmp_path):
    """A bad value fails naming the file, the item and the field, before any geometry."""
    cases = [
        (("objects", 3, "position"), [float("nan"), 0.0, 1.0], r"objects\[3\]: field 'position' "
         r"must hold 3 finite numbers, got \[nan, 0\.0, 1\.0\]"),
        (("objects", 0, "size"), [0.5, -1.0, 0.5], r"objects\[0\]: field 'size' must hold 3 "
         r"finite numbers > 0"),
        (("objects", 1, "yaw_rad"), float("inf"), r"objects\[1\]: field 'yaw_rad' must be a "
         r"finite number, got inf"),
        (("objects", 2, "footprint"), [0.2, -0.2, -0.1, 0.1], r"objects\[2\]: field 'footprint' "
         r"is empty"),
        (("objects", 0, "category"), "", r"objects\[0\]: field 'category' must be a non-empty"),
        (("objects", 0, "room"), 99, r"objects\[0\]: field 'room' = 99 is not a room id"),
        (("rooms", 1, "min_x"), "1.0", r"rooms\[1\]: field 'min_x' must be a finite number, "
         r"got '1\.0'"),
        (("doors", 0, "at"), float("nan"), r"doors\[0\]: field 'at' must be a finite number"),
        (("doors", 0, "room_b"), 42, r"doors\[0\]: field 'room_b' = 42 is not a room id"),
    ]  # fmt: skip
    for (group, i, key), value, pattern in cases:
        d = houses[0].to_dict()
        d[group][i][key] = value
        path = tmp_path / "bad.json"
        path.write_text(json.dumps(d))  # json writes NaN / Infinity, and reads them back
        with pytest.raises(ValueError, match=rf"bad\.json: {pattern}"):
            SceneSpec.load(path)
    d = houses[0].to_dict()
    d["wall_height_m"] = float("nan")
    with pytest.raises(ValueError, match=r"x\.json: field 'wall_height_m' must be a finite"):
        SceneSpec.from_dict(d, source="x.json")
