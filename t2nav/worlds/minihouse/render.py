"""Headless OpenGL renderer of a :class:`~t2nav.worlds.scene.SceneSpec` with MiniWorld assets.

Used by :class:`t2nav.worlds.minihouse.MiniHouseWorld`. MiniWorld supplies the OpenGL
context handling (pyglet), the room geometry (``Room``: walls with door openings, floor,
ceiling), textures and OBJ meshes; the camera, the frame buffer and the passes are ours.

Passes (one frame)
------------------
1. RGB: textures and lighting on (one directional light plus ambient, so walls facing
   different ways get different shades), rooms and objects from a display list, into a
   single-sample frame buffer (RGBA8 colour, 24-bit depth). RGB and depth are read from
   this pass, so they line up by construction. Depth is linearised to metres along the
   optical axis: ``z = 2 f n / (f + n - (2 d - 1)(f - n))`` with near 0.05 m, far 50 m.
2. Instance ids: the colour buffer is cleared, the depth buffer of pass 1 is kept, and only
   the objects are drawn again from positions-only vertex lists with a flat colour that
   encodes the id (``glColor4ub(id & 255, id >> 8 & 255, id >> 16 & 255, 0)``), textures,
   lighting, dithering and blending off, depth test ``GL_LEQUAL`` without depth writes.
   An object pixel survives exactly where the object won the depth test in pass 1 (same
   vertices and matrices give the same depth), so walls and floor stay 0 and ids match
   the RGB and depth pixels exactly (tested).

Object colours (scene version 2): every object renders in its spec colour ``rgb``. A mesh's
material colours (divided by the mesh's brightest one) and textures are turned to grey
scale (ITU-R 601 luma) and multiplied by
``OBJECT_GAIN x rgb``; box primitives (beds, couches, TVs, boxes) get ``OBJECT_GAIN x rgb x
part shade``. Normals are renormalised (``GL_NORMALIZE``: MiniWorld scales meshes without
it, which over-lit small-scale meshes), and with the gain no channel clips, so every object
pixel has its spec colour's chromaticity up to 8-bit rounding (tested). Version 1 multiplied
the tint into coloured textures, so instances that differ on paper could look alike.

No multisampling (ids must be exact; habitat-sim does not antialias either). Pixels without
geometry (none in a closed house) get depth 0.

Threads and GL contexts: :mod:`t2nav.worlds.minihouse.gl`; MiniWorld rooms:
:mod:`t2nav.worlds.minihouse.rooms`.

Introduced in notebook 05.
"""

from __future__ import annotations

import math
from ctypes import POINTER, c_float, c_ubyte

import numpy as np

from t2nav.core.frames import heading_vector
from t2nav.worlds.minihouse.gl import GL_LOCK, FrameBuffer, gl_context, grey_texture
from t2nav.worlds.minihouse.rooms import build_rooms, draw_box
from t2nav.worlds.scene.lighting import LIGHT_DIRECTION, LUMA_WEIGHTS, OBJECT_GAIN

__all__ = ["FAR_M", "LUMA", "NEAR_M", "OBJECT_GAIN", "SceneRenderer"]

NEAR_M = 0.05
FAR_M = 50.0
LIGHT_DIR = (*LIGHT_DIRECTION, 0.0)
LIGHT_AMBIENT = (0.55, 0.55, 0.55, 1.0)
LIGHT_DIFFUSE = (0.5, 0.5, 0.5, 1.0)
LUMA = np.array(LUMA_WEIGHTS, dtype=np.float32)


class SceneRenderer:
    """Display lists of one scene and the two-pass render (see the module docstring).

    Introduced in notebook 05.
    """

    def __init__(self, spec) -> None:
        with GL_LOCK:
            self._init(spec)

    def _init(self, spec) -> None:
        gl_context()
        from pyglet import gl

        self.spec = spec
        self._fbs: dict[tuple[int, int], FrameBuffer] = {}
        self._rooms = build_rooms(spec)
        self._mesh_cache: dict = {}
        self.list_rgb = gl.glGenLists(2)
        self.list_ids = self.list_rgb + 1
        self._object_lists: dict[int, int] = {}
        self._compile(gl)

    # --- build -----------------------------------------------------------------------------
    def _tinted(self, mesh_name: str, rgb) -> tuple[list, object]:
        """Vertex lists of a mesh in colour ``rgb``: grey-scale material colours and grey-scale
        textures, times ``OBJECT_GAIN x rgb`` (module docstring), and a positions-only list."""
        import pyglet
        from miniworld.objmesh import ObjMesh

        key = (mesh_name, tuple(rgb))
        if key in self._mesh_cache:
            return self._mesh_cache[key]
        mesh = ObjMesh.get(mesh_name)
        tint = OBJECT_GAIN * np.asarray(rgb, dtype=np.float32)
        lumas = [
            np.asarray(vl.colors[:], dtype=np.float32).reshape(-1, 3) @ LUMA for vl in mesh.vlists
        ]
        top = max(float(lu.max()) for lu in lumas)  # the brightest material becomes 1
        parts, verts = [], []
        for vl, tex, lu in zip(mesh.vlists, mesh.textures, lumas):
            v = np.asarray(vl.vertices[:], dtype=np.float32)
            verts.append(v)
            cols = ((lu / top)[:, None] * tint).ravel()
            new = pyglet.graphics.vertex_list(
                vl.get_size(),
                ("v3f", v.tolist()),
                ("t2f", list(vl.tex_coords[:])),
                ("n3f", list(vl.normals[:])),
                ("c3f", cols.tolist()),
            )
            parts.append((new, grey_texture(tex) if tex else None))
        allv = np.concatenate(verts)
        pos_only = pyglet.graphics.vertex_list(len(allv) // 3, ("v3f", allv.tolist()))
        self._mesh_cache[key] = (parts, pos_only)
        return parts, pos_only

    def _compile(self, gl) -> None:
        objs = self.spec.objects
        for o in objs:  # load meshes and textures outside the display lists
            if o["kind"] == "mesh":
                self._tinted(o["mesh"], o["rgb"])
        gl.glNewList(self.list_rgb, gl.GL_COMPILE)
        gl.glLightfv(gl.GL_LIGHT0, gl.GL_POSITION, (gl.GLfloat * 4)(*LIGHT_DIR))
        gl.glLightfv(gl.GL_LIGHT0, gl.GL_AMBIENT, (gl.GLfloat * 4)(*LIGHT_AMBIENT))
        gl.glLightfv(gl.GL_LIGHT0, gl.GL_DIFFUSE, (gl.GLfloat * 4)(*LIGHT_DIFFUSE))
        gl.glEnable(gl.GL_LIGHTING)
        gl.glEnable(gl.GL_LIGHT0)
        gl.glShadeModel(gl.GL_SMOOTH)
        gl.glEnable(gl.GL_COLOR_MATERIAL)
        gl.glColorMaterial(gl.GL_FRONT_AND_BACK, gl.GL_AMBIENT_AND_DIFFUSE)
        gl.glEnable(gl.GL_TEXTURE_2D)
        for room in self._rooms:
            room._render()
        gl.glEnable(gl.GL_NORMALIZE)  # scaled meshes: unit normals, so lighting stays <= 1.25
        for o in objs:
            self._push(gl, o)
            if o["kind"] == "box":
                gl.glDisable(gl.GL_TEXTURE_2D)
                draw_box(o, OBJECT_GAIN * np.asarray(o["rgb"], dtype=float))
            else:
                parts, _ = self._tinted(o["mesh"], o["rgb"])
                gl.glColor3f(1.0, 1.0, 1.0)
                for vl, tex in parts:
                    if tex:
                        gl.glEnable(gl.GL_TEXTURE_2D)
                        gl.glBindTexture(tex.target, tex.id)
                    else:
                        gl.glDisable(gl.GL_TEXTURE_2D)
                    vl.draw(gl.GL_TRIANGLES)
            gl.glPopMatrix()
        gl.glDisable(gl.GL_NORMALIZE)
        gl.glDisable(gl.GL_TEXTURE_2D)
        gl.glEndList()

        gl.glNewList(self.list_ids, gl.GL_COMPILE)
        for o in objs:
            i = int(o["id"])
            gl.glColor4ub(i & 255, (i >> 8) & 255, (i >> 16) & 255, 0)
            self._push(gl, o)
            if o["kind"] == "box":
                draw_box(o)
            else:
                _, pos_only = self._tinted(o["mesh"], o["rgb"])
                pos_only.draw(gl.GL_TRIANGLES)
            gl.glPopMatrix()
        gl.glEndList()

    @staticmethod
    def _push(gl, o) -> None:
        gl.glPushMatrix()
        gl.glTranslatef(*[float(v) for v in o["position"]])
        gl.glRotatef(math.degrees(o["yaw_rad"]), 0.0, 1.0, 0.0)
        if o["kind"] == "mesh":
            s = float(o["scale"])
            gl.glScalef(s, s, s)

    # --- render ----------------------------------------------------------------------------
    def render(
        self,
        cam_xyz,
        yaw_rad: float,
        vfov_deg: float,
        width: int,
        height: int,
        ids: bool = True,
        depth: bool = True,
        pitch_rad: float = 0.0,
    ):
        """(rgb (H, W, 3) uint8, depth (H, W) float32 m or None, ids (H, W) int32 or None).

        The camera sits at ``cam_xyz`` and looks along ``(-sin yaw, 0, -cos yaw)``, tilted up
        by ``pitch_rad`` (:func:`t2nav.core.frames.yaw_pitch_to_quaternion`'s convention).
        """
        with GL_LOCK:
            return self._render(cam_xyz, yaw_rad, vfov_deg, width, height, ids, depth, pitch_rad)

    def render_object(self, obj_id: int, cam_xyz, yaw_rad, vfov_deg, width, height, pitch_rad=0.0):
        """(H, W) bool: the pixels of object ``obj_id`` drawn alone (nothing occludes it).

        The object's full projection in this camera, for the goal images' object coverage.
        """
        with GL_LOCK:
            return self._render_object(
                int(obj_id), cam_xyz, yaw_rad, vfov_deg, width, height, pitch_rad
            )

    def _begin(self, gl, cam_xyz, yaw_rad, vfov_deg, width, height, pitch_rad):
        """Bind the frame buffer of (width, height), clear it and load the camera matrices."""
        key = (int(width), int(height))
        fb = self._fbs.get(key)
        if fb is None:
            fb = self._fbs[key] = FrameBuffer(*key)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, fb.fbo)
        gl.glViewport(0, 0, fb.width, fb.height)
        gl.glDisable(gl.GL_MULTISAMPLE)
        gl.glDisable(gl.GL_DITHER)
        gl.glDisable(gl.GL_BLEND)
        gl.glEnable(gl.GL_DEPTH_TEST)
        gl.glEnable(gl.GL_CULL_FACE)
        gl.glDepthMask(gl.GL_TRUE)
        gl.glDepthFunc(gl.GL_LESS)
        gl.glClearColor(0.0, 0.0, 0.0, 0.0)
        gl.glClearDepth(1.0)
        gl.glClear(gl.GL_COLOR_BUFFER_BIT | gl.GL_DEPTH_BUFFER_BIT)
        gl.glMatrixMode(gl.GL_PROJECTION)
        gl.glLoadIdentity()
        gl.gluPerspective(float(vfov_deg), fb.width / float(fb.height), NEAR_M, FAR_M)
        gl.glMatrixMode(gl.GL_MODELVIEW)
        gl.glLoadIdentity()
        x, y, z = (float(v) for v in cam_xyz)
        h = heading_vector(yaw_rad)
        if pitch_rad == 0.0:  # the agent's level camera, exactly as before pitch existed
            gl.gluLookAt(x, y, z, x + h[0], y, z + h[2], 0.0, 1.0, 0.0)
        else:
            cp, sp = math.cos(pitch_rad), math.sin(pitch_rad)
            fwd = (cp * h[0], sp, cp * h[2])
            up = (-sp * h[0], cp, -sp * h[2])
            gl.gluLookAt(x, y, z, x + fwd[0], y + fwd[1], z + fwd[2], *up)
        return fb

    def _render_object(self, obj_id, cam_xyz, yaw_rad, vfov_deg, width, height, pitch_rad):
        gl_context()
        from pyglet import gl

        if obj_id not in self._object_lists:
            self._object_lists[obj_id] = self._compile_object(gl, obj_id)
        fb = self._begin(gl, cam_xyz, yaw_rad, vfov_deg, width, height, pitch_rad)
        gl.glDisable(gl.GL_LIGHTING)
        gl.glDisable(gl.GL_TEXTURE_2D)
        gl.glShadeModel(gl.GL_FLAT)
        gl.glCallList(self._object_lists[obj_id])
        gl.glPixelStorei(gl.GL_PACK_ALIGNMENT, 1)
        ids_ptr = fb.ids.ctypes.data_as(POINTER(c_ubyte))
        gl.glReadPixels(0, 0, fb.width, fb.height, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE, ids_ptr)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        out = fb.ids[::-1].copy().view("<u4")[..., 0].astype(np.int64)
        return out == obj_id

    def _compile_object(self, gl, obj_id: int) -> int:
        """A display list drawing only object ``obj_id`` in its id colour."""
        o = self.spec.object(obj_id)
        lst = gl.glGenLists(1)
        gl.glNewList(lst, gl.GL_COMPILE)
        gl.glColor4ub(obj_id & 255, (obj_id >> 8) & 255, (obj_id >> 16) & 255, 0)
        self._push(gl, o)
        if o["kind"] == "box":
            draw_box(o)
        else:
            _, pos_only = self._tinted(o["mesh"], o["rgb"])
            pos_only.draw(gl.GL_TRIANGLES)
        gl.glPopMatrix()
        gl.glEndList()
        return lst

    def _render(self, cam_xyz, yaw_rad, vfov_deg, width, height, ids, depth, pitch_rad=0.0):
        gl_context()
        from pyglet import gl

        fb = self._begin(gl, cam_xyz, yaw_rad, vfov_deg, width, height, pitch_rad)
        gl.glCallList(self.list_rgb)
        gl.glPixelStorei(gl.GL_PACK_ALIGNMENT, 1)
        w, h = fb.width, fb.height
        rgb_ptr = fb.rgb.ctypes.data_as(POINTER(c_ubyte))
        gl.glReadPixels(0, 0, w, h, gl.GL_RGB, gl.GL_UNSIGNED_BYTE, rgb_ptr)
        if depth:
            depth_ptr = fb.depth.ctypes.data_as(POINTER(c_float))
            gl.glReadPixels(0, 0, w, h, gl.GL_DEPTH_COMPONENT, gl.GL_FLOAT, depth_ptr)
        out_ids = None
        if ids:
            gl.glDisable(gl.GL_LIGHTING)
            gl.glDisable(gl.GL_TEXTURE_2D)
            gl.glDisable(gl.GL_COLOR_MATERIAL)
            gl.glShadeModel(gl.GL_FLAT)
            gl.glClear(gl.GL_COLOR_BUFFER_BIT)
            gl.glDepthFunc(gl.GL_LEQUAL)
            gl.glDepthMask(gl.GL_FALSE)
            gl.glCallList(self.list_ids)
            gl.glDepthMask(gl.GL_TRUE)
            gl.glDepthFunc(gl.GL_LESS)
            ids_ptr = fb.ids.ctypes.data_as(POINTER(c_ubyte))
            gl.glReadPixels(0, 0, w, h, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE, ids_ptr)
            out_ids = fb.ids[::-1].copy().view("<u4")[..., 0].astype(np.int32)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        rgb = fb.rgb[::-1].copy()
        out_depth = None
        if depth:
            d = fb.depth[::-1].astype(np.float64)
            zndc = 2.0 * d - 1.0
            z = (2.0 * FAR_M * NEAR_M) / (FAR_M + NEAR_M - zndc * (FAR_M - NEAR_M))
            out_depth = np.where(d >= 1.0, 0.0, z).astype(np.float32)
        return rgb, out_depth, out_ids

    def close(self) -> None:
        """Free the display lists and frame buffers."""
        with GL_LOCK:
            self._close()

    def _close(self) -> None:
        if self.list_rgb is None:
            return
        gl_context()
        from pyglet import gl

        gl.glDeleteLists(self.list_rgb, 2)
        for lst in self._object_lists.values():
            gl.glDeleteLists(lst, 1)
        self._object_lists.clear()
        for fb in self._fbs.values():
            fb.delete()
        self._fbs.clear()
        for _parts, pos_only in self._mesh_cache.values():
            pos_only.delete()
        self.list_rgb = None
