"""How the embedded houses are lit and coloured, for every renderer that draws them.

:class:`~t2nav.worlds.minihouse.render.SceneRenderer` sets these on its OpenGL light and
materials; the mesh export (:mod:`t2nav.worlds.mesh.export`) bakes the same light into the
GLB vertex colours, so MeshWorld shows the houses MiniHouseWorld shows.

Introduced in notebook 05.
"""

from __future__ import annotations

__all__ = ["LIGHT_DIRECTION", "LUMA_WEIGHTS", "OBJECT_GAIN"]

#: Direction (x, y, z) towards MiniWorld's directional light (not normalised).
LIGHT_DIRECTION = (0.35, 1.0, 0.55)
#: Object colours are scaled by this so that the brightest lighting (ambient 0.2 + 0.55 plus
#: diffuse 0.5 = 1.25) never clips a channel: clipping would pull colours toward white.
OBJECT_GAIN = 0.8
#: ITU-R 601 luma weights (Pillow's ``convert("L")``): grey scale of material colours.
LUMA_WEIGHTS = (0.299, 0.587, 0.114)
