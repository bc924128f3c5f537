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

No multisampling (ids must be exact; habitat-sim does not antialias either). Pixels without
geometry (none in a closed house) get depth 0.

Threads: OpenGL contexts belong to threads, so every thread gets its own hidden pyglet window
(sharing textures, vertex buffers and display lists with the first one), and all GL work runs
under one process-wide lock. A renderer (its frame buffers are not shared between contexts)
must be used from the thread that created it, e.g. one world per Dask worker thread.
"""

from __future__ import annotations

import math
import sys
import threading
from ctypes import POINTER, byref, c_float, c_ubyte

import numpy as np

#: Serialises all GL work of the process (pyglet keeps one global "current context").
GL_LOCK = threading.RLock()
_LOCAL = threading.local()
_INSTALLED = False
_ALL_WINDOWS: list = []  # kept alive: a window closed by a thread's exit would reset pyglet's
# global current context under another thread's feet
NEAR_M = 0.05
FAR_M = 50.0
LIGHT_DIR = (0.35, 1.0, 0.55, 0.0)
LIGHT_AMBIENT = (0.55, 0.55, 0.55, 1.0)
LIGHT_DIFFUSE = (0.5, 0.5, 0.5, 1.0)


def gl_context():
    """This thread's hidden pyglet window (EGL, headless), made current.

    Call with :data:`GL_LOCK` held. If pyglet's window module already imported fine (a
    display exists), that pyglet is used as it is.
    """
    global _INSTALLED
    win = getattr(_LOCAL, "window", None)
    if win is None:
        _recover_failed_pyglet_import()
        import pyglet

        pyglet.options["headless"] = True
        pyglet.options["shadow_window"] = False
        import pyglet.gl  # noqa: F401
        import pyglet.window

        win = _LOCAL.window = pyglet.window.Window(width=1, height=1, visible=False)
        _ALL_WINDOWS.append(win)
        if not _INSTALLED:
            _install_fast_texture_loader()
            _INSTALLED = True
    win.switch_to()
    return win


def _recover_failed_pyglet_import() -> None:
    """Forget a pyglet (and MiniWorld) whose import failed without headless mode.

    ``import miniworld`` (e.g. ``pytest.importorskip("miniworld")``) before pyglet's headless
    switch raises NoSuchDisplayException on a machine without X and leaves half-imported X11
    submodules behind; dropping them lets the headless import below succeed.
    """
    pg = sys.modules.get("pyglet")
    if pg is None or "pyglet.window" in sys.modules or pg.options.get("headless"):
        return
    for name in list(sys.modules):
        if name.split(".")[0] in ("pyglet", "miniworld"):
            del sys.modules[name]


class _GLTexture:
    """What MiniWorld needs of a texture: ``target``, ``id``, ``width``, ``height``."""

    def __init__(self, target, tex_id, width, height) -> None:
        self.target, self.id, self.width, self.height = target, tex_id, width, height


_TEXTURES: dict = {}


def _fast_load(cls, tex_path):
    """Drop-in for ``miniworld.opengl.Texture.load``: same GL texture (RGBA8, mipmaps,
    trilinear), but decoded with Pillow + numpy instead of pyglet's per-pixel regex
    conversion (about 2 s per texture on this CPU)."""
    from PIL import Image
    from pyglet import gl

    key = str(tex_path)
    if key in _TEXTURES:
        return _TEXTURES[key]
    img = np.ascontiguousarray(np.asarray(Image.open(key).convert("RGBA"))[::-1])
    h, w = img.shape[:2]
    tid = gl.GLuint(0)
    gl.glGenTextures(1, byref(tid))
    gl.glBindTexture(gl.GL_TEXTURE_2D, tid)
    gl.glTexImage2D(gl.GL_TEXTURE_2D, 0, gl.GL_RGB, w, h, 0, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE,
                    img.ctypes.data_as(POINTER(c_ubyte)))  # fmt: skip
    gl.glHint(gl.GL_GENERATE_MIPMAP_HINT, gl.GL_NICEST)
    gl.glGenerateMipmap(gl.GL_TEXTURE_2D)
    gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_MAG_FILTER, gl.GL_LINEAR)
    gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_MIN_FILTER, gl.GL_LINEAR_MIPMAP_LINEAR)
    gl.glBindTexture(gl.GL_TEXTURE_2D, 0)
    tex = _TEXTURES[key] = _GLTexture(gl.GL_TEXTURE_2D, tid.value, w, h)
    return tex


def _install_fast_texture_loader() -> None:
    from miniworld.opengl import Texture

    Texture.load = classmethod(_fast_load)


class _FrameBuffer:
    """Single-sample FBO (RGBA8 + DEPTH24) with numpy read-back buffers."""

    def __init__(self, width: int, height: int) -> None:
        from pyglet import gl

        self.width, self.height = int(width), int(height)
        self.fbo = gl.GLuint(0)
        gl.glGenFramebuffers(1, byref(self.fbo))
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, self.fbo)
        self.rbs = []
        for fmt, att in ((gl.GL_RGBA8, gl.GL_COLOR_ATTACHMENT0),
                         (gl.GL_DEPTH_COMPONENT24, gl.GL_DEPTH_ATTACHMENT)):  # fmt: skip
            rb = gl.GLuint(0)
            gl.glGenRenderbuffers(1, byref(rb))
            gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, rb)
            gl.glRenderbufferStorage(gl.GL_RENDERBUFFER, fmt, self.width, self.height)
            gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, att, gl.GL_RENDERBUFFER, rb)
            self.rbs.append(rb)
        status = gl.glCheckFramebufferStatus(gl.GL_FRAMEBUFFER)
        if status != gl.GL_FRAMEBUFFER_COMPLETE:  # pragma: no cover
            raise RuntimeError(f"frame buffer incomplete (status {status})")
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        self.rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self.depth = np.empty((self.height, self.width), dtype=np.float32)
        self.ids = np.empty((self.height, self.width, 4), dtype=np.uint8)

    def delete(self) -> None:
        from pyglet import gl

        gl.glDeleteFramebuffers(1, byref(self.fbo))
        for rb in self.rbs:
            gl.glDeleteRenderbuffers(1, byref(rb))


class SceneRenderer:
    """Display lists of one scene and the two-pass render (see the module docstring)."""

    def __init__(self, spec) -> None:
        with GL_LOCK:
            self._init(spec)

    def _init(self, spec) -> None:
        gl_context()
        from pyglet import gl

        self.spec = spec
        self._fbs: dict[tuple[int, int], _FrameBuffer] = {}
        self._rooms = _build_rooms(spec)
        self._mesh_cache: dict = {}
        self.list_rgb = gl.glGenLists(2)
        self.list_ids = self.list_rgb + 1
        self._compile(gl)

    # --- build -----------------------------------------------------------------------------
    def _tinted(self, mesh_name: str, rgb) -> tuple[list, object]:
        import pyglet
        from miniworld.objmesh import ObjMesh

        key = (mesh_name, tuple(rgb))
        if key in self._mesh_cache:
            return self._mesh_cache[key]
        mesh = ObjMesh.get(mesh_name)
        parts, verts = [], []
        for vl, tex in zip(mesh.vlists, mesh.textures):
            v = np.asarray(vl.vertices[:], dtype=np.float32)
            verts.append(v)
            if tuple(rgb) == (1.0, 1.0, 1.0):
                parts.append((vl, tex))
                continue
            cols = (np.asarray(vl.colors[:], dtype=np.float32).reshape(-1, 3) * rgb).ravel()
            new = pyglet.graphics.vertex_list(
                vl.get_size(),
                ("v3f", v.tolist()),
                ("t2f", list(vl.tex_coords[:])),
                ("n3f", list(vl.normals[:])),
                ("c3f", cols.tolist()),
            )
            parts.append((new, tex))
        allv = np.concatenate(verts)
        pos_only = pyglet.graphics.vertex_list(len(allv) // 3, ("v3f", allv.tolist()))
        self._mesh_cache[key] = (parts, pos_only)
        return parts, pos_only

    def _compile(self, gl) -> None:
        from miniworld.opengl import drawBox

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
        for o in objs:
            self._push(gl, o)
            if o["kind"] == "box":
                gl.glDisable(gl.GL_TEXTURE_2D)
                gl.glColor3f(*o["rgb"])
                _box(drawBox, o)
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
        gl.glDisable(gl.GL_TEXTURE_2D)
        gl.glEndList()

        gl.glNewList(self.list_ids, gl.GL_COMPILE)
        for o in objs:
            i = int(o["id"])
            gl.glColor4ub(i & 255, (i >> 8) & 255, (i >> 16) & 255, 0)
            self._push(gl, o)
            if o["kind"] == "box":
                _box(drawBox, o)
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
    def render(self, cam_xyz, yaw_rad: float, vfov_deg: float, width: int, height: int,
               ids: bool = True, depth: bool = True):  # fmt: skip
        """(rgb (H, W, 3) uint8, depth (H, W) float32 m or None, ids (H, W) int32 or None).

        The camera sits at ``cam_xyz`` and looks along ``(-sin yaw, 0, -cos yaw)``.
        """
        with GL_LOCK:
            return self._render(cam_xyz, yaw_rad, vfov_deg, width, height, ids, depth)

    def _render(self, cam_xyz, yaw_rad, vfov_deg, width, height, ids, depth):
        gl_context()
        from pyglet import gl

        key = (int(width), int(height))
        fb = self._fbs.get(key)
        if fb is None:
            fb = self._fbs[key] = _FrameBuffer(*key)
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
        fx, fz = -math.sin(yaw_rad), -math.cos(yaw_rad)
        gl.gluLookAt(x, y, z, x + fx, y, z + fz, 0.0, 1.0, 0.0)
        gl.glCallList(self.list_rgb)
        gl.glPixelStorei(gl.GL_PACK_ALIGNMENT, 1)
        w, h = fb.width, fb.height
        gl.glReadPixels(0, 0, w, h, gl.GL_RGB, gl.GL_UNSIGNED_BYTE,
                        fb.rgb.ctypes.data_as(POINTER(c_ubyte)))  # fmt: skip
        if depth:
            gl.glReadPixels(0, 0, w, h, gl.GL_DEPTH_COMPONENT, gl.GL_FLOAT,
                            fb.depth.ctypes.data_as(POINTER(c_float)))  # fmt: skip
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
            gl.glReadPixels(0, 0, w, h, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE,
                            fb.ids.ctypes.data_as(POINTER(c_ubyte)))  # fmt: skip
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
        for fb in self._fbs.values():
            fb.delete()
        self._fbs.clear()
        for _parts, pos_only in self._mesh_cache.values():
            pos_only.delete()
        self.list_rgb = None


def _box(drawBox, o) -> None:
    x0, x1, z0, z1 = (float(v) for v in o["footprint"])
    drawBox(x_min=x0, x_max=x1, y_min=0.0, y_max=float(o["size"][1]), z_min=z0, z_max=z1)


def _build_rooms(spec) -> list:
    import os

    from miniworld.miniworld import Room
    from miniworld.opengl import Texture
    from miniworld.utils import get_file_path

    by_id = {}
    rooms = []
    for r in spec.rooms:
        for name in (r["wall_tex"], r["floor_tex"], r.get("ceil_tex", "ceiling_tiles_1")):
            if name not in Texture.tex_paths:
                path = get_file_path("textures", name, "png")
                if not os.path.exists(path):
                    raise ValueError(
                        f"scene {spec.scene_id!r}: room {r['id']}: no texture {name!r}"
                    )
                Texture.tex_paths[name] = [path]
        outline = np.array(
            [[r["max_x"], r["max_z"]], [r["max_x"], r["min_z"]],
             [r["min_x"], r["min_z"]], [r["min_x"], r["max_z"]]], dtype=float,
        )  # fmt: skip
        room = Room(
            outline,
            wall_height=spec.wall_height_m,
            floor_tex=r["floor_tex"],
            wall_tex=r["wall_tex"],
            ceil_tex=r.get("ceil_tex", "ceiling_tiles_1"),
        )
        by_id[r["id"]] = (room, r)
        rooms.append(room)
    for d in spec.doors:
        for rid in (d["room_a"], d["room_b"]):
            room, r = by_id[rid]
            if d["axis"] == "z":  # wall at x = at, outline edge 0 (max_x) or 2 (min_x)
                edge = 0 if abs(r["max_x"] - d["at"]) < 1e-6 else 2
                room.add_portal(edge, min_z=d["min"], max_z=d["max"], max_y=spec.door_height_m)
            else:  # wall at z = at, edge 1 (min_z) or 3 (max_z)
                edge = 1 if abs(r["min_z"] - d["at"]) < 1e-6 else 3
                room.add_portal(edge, min_x=d["min"], max_x=d["max"], max_y=spec.door_height_m)
    for room in rooms:
        room._gen_static_data(None, None)
    return rooms
