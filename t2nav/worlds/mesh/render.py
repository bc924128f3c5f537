"""Headless OpenGL 3.3 renderer of a mesh scene with moderngl (EGL, Mesa llvmpipe on a CPU).

One frame is two passes into one frame buffer with three attachments:

1. Visual: the textured / vertex-coloured parts (merged into one draw call per distinct
   texture), unlit (lighting is in the colours, as in
   HM3D's textures): ``rgb = vertex colour x material factor x texture(uv)`` into an RGBA8
   attachment, and the metric depth along the optical axis (``-z`` in camera coordinates,
   written by the fragment shader, exact, no z-buffer linearisation) into an R32F one;
   0 where nothing was hit.
2. Ids: the semantic mesh, flat colour ``(id & 255, id >> 8 & 255, id >> 16 & 255)`` per
   face, into a third RGBA8 attachment after clearing the depth buffer (its own depth test,
   so the semantic mesh's own geometry decides visibility, as in habitat's semantic sensor).

Camera: habitat's (looks along -z, y up, x right); ``rotation`` is a quaternion [x, y, z, w]
or a yaw in radians about +y. Pinhole with square pixels: ``fy = fx = (W / 2) / tan(hfov / 2)``.
Near 0.01 m, far 100 m; back faces culled (glTF winding). All GL work runs inside
``with context:``, which makes the moderngl context current and restores the caller's EGL
context afterwards, so a MiniWorld (pyglet) renderer can live in the same thread.

Introduced in notebook 05.
"""

from __future__ import annotations

import hashlib
import math
import threading

import numpy as np

__all__ = ["MeshRenderer", "camera_matrix"]

NEAR_M, FAR_M = 0.01, 100.0
_LOCK = threading.RLock()
_CTX = {}

_VS = """
#version 330
uniform mat4 view; uniform mat4 proj;
in vec3 pos; in vec3 col; in vec2 uv;
out vec3 v_col; out vec2 v_uv; out float v_z;
void main() {
    vec4 p = view * vec4(pos, 1.0);
    v_col = col; v_uv = uv; v_z = -p.z;
    gl_Position = proj * p;
}
"""
_FS = """
#version 330
uniform sampler2D tex; uniform int id_pass;
in vec3 v_col; in vec2 v_uv; in float v_z;
layout(location = 0) out vec4 o_rgb; layout(location = 1) out float o_depth;
layout(location = 2) out vec4 o_id;
void main() {
    if (id_pass == 1) { o_id = vec4(v_col, 1.0); return; }
    o_rgb = vec4(v_col * texture(tex, v_uv).rgb, 1.0);
    o_depth = v_z;
}
"""


def context():
    """The process's standalone moderngl context (EGL), created on first use.

    Introduced in notebook 05.
    """
    with _LOCK:
        if "ctx" not in _CTX:
            import moderngl

            try:
                _CTX["ctx"] = moderngl.create_standalone_context(backend="egl")
            except Exception:  # pragma: no cover - X / other platforms
                _CTX["ctx"] = moderngl.create_standalone_context()
        return _CTX["ctx"]


def camera_matrix(position, rotation) -> np.ndarray:
    """(4, 4) camera-to-world matrix of a camera at ``position`` (3,) m with ``rotation``.

    Introduced in notebook 05.
    """
    if np.ndim(rotation) == 0:
        half = 0.5 * float(rotation)
        rotation = (0.0, math.sin(half), 0.0, math.cos(half))
    x, y, z, w = (float(v) for v in rotation)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, np.asarray(position, dtype=float)
    return m


class MeshRenderer:
    """GPU buffers of one scene (visual parts + semantic mesh) and the two-pass render.

    Parameters
    ----------
    parts : list of :class:`~t2nav.worlds.mesh.loader.MeshPart`
    semantic : :class:`~t2nav.worlds.mesh.loader.SemanticMesh`

    Introduced in notebook 05.
    """

    def __init__(self, parts, semantic) -> None:
        with _LOCK:
            self.ctx = context()
        with _LOCK, self.ctx:
            ctx = self.ctx
            self.prog = ctx.program(vertex_shader=_VS, fragment_shader=_FS)
            self.prog["tex"].value = 0
            white = ctx.texture((1, 1), 3, bytes([255, 255, 255]))
            self._owned = [self.prog, white]
            self.draws = []
            groups: dict = {}  # one draw call per distinct texture (None: untextured)
            for p in parts:
                f = len(p.tris)
                uv = np.zeros((f, 3, 2), np.float32) if p.uv is None else p.uv
                data = np.concatenate(
                    [p.tris.reshape(-1, 3), p.colors.reshape(-1, 3), uv.reshape(-1, 2)], axis=1
                ).astype("f4")
                key = None
                if p.texture is not None:
                    key = (p.texture.shape, hashlib.sha1(p.texture.tobytes()).hexdigest())
                groups.setdefault(key, (p.texture, []))[1].append(data)
            for key, (img, datas) in groups.items():
                if key is not None:
                    img = np.ascontiguousarray(img[::-1])  # GL rows start at the bottom
                    tex = ctx.texture((img.shape[1], img.shape[0]), 3, img.tobytes())
                    tex.build_mipmaps()
                    tex.repeat_x = tex.repeat_y = True
                    self._owned.append(tex)
                else:
                    tex = white
                self.draws.append((self._vao(np.concatenate(datas)), tex))
            ids = semantic.face_ids.astype(np.int64)
            col = np.stack([ids & 255, (ids >> 8) & 255, (ids >> 16) & 255], -1) / 255.0
            f = len(ids)
            data = np.concatenate(
                [semantic.tris.reshape(-1, 3), np.repeat(col, 3, axis=0), np.zeros((3 * f, 2))],
                axis=1,
            ).astype("f4")
            self.id_vao = self._vao(data)
            self._fbs = {}

    def _vao(self, data: np.ndarray):
        vbo = self.ctx.buffer(data.tobytes())
        vao = self.ctx.vertex_array(self.prog, [(vbo, "3f 3f 2f", "pos", "col", "uv")])
        self._owned += [vbo, vao]
        return vao

    def _fb(self, w: int, h: int):
        if (w, h) not in self._fbs:
            ctx = self.ctx
            att = [
                ctx.renderbuffer((w, h), 4),
                ctx.renderbuffer((w, h), 1, dtype="f4"),
                ctx.renderbuffer((w, h), 4),
            ]
            depth = ctx.depth_renderbuffer((w, h))
            self._fbs[(w, h)] = (
                ctx.framebuffer(color_attachments=att, depth_attachment=depth),
                att + [depth],
            )
        return self._fbs[(w, h)][0]

    def render(self, position, rotation, hfov_deg: float, size: tuple[int, int], ids=True):
        """Render from a camera; ``size`` is (H, W) px.

        Returns
        -------
        rgb (H, W, 3) uint8, depth (H, W) float32 m along the optical axis (0 = no hit),
        ids (H, W) int32 (0 = unannotated) or None.
        """
        import moderngl

        h, w = int(size[0]), int(size[1])
        f = 1.0 / math.tan(math.radians(float(hfov_deg)) / 2.0)
        proj = np.zeros((4, 4))
        proj[0, 0], proj[1, 1] = f, f * w / h
        proj[2, 2] = -(FAR_M + NEAR_M) / (FAR_M - NEAR_M)
        proj[2, 3], proj[3, 2] = -2.0 * FAR_M * NEAR_M / (FAR_M - NEAR_M), -1.0
        view = np.linalg.inv(camera_matrix(position, rotation))
        with _LOCK, self.ctx:  # makes our context current, restores the caller's after
            ctx, fb = self.ctx, self._fb(w, h)
            fb.use()
            ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
            ctx.disable(moderngl.BLEND)
            fb.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
            self.prog["view"].write(view.T.astype("f4").tobytes())
            self.prog["proj"].write(proj.T.astype("f4").tobytes())
            self.prog["id_pass"].value = 0
            for vao, tex in self.draws:
                tex.use(0)
                vao.render(moderngl.TRIANGLES)
            rgb = np.frombuffer(fb.read(components=3, attachment=0), np.uint8).reshape(h, w, 3)
            depth = np.frombuffer(fb.read(components=1, attachment=1, dtype="f4"), np.float32)
            out_ids = None
            if ids:
                ctx.clear(depth=1.0)
                self.prog["id_pass"].value = 1
                self.id_vao.render(moderngl.TRIANGLES)
                raw = np.frombuffer(fb.read(components=3, attachment=2), np.uint8)
                raw = raw.reshape(h, w, 3)[::-1].astype(np.int32)
                out_ids = raw[..., 0] | (raw[..., 1] << 8) | (raw[..., 2] << 16)
        return rgb[::-1].copy(), depth.reshape(h, w)[::-1].copy(), out_ids

    def close(self) -> None:
        """Release the GL objects."""
        with _LOCK, self.ctx:
            for fb, atts in self._fbs.values():
                fb.release()
                for a in atts:
                    a.release()
            for o in self._owned:
                o.release()
            self._fbs, self._owned, self.draws = {}, [], []
