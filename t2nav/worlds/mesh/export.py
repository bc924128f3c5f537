"""Export the embedded houses as HM3D-style files: textured GLB, semantic GLB, semantic.txt.

Layout written by :func:`export_split` (HM3D's, under ``out`` = habitat's
``data/scene_datasets/hm3d``, and habitat-lab's InstanceImageNav episode layout)::

    <out>/<split>/<NNNNN>-<scene>/<scene>.glb            textured visual mesh
    <out>/<split>/<NNNNN>-<scene>/<scene>.semantic.glb   faces painted with instance colours
    <out>/<split>/<NNNNN>-<scene>/<scene>.semantic.txt   HM3D-Semantics table (semantic.py)
    <out>/instance_imagenav/<split>/<split>.json.gz      InstanceImageNav v3 episodes, with
    <out>/instance_imagenav/<split>/content/<scene>.json.gz   scene_id rewritten HM3D-style
                                                        to "<split>/<NNNNN>-<scene>/<scene>.glb"

``NNNNN`` is the house's generator seed (five digits, as HM3D numbers its scenes).

Geometry (the same as :mod:`t2nav.worlds.minihouse.render` draws, in metres, y up)
-----------------------------------------------------------------------------------
- Rooms: floor and ceiling quads and inward-facing wall quads (door openings cut out, lintels
  above them), textured with the room's MiniWorld textures and MiniWorld's texture scale
  (512 px per metre, repeating). One glTF mesh per texture.
- Objects: MiniWorld's OBJ meshes (:func:`t2nav.worlds.mesh.objmesh.load_obj`) scaled, turned
  and placed as the spec says, box primitives (beds, couches, TVs, boxes:
  :func:`t2nav.worlds.scene.object_parts`) as six quads per part; per-vertex colours
  (``COLOR_0``) = the lighting of grey-scale material colour x spec colour (``_object_tris``,
  as the MiniWorld renderer draws them), modulated by the OBJ's texture in grey scale through
  its UVs (one glTF mesh per object and texture).
- Room lighting is baked into the vertex colours (the renderer draws unlit, as habitat draws HM3D):
  MiniWorld's light, ``shade = min(1, 0.75 + 0.5 max(0, n . l))`` with
  ``l`` the normalised :data:`~t2nav.worlds.scene.lighting.LIGHT_DIRECTION` (ambient 0.2 +
  0.55, diffuse 0.5).
- Semantic mesh: every face of the visual mesh, painted black (id 0: walls, floor, ceiling)
  or with :func:`~t2nav.worlds.mesh.semantic.id_color` of its object; ``region`` = room id.

Introduced in notebook 05.
"""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path

import numpy as np

from t2nav.worlds.episodes import Dataset, load_split, save_split, scene_basename
from t2nav.worlds.mesh.objmesh import load_obj, mesh_dir, texture_image
from t2nav.worlds.mesh.semantic import SemanticObject, id_color, write_semantic_txt
from t2nav.worlds.scene import load_scene, object_parts
from t2nav.worlds.scene.lighting import LIGHT_DIRECTION, LUMA_WEIGHTS, OBJECT_GAIN

__all__ = ["export_scene", "export_split", "scene_folder_name"]

TEX_DENSITY = 512.0  # MiniWorld: texture pixels per metre
LUMA = np.array(LUMA_WEIGHTS)
_LIGHT = np.array(LIGHT_DIRECTION) / np.linalg.norm(LIGHT_DIRECTION)


def _shade(normals: np.ndarray) -> np.ndarray:
    return np.minimum(1.0, 0.75 + 0.5 * np.maximum(0.0, normals @ _LIGHT))


def scene_folder_name(spec) -> str:
    """HM3D-style folder ``<NNNNN>-<scene>`` of a spec (``NNNNN`` = seed, 0 if none).

    Introduced in notebook 05.
    """
    return f"{max(int(spec.seed), 0):05d}-{spec.scene_id}"


def _quad(p0, p1, p2, p3, normal):
    """Two triangles (2, 3, 3) of the quad p0..p3, wound counter-clockwise about ``normal``."""
    q = np.array([p0, p1, p2, p3], dtype=float)
    tris = np.array([[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
    n = np.cross(q[1] - q[0], q[2] - q[0])
    if n @ np.asarray(normal, dtype=float) < 0:
        tris = tris[:, ::-1]
    return tris


def _room_surfaces(spec):
    """(texture, tris (2, 3, 3), uv (2, 3, 2), normal (3,)) per room quad."""
    h, hd = float(spec.wall_height_m), float(spec.door_height_m)
    out = []
    for r in spec.rooms:
        x0, x1, z0, z1 = r["min_x"], r["max_x"], r["min_z"], r["max_z"]
        ceil = r.get("ceil_tex", "ceiling_tiles_1")
        for tex, y, n in ((r["floor_tex"], 0.0, (0, 1, 0)), (ceil, h, (0, -1, 0))):
            tris = _quad((x0, y, z0), (x1, y, z0), (x1, y, z1), (x0, y, z1), n)
            out.append((tex, tris, tris[..., [0, 2]], np.array(n, dtype=float)))
        # (axis the wall runs along, fixed coordinate, lo, hi, inward normal)
        for axis, at, lo, hi, n in (
            ("z", x0, z0, z1, (1, 0, 0)),
            ("z", x1, z0, z1, (-1, 0, 0)),
            ("x", z0, x0, x1, (0, 0, 1)),
            ("x", z1, x0, x1, (0, 0, -1)),
        ):
            cuts = sorted(
                (d["min"], d["max"])
                for d in spec.doors
                if d["axis"] == axis
                and abs(d["at"] - at) < 1e-6
                and r["id"] in (d["room_a"], d["room_b"])
            )
            pieces, cur = [], lo
            for a, b in cuts:
                if a > cur:
                    pieces.append((cur, a, 0.0))
                pieces.append((max(a, cur), b, hd))  # lintel above the opening
                cur = max(cur, b)
            if hi > cur:
                pieces.append((cur, hi, 0.0))
            for a, b, ylo in pieces:
                if axis == "z":
                    c = [(at, ylo, a), (at, ylo, b), (at, h, b), (at, h, a)]
                else:
                    c = [(a, ylo, at), (b, ylo, at), (b, h, at), (a, h, at)]
                tris = _quad(*c, n)
                along = tris[..., 2] if axis == "z" else tris[..., 0]
                out.append(
                    (
                        r["wall_tex"],
                        tris,
                        np.stack([along, tris[..., 1]], -1),
                        np.array(n, dtype=float),
                    )
                )
    return out


def _box_tris(x0, x1, y0, y1, z0, z1):
    """Triangles (12, 3, 3) and vertex normals (12, 3, 3) of an axis-aligned box."""
    box, nrm = [], []
    for n, q in (
        ((0, 1, 0), [(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)]),
        ((0, -1, 0), [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)]),
        ((1, 0, 0), [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)]),
        ((-1, 0, 0), [(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)]),
        ((0, 0, 1), [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]),
        ((0, 0, -1), [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)]),
    ):
        box.append(_quad(*q, n))
        nrm.append(np.tile(np.asarray(n, dtype=float), (2, 3, 1)))
    return np.concatenate(box), np.concatenate(nrm)


def _object_tris(o):
    """One object's world triangles (F, 3, 3), lit vertex colours (F, 3, 3) in [0, 1], UVs
    (F, 3, 2) and per-face texture files (list of str or None).

    As :mod:`t2nav.worlds.minihouse.render` draws objects (scene version 2): material colour
    ``c`` = grey-scale Kd (ITU-R 601 luma, divided by the mesh's brightest) x
    ``OBJECT_GAIN x rgb`` for meshes, ``OBJECT_GAIN x rgb x part shade`` for the box parts of
    :func:`~t2nav.worlds.scene.object_parts`; lit per vertex with unit normals,
    ``min(1, c (0.75 + 0.5 max(0, n . l)))``; mesh textures are drawn in grey scale
    (:func:`grey_texture_image`), so every object pixel has its spec colour's chromaticity.
    """
    c, s = math.cos(o["yaw_rad"]), math.sin(o["yaw_rad"])
    rot = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # glRotatef(yaw, 0, 1, 0)
    tint = OBJECT_GAIN * np.asarray(o.get("rgb", (1.0, 1.0, 1.0)), dtype=float)
    if o["kind"] == "box":
        pieces = [(*_box_tris(*p[:6]), p[6]) for p in object_parts(o)]
        tris = np.concatenate([t for t, _, _ in pieces])
        normals = np.concatenate([n for _, n, _ in pieces])
        kd = np.concatenate([np.tile(tint * f, (len(t), 1)) for t, _, f in pieces])
        uv, textures = np.zeros((len(tris), 3, 2)), [None] * len(tris)
    else:
        tris, kd, normals, uv, textures = load_obj(o["mesh"])
        luma = kd @ LUMA
        tris, kd = tris * float(o["scale"]), (luma / luma.max())[:, None] * tint
    tris = tris @ rot.T + np.asarray(o["position"], dtype=float)  # footprints are local too
    normals = normals @ rot.T
    normals = normals / np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-12)
    light = 0.75 + 0.5 * np.maximum(0.0, normals @ _LIGHT)  # (F, 3)
    cols = np.minimum(1.0, kd[:, None, :] * light[..., None])
    return tris, cols, uv, textures


def grey_texture_image(path: str):
    """A MiniWorld texture as a grey-scale (luma) PIL RGB image. Introduced in notebook 05."""
    return texture_image(path).convert("L").convert("RGB")


def _textured(tris, cols, uv, img, name: str):
    """A trimesh of ``tris`` with vertex colours ``cols`` (F, 3, 3) modulated by ``img``."""
    import trimesh

    mesh = _soup(tris, cols)
    colors = mesh.visual.vertex_colors
    mat = trimesh.visual.material.PBRMaterial(
        name=name, baseColorTexture=img, metallicFactor=0.0, roughnessFactor=1.0
    )
    mesh.visual = trimesh.visual.TextureVisuals(uv=np.asarray(uv).reshape(-1, 2), material=mat)
    mesh.visual.vertex_attributes["color"] = colors
    return mesh


def _soup(tris, colors_rgb01, **kw):
    import trimesh

    f = len(tris)
    c = np.asarray(colors_rgb01, dtype=float)
    c = c.reshape(-1, 3) if c.ndim == 3 else np.repeat(c, 3, axis=0)  # per vertex or per face
    col = np.clip(c * 255.0 + 0.5, 0, 255).astype(np.uint8)
    col = np.concatenate([col, np.full((3 * f, 1), 255, np.uint8)], axis=1)
    return trimesh.Trimesh(
        vertices=tris.reshape(-1, 3),
        faces=np.arange(3 * f).reshape(f, 3),
        vertex_colors=col,
        process=False,
        **kw,
    )


def build_meshes(spec):
    """``(visual trimesh.Scene, semantic trimesh.Trimesh, semantic objects)`` of a spec.

    Introduced in notebook 05.
    """
    import trimesh

    tex_dir = os.path.join(os.path.dirname(mesh_dir()), "textures")
    visual = trimesh.Scene()
    by_tex: dict[str, list] = {}
    for tex, tris, uv, n in _room_surfaces(spec):
        by_tex.setdefault(tex, []).append((tris, uv, n))
    sem_tris = []
    for tex, parts in sorted(by_tex.items()):
        path = os.path.join(tex_dir, f"{tex}.png")
        if not os.path.exists(path):
            raise ValueError(f"scene {spec.scene_id!r}: no MiniWorld texture {tex!r} at {path}")
        img = texture_image(path)
        tris = np.concatenate([p[0] for p in parts])
        uv = np.concatenate([p[1] for p in parts]).reshape(-1, 2) * TEX_DENSITY
        uv = uv / np.array([img.width, img.height], dtype=float)
        shade = np.concatenate([np.repeat(_shade(p[2])[None], len(p[0]), 0) for p in parts])
        mesh = _textured(
            tris, np.repeat(shade[:, None, None], 3, axis=1).repeat(3, 2), uv, img, tex
        )
        visual.add_geometry(mesh, geom_name=f"room_{tex}")
        sem_tris.append((tris, np.zeros((len(tris), 3))))
    objs = []
    for o in spec.objects:
        tris, cols, uv, textures = _object_tris(o)
        for k, tex in enumerate(sorted(set(textures), key=str)):  # one mesh per texture
            sel = np.array([t == tex for t in textures])
            name = f"object_{o['id']}" + (f"_{k}" if k else "")
            mesh = (
                _soup(tris[sel], cols[sel])
                if tex is None
                else _textured(tris[sel], cols[sel], uv[sel], grey_texture_image(tex), name)
            )
            visual.add_geometry(mesh, geom_name=name)
        rgb = id_color(o["id"])
        sem_tris.append((tris, np.tile(np.array(rgb, dtype=float) / 255.0, (len(tris), 1))))
        objs.append(SemanticObject(int(o["id"]), rgb, str(o["category"]), int(o.get("room", -1))))
    semantic = _soup(
        np.concatenate([t for t, _ in sem_tris]), np.concatenate([c for _, c in sem_tris])
    )
    return visual, semantic, objs


def export_scene(spec, folder: str | Path) -> dict[str, Path]:
    """Write ``<scene>.glb``, ``<scene>.semantic.glb`` and ``<scene>.semantic.txt`` of a spec
    into ``folder``; returns {"glb", "semantic_glb", "semantic_txt"} -> path.

    Introduced in notebook 05.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    visual, semantic, objs = build_meshes(spec)
    name = spec.scene_id
    paths = {
        "glb": folder / f"{name}.glb",
        "semantic_glb": folder / f"{name}.semantic.glb",
        "semantic_txt": folder / f"{name}.semantic.txt",
    }
    paths["glb"].write_bytes(visual.export(file_type="glb"))
    paths["semantic_glb"].write_bytes(semantic.export(file_type="glb"))
    write_semantic_txt(paths["semantic_txt"], objs)
    return paths


def export_split(
    split: str,
    out: str | Path,
    scenes_folder: str | Path | None = None,
    episodes_root: str | Path | None = None,
    progress: bool = False,
) -> list[Path]:
    """Export the houses and episodes of a shipped split in HM3D's layout (module docstring).

    Parameters
    ----------
    split : "ci", "val" or "train" (any split folder under ``episodes_root``)
    out : output folder (habitat's ``data/scene_datasets/hm3d`` counterpart)
    scenes_folder : scene specs; default the shipped ``data/scenes``
    episodes_root : episode splits; default the shipped ``data/episodes/instance_imagenav``

    Returns the written files (sorted). Introduced in notebook 05.
    """
    out = Path(out)
    ds = load_split(episodes_root, split)
    written, scene_ids = [], {}
    for scene in ds.scenes():
        spec = load_scene(scene, scenes_folder)
        folder = out / split / scene_folder_name(spec)
        if folder.exists():
            shutil.rmtree(folder)
        written += list(export_scene(spec, folder).values())
        scene_ids[scene] = f"{split}/{folder.name}/{spec.scene_id}.glb"
        if progress:
            print(f"exported {folder}", flush=True)
    eps = []
    for e in ds.episodes:
        e2 = type(e)(**{**e.__dict__, "scene_id": scene_ids[scene_basename(e.scene_id)]})
        eps.append(e2)
    written += save_split(Dataset(episodes=eps, goals=ds.goals), out / "instance_imagenav", split)
    return sorted(written)
