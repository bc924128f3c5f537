"""Read a scene's GLB files into flat triangle arrays for the renderer and the free-space map.

:func:`load_visual` reads the textured visual mesh (HM3D's ``<scene>.glb``, not the
``.basis.glb`` variant whose Basis-compressed textures need habitat-sim), and
:func:`load_semantic` the instance-coloured ``<scene>.semantic.glb`` together with its
``<scene>.semantic.txt``. Both go through trimesh (imported lazily) and bake the node
transforms into world coordinates (metres, y up, as habitat reads HM3D).

Introduced in notebook 05.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from t2nav.worlds.mesh.semantic import color_lookup, read_semantic_txt

__all__ = ["MeshPart", "SemanticMesh", "load_semantic", "load_visual", "semantic_paths"]


@dataclass
class MeshPart:
    """One draw call: ``tris`` (F, 3, 3) float32 m, ``colors`` (F, 3, 3) float32 in [0, 1]
    (vertex colour x material factor), ``uv`` (F, 3, 2) float32 or None, ``texture``
    (H, W, 3) uint8 (row 0 = top of the image) or None, ``name``. Introduced in notebook 05."""

    tris: np.ndarray
    colors: np.ndarray
    uv: np.ndarray | None
    texture: np.ndarray | None
    name: str


@dataclass
class SemanticMesh:
    """``tris`` (F, 3, 3) float32 m, ``face_ids`` (F,) int32 instance ids (0 = unannotated),
    ``objects`` dict id -> :class:`~t2nav.worlds.mesh.semantic.SemanticObject`.

    Introduced in notebook 05.
    """

    tris: np.ndarray
    face_ids: np.ndarray
    objects: dict


def _meshes(path: Path, what: str):
    if not path.is_file():
        raise ValueError(f"{path}: {what} not found")
    import trimesh

    try:
        scene = trimesh.load(str(path), force="scene", process=False)
    except Exception as exc:  # trimesh raises many kinds
        raise ValueError(f"{path}: cannot read {what} as glTF binary ({exc})") from exc
    out = []
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        g = scene.geometry[geom_name]
        if not hasattr(g, "faces") or len(g.faces) == 0:
            continue
        v = np.asarray(g.vertices, dtype=np.float64) @ transform[:3, :3].T + transform[:3, 3]
        out.append((str(geom_name), g, v))
    if not out:
        raise ValueError(f"{path}: {what} has no triangle mesh")
    return out


def _vertex_colors(g) -> np.ndarray | None:
    vis = g.visual
    attrs = getattr(vis, "vertex_attributes", {}) or {}
    if "color" in attrs and len(attrs["color"]) == len(g.vertices):
        return np.asarray(attrs["color"], dtype=np.float32)[:, :3] / 255.0
    if getattr(vis, "kind", None) == "vertex":
        return np.asarray(vis.vertex_colors, dtype=np.float32)[:, :3] / 255.0
    if getattr(vis, "kind", None) == "face":
        fc = np.asarray(vis.face_colors, dtype=np.float32)[:, :3] / 255.0
        out = np.ones((len(g.vertices), 3), np.float32)
        out[np.asarray(g.faces)] = fc[:, None]
        return out
    return None


def _material(g):
    """(texture (H, W, 3) uint8 or None, factor (3,) float)."""
    mat = getattr(g.visual, "material", None)
    if mat is None:
        return None, np.ones(3, np.float32)
    img = getattr(mat, "baseColorTexture", None)
    if img is None:
        img = getattr(mat, "image", None)
    fac = getattr(mat, "baseColorFactor", None)
    if fac is None:
        fac = getattr(mat, "diffuse", None)
    fac = np.ones(3, np.float32) if fac is None else np.asarray(fac, np.float32)[:3]
    fac = fac / 255.0 if fac.max() > 1.0 else fac
    tex = None if img is None else np.asarray(img.convert("RGB"), dtype=np.uint8)
    return tex, fac


def load_visual(path: str | Path) -> list[MeshPart]:
    """The textured or vertex-coloured parts of a visual GLB.

    Raises ValueError naming the file when it is missing, unreadable, or has neither a
    texture (with UVs) nor vertex colours on any mesh. Introduced in notebook 05.
    """
    path = Path(path)
    parts, informative = [], 0
    for name, g, v in _meshes(path, "scene GLB"):
        faces = np.asarray(g.faces)
        cols = _vertex_colors(g)
        tex, fac = _material(g)
        uv = getattr(g.visual, "uv", None)
        if tex is None or uv is None or len(uv) != len(v):
            tex, uv = None, None
        informative += cols is not None or tex is not None
        c = (np.ones((len(v), 3), np.float32) if cols is None else cols) * fac
        parts.append(
            MeshPart(
                tris=v[faces].astype(np.float32),
                colors=c[faces].astype(np.float32),
                uv=None if uv is None else np.asarray(uv, np.float32)[faces],
                texture=tex,
                name=name,
            )
        )
    if not informative:
        raise ValueError(
            f"{path}: scene GLB has no textures and no vertex colours on any of its "
            f"{len(parts)} meshes (HM3D's textured '<scene>.glb' is needed, not a bare mesh)"
        )
    return parts


def semantic_paths(glb: str | Path) -> tuple[Path, Path]:
    """``(<scene>.semantic.glb, <scene>.semantic.txt)`` beside a scene GLB.

    Introduced in notebook 05.
    """
    glb = Path(glb)
    stem = glb.name[: -len(".glb")] if glb.name.endswith(".glb") else glb.stem
    stem = stem[: -len(".basis")] if stem.endswith(".basis") else stem
    return glb.with_name(f"{stem}.semantic.glb"), glb.with_name(f"{stem}.semantic.txt")


def load_semantic(glb: str | Path, txt: str | Path) -> SemanticMesh:
    """Faces and instance ids of a semantic GLB, with the ids and categories of its txt.

    A face's id is the id whose colour (in ``txt``) its first vertex carries (vertex colours,
    or the texture at the face's UV centroid); unlisted colours are id 0. Raises ValueError
    naming the file if a file is missing, unreadable or carries no colours. Introduced in
    notebook 05.
    """
    glb, txt = Path(glb), Path(txt)
    objects = read_semantic_txt(txt)
    lookup = color_lookup(objects)
    tris, ids = [], []
    for name, g, v in _meshes(glb, "semantic GLB"):
        faces = np.asarray(g.faces)
        cols = _vertex_colors(g)
        tex, fac = _material(g)
        uv = getattr(g.visual, "uv", None)
        if cols is not None:
            fc = cols[faces[:, 0]] * fac
        elif tex is not None and uv is not None and len(uv) == len(v):
            c = np.asarray(uv, np.float64)[faces].mean(axis=1) % 1.0
            h, w = tex.shape[:2]
            r = np.minimum(h - 1, ((1.0 - c[:, 1]) * h).astype(int))
            fc = tex[r, np.minimum(w - 1, (c[:, 0] * w).astype(int))] / 255.0 * fac
        else:
            raise ValueError(f"{glb}: semantic GLB mesh {name!r} has no vertex colours or texture")
        tris.append(v[faces].astype(np.float32))
        ids.append(lookup(np.round(np.asarray(fc) * 255.0).astype(np.int64)))
    return SemanticMesh(np.concatenate(tris), np.concatenate(ids).astype(np.int32), objects)
