"""``t2nav worlds export``: HM3D-layout GLB + semantic files of the ci houses, and bad input."""

from __future__ import annotations

import gzip
import importlib.util
import json

import numpy as np
import pytest

pytest.importorskip("trimesh")
if importlib.util.find_spec("miniworld") is None:  # its OBJ meshes and textures are exported
    pytest.skip("needs MiniWorld: pip install miniworld", allow_module_level=True)

from t2nav.worlds.episodes import load_split  # noqa: E402
from t2nav.worlds.mesh.loader import load_semantic, load_visual, semantic_paths  # noqa: E402
from t2nav.worlds.mesh.semantic import id_color, read_semantic_txt  # noqa: E402
from t2nav.worlds.scene import load_scene  # noqa: E402


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    from t2nav.worlds.cli.worlds import main

    d = tmp_path_factory.mktemp("mesh_export")
    assert main(["export", "--split", "ci", "--out", str(d)]) == 0  # exports, then validates
    return d


def test_layout_and_episodes(out):
    ds = load_split(out / "instance_imagenav", "ci")
    shipped = load_split(None, "ci")
    assert len(ds.episodes) == len(shipped.episodes) == 12
    assert ds.goals.keys() == shipped.goals.keys()
    for e, s in zip(ds.episodes, shipped.episodes):
        spec = load_scene(s.scene_id)
        folder = f"{spec.seed:05d}-{spec.scene_id}"
        assert e.scene_id == f"ci/{folder}/{spec.scene_id}.glb"
        assert e.start_position == s.start_position and e.goal_key == s.goal_key
        for suffix in (".glb", ".semantic.glb", ".semantic.txt"):
            assert (out / "ci" / folder / f"{spec.scene_id}{suffix}").is_file()


def test_semantic_ids_match_scene_objects(out):
    for scene in ("minihouse_1000", "minihouse_1001"):
        spec = load_scene(scene)
        glb = next((out / "ci").glob(f"*-{scene}/{scene}.glb"))
        sem_glb, sem_txt = semantic_paths(glb)
        lines = sem_txt.read_text().splitlines()
        assert lines[0] == "HM3D Semantic Annotations"
        objs = read_semantic_txt(sem_txt)
        assert {i: (o.category, o.region) for i, o in objs.items()} == {
            o["id"]: (o["category"], o["room"]) for o in spec.objects
        }
        assert all(o.color == id_color(i) for i, o in objs.items())
        sem = load_semantic(sem_glb, sem_txt)
        assert set(np.unique(sem.face_ids)) == {0} | set(objs)
        parts = load_visual(glb)
        assert any(p.texture is not None for p in parts)  # rooms are textured
        n_vis = sum(len(p.tris) for p in parts)
        assert n_vis == len(sem.tris)  # the semantic mesh is the visual geometry


def test_id_colors_distinct():
    cols = {id_color(i) for i in range(1, 5001)}
    assert len(cols) == 5000 and (0, 0, 0) not in cols
    with pytest.raises(ValueError, match="object_id"):
        id_color(0)


def test_semantic_txt_errors(tmp_path):
    p = tmp_path / "x.semantic.txt"
    p.write_text('HM3D Semantic Annotations\n1,FF0000,"chair",0\n2,00FF00,chair,1\n')
    with pytest.raises(ValueError, match=r"x\.semantic\.txt: line 3: .*2,00FF00,chair,1"):
        read_semantic_txt(p)
    p.write_text('HM3D Semantic Annotations\n1,FF0000,"chair",0\n1,00FF00,"sofa",1\n')
    with pytest.raises(ValueError, match="line 3: .*repeats"):
        read_semantic_txt(p)
    p.write_text('1,FF0000,"chair",0\n')
    with pytest.raises(ValueError, match="line 1: expected header"):
        read_semantic_txt(p)
    p.write_text('HM3D Semantic Annotations\n1,FF0000,"kitchen cabinet, lower",-1\n')
    assert read_semantic_txt(p)[1].category == "kitchen cabinet, lower"


def test_glb_without_colours_or_semantic(tmp_path, out):
    import trimesh

    bare = tmp_path / "bare.glb"
    bare.write_bytes(trimesh.creation.box().export(file_type="glb"))
    with pytest.raises(ValueError, match=r"bare\.glb: scene GLB has no textures and no vertex"):
        load_visual(bare)
    (tmp_path / "junk.glb").write_bytes(b"not a glb")
    with pytest.raises(ValueError, match=r"junk\.glb: cannot read"):
        load_visual(tmp_path / "junk.glb")
    from t2nav.worlds.mesh.world import MeshWorld

    glb = next((out / "ci").glob("*-minihouse_1000/minihouse_1000.glb"))
    lonely = tmp_path / "lonely" / "minihouse_1000.glb"
    lonely.parent.mkdir()
    lonely.write_bytes(glb.read_bytes())
    with pytest.raises(ValueError, match=r"minihouse_1000\.glb: scene GLB has no semantic"):
        MeshWorld(scenes_dir=lonely.parent).navigable("minihouse_1000.glb", [0.0, 0.0, 0.0])


def test_start_not_navigable_names_file_and_episode(tmp_path, out):
    from t2nav.worlds.mesh.world import MeshWorld

    src = out / "instance_imagenav" / "ci"
    dst = tmp_path / "eps" / "ci"
    (dst / "content").mkdir(parents=True)
    (dst / "ci.json.gz").write_bytes((src / "ci.json.gz").read_bytes())
    name = "minihouse_1000.json.gz"
    with gzip.open(src / "content" / name, "rt") as fh:
        data = json.load(fh)
    data["episodes"][1]["start_position"] = [-5.0, 0.0, -5.0]  # outside the house
    with gzip.open(dst / "content" / name, "wt") as fh:
        json.dump(data, fh)
    bad_id = data["episodes"][1]["episode_id"]
    with pytest.raises(ValueError, match=rf"content/{name}: episode '{bad_id}'.*not navigable"):
        MeshWorld.from_split(tmp_path / "eps", "ci", scenes_dir=out)
