"""OpenGL plumbing of the MiniWorld renderer: headless contexts, textures, frame buffers.

Threads: OpenGL contexts belong to threads, so every thread gets its own hidden pyglet window
(sharing textures, vertex buffers and display lists with the first one), and all GL work runs
under one process-wide lock (:data:`GL_LOCK`). A renderer (its frame buffers are not shared
between contexts) must be used from the thread that created it, e.g. one world per Dask
worker thread. pyglet's headless mode (Mesa EGL, no X server) is switched on before pyglet's
window module (and so MiniWorld) is imported.

Introduced in notebook 05.
"""

from __future__ import annotations

import sys
import threading
from ctypes import POINTER, byref, c_ubyte

import numpy as np
from PIL import Image

__all__ = ["GL_LOCK", "FrameBuffer", "gl_context", "grey_texture"]

#: Serialises all GL work of the process (pyglet keeps one global "current context").
GL_LOCK = threading.RLock()
_LOCAL = threading.local()
_INSTALLED = False
_ALL_WINDOWS: list = []  # kept alive: a window closed by a thread's exit would reset pyglet's
# global current context under another thread's feet


def gl_context():
    """This thread's hidden pyglet window (EGL, headless), made current.

    Call with :data:`GL_LOCK` held. If pyglet's window module already imported fine (a
    display exists), that pyglet is used as it is.

    Introduced in notebook 05.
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

    def __init__(self, target, tex_id, width, height, path=None) -> None:
        self.target, self.id, self.width, self.height = target, tex_id, width, height
        self.path = path


_TEXTURES: dict = {}


def _fast_load(cls, tex_path):
    """Drop-in for ``miniworld.opengl.Texture.load``: same GL texture (RGBA8, mipmaps,
    trilinear), but decoded with Pillow + numpy instead of pyglet's per-pixel regex
    conversion (about 2 s per texture on this CPU)."""
    key = str(tex_path)
    if key not in _TEXTURES:
        _TEXTURES[key] = _upload(Image.open(key).convert("RGBA"), key)
    return _TEXTURES[key]


def grey_texture(tex):
    """The grey-scale (ITU-R 601 luma) version of a texture loaded by MiniWorld, cached.

    Call with :data:`GL_LOCK` held. Introduced in notebook 05.
    """
    path = getattr(tex, "path", None)
    if path is None:  # pragma: no cover - only textures of the fast loader carry a path
        raise ValueError("grey_texture: texture was not loaded by the kit's texture loader")
    key = f"{path}#grey"
    if key not in _TEXTURES:
        _TEXTURES[key] = _upload(Image.open(path).convert("L").convert("RGBA"), path)
    return _TEXTURES[key]


def _upload(image, path: str) -> _GLTexture:
    from pyglet import gl

    img = np.ascontiguousarray(np.asarray(image)[::-1])
    h, w = img.shape[:2]
    tid = gl.GLuint(0)
    gl.glGenTextures(1, byref(tid))
    gl.glBindTexture(gl.GL_TEXTURE_2D, tid)
    pixels = img.ctypes.data_as(POINTER(c_ubyte))
    gl.glTexImage2D(
        gl.GL_TEXTURE_2D, 0, gl.GL_RGB, w, h, 0, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE, pixels
    )
    gl.glHint(gl.GL_GENERATE_MIPMAP_HINT, gl.GL_NICEST)
    gl.glGenerateMipmap(gl.GL_TEXTURE_2D)
    gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_MAG_FILTER, gl.GL_LINEAR)
    gl.glTexParameteri(gl.GL_TEXTURE_2D, gl.GL_TEXTURE_MIN_FILTER, gl.GL_LINEAR_MIPMAP_LINEAR)
    gl.glBindTexture(gl.GL_TEXTURE_2D, 0)
    return _GLTexture(gl.GL_TEXTURE_2D, tid.value, w, h, path)


def _install_fast_texture_loader() -> None:
    from miniworld.opengl import Texture

    Texture.load = classmethod(_fast_load)


class FrameBuffer:
    """Single-sample FBO (RGBA8 + DEPTH24) with numpy read-back buffers (H, W, ...).

    Introduced in notebook 05.
    """

    def __init__(self, width: int, height: int) -> None:
        from pyglet import gl

        self.width, self.height = int(width), int(height)
        self.fbo = gl.GLuint(0)
        gl.glGenFramebuffers(1, byref(self.fbo))
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, self.fbo)
        self.rbs = []
        for fmt, att in (
            (gl.GL_RGBA8, gl.GL_COLOR_ATTACHMENT0),
            (gl.GL_DEPTH_COMPONENT24, gl.GL_DEPTH_ATTACHMENT),
        ):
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
