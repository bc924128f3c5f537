"""``t2nav worlds``: the embedded houses as HM3D-style mesh scenes for MeshWorld.

- ``t2nav worlds export --split ci [--out DIR]`` writes every house of the split as
  ``DIR/<split>/<NNNNN>-<scene>/<scene>.glb`` (textured), ``<scene>.semantic.glb`` and
  ``<scene>.semantic.txt`` (HM3D's layout and formats), and the split's InstanceImageNav v3
  episodes as ``DIR/instance_imagenav/<split>/`` with HM3D-style ``scene_id`` paths; then
  checks that every start and view point is navigable in the exported meshes. ``DIR``
  defaults to ``data/mesh_scenes`` under the kit's data folder. About 3 s a house here.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from t2nav.core.paths import DATA_DIR
from t2nav.worlds.mesh.export import export_split
from t2nav.worlds.mesh.world import MeshWorld


def _export(args) -> int:
    out = Path(DATA_DIR) / "mesh_scenes" if args.out is None else Path(args.out)
    files = export_split(
        args.split, out, scenes_folder=args.scenes, episodes_root=args.root, progress=True
    )
    for f in files:
        print(f)
    if not args.no_check:
        _, ds = MeshWorld.from_split(out / "instance_imagenav", args.split, scenes_dir=out)
        print(
            f"{args.split}: {len(ds.episodes)} episodes; every start and view point is "
            f"navigable in the exported meshes"
        )
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``t2nav worlds``. Introduced in notebook 05."""
    p = argparse.ArgumentParser(prog="t2nav worlds", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("export", help="write a split's houses as GLB + semantic files")
    s.add_argument("--split", required=True, help="ci, val or train")
    s.add_argument("--out", default=None, help="output folder (default: data/mesh_scenes)")
    s.add_argument("--root", default=None, help="episodes folder (default: shipped data)")
    s.add_argument("--scenes", default=None, help="scene specs folder (default: shipped)")
    s.add_argument("--no-check", action="store_true", help="skip the navigability check")
    args = p.parse_args(argv)
    try:
        return _export(args)
    except ValueError as exc:
        print(f"t2nav worlds {args.cmd}: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
