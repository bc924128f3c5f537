"""MeshWorld: HM3D-style GLB scenes rendered with moderngl, no habitat-sim.

Submodules: :mod:`.semantic` (HM3D ``semantic.txt``), :mod:`.objmesh` (MiniWorld OBJ assets),
:mod:`.export` (the embedded houses as GLB + semantic files), :mod:`.loader` (GLB reading),
:mod:`.navmap` (navigability and motion from the mesh), :mod:`.render` (moderngl, EGL),
:mod:`.world` (:class:`MeshWorld`); ``t2nav worlds export`` is :mod:`t2nav.worlds.cli.worlds`.
trimesh and moderngl are imported only inside the functions that need them, so this package
imports with the core dependencies alone (MiniWorld's assets are read only by the export).

Introduced in notebook 05.
"""

from __future__ import annotations

from t2nav.worlds.mesh.export import export_split
from t2nav.worlds.mesh.semantic import read_semantic_txt
from t2nav.worlds.mesh.world import MeshWorld

__all__ = ["MeshWorld", "export_split", "read_semantic_txt"]
