"""``t2nav episodes``: generate, verify and validate instance-image-navigation splits.

- ``t2nav episodes generate --split ci`` writes the houses to ``data/scenes/`` and the split to
  ``data/episodes/instance_imagenav/ci/`` (``--root``/``--scenes`` write elsewhere).
- ``t2nav episodes verify --split val`` regenerates into a temporary folder and compares every
  file byte for byte with the shipped one (exit 1 on any difference); ``--split all`` does
  every split of :data:`~t2nav.worlds.generate.SPLITS` (ci, train, val). About 5 s for
  ``ci``, a minute for ``val`` and two for ``train`` on 2 cores; the test suite checks
  ``ci`` only. ``generate`` also takes ``--split all``.
- ``verify`` also warns about *cramped starts* (:mod:`t2nav.worlds.generate.starts`): starts
  whose gap is narrower than the agent planner's margin, so that the planner sees no way out
  (the three val episodes of v3 that never moved). It prints their count and list per split
  and does not fail: the agent's fallback (``NavigatorConfig.no_frontier``) walks out of
  them, and the starts are valid for the world. ``--strict-starts`` makes them fail.
- ``t2nav episodes validate --split ci`` loads a split with the shared loader, checks that
  every start and view point is navigable in its house, and prints counts, the start-distance
  spread and the files' SHA-256 (for the data registry).
- ``t2nav episodes stats --split all --compare OTHER_ROOT`` prints the goal images' object and
  frame coverage, camera height, HFOV, pitch and distance (median [min, max]) per split, for
  the shipped files and, with ``--compare``, another episodes folder (e.g. an older version).
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import tempfile
from pathlib import Path

import numpy as np

from t2nav.worlds.episodes import load_split, split_path
from t2nav.worlds.generate import SPLITS, generate_split, navigability_checker
from t2nav.worlds.generate.starts import (
    OPEN_RADIUS_M,
    PLAN_CLEARANCE_M,
    POCKET_MIN_M2,
    cramped_starts,
)
from t2nav.worlds.generate.stats import goal_image_stats, stats_table
from t2nav.worlds.scene import scenes_dir


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _splits(name: str) -> list[str]:
    return sorted(SPLITS) if name == "all" else [name]


def _generate(args) -> int:
    for split in _splits(args.split):
        files = generate_split(split, root=args.root, scenes_folder=args.scenes, progress=True)
        for f in files:
            print(f"{_sha256(f)}  {f}")
    return 0


def _verify(args) -> int:
    bad = 0
    for split in _splits(args.split):
        args.split = split
        bad += _verify_one(args)
    return 0 if bad == 0 else 1


def _verify_one(args) -> int:
    shipped_root = split_path(args.split, args.root).parent
    shipped_scenes = Path(args.scenes) if args.scenes else scenes_dir()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        files = generate_split(
            args.split, root=tmp / "episodes", scenes_folder=tmp / "scenes", progress=True
        )
        bad = 0
        for f in files:
            if f.is_relative_to(tmp / "scenes"):
                ref = shipped_scenes / f.relative_to(tmp / "scenes")
            else:
                ref = shipped_root / f.relative_to(tmp / "episodes")
            same = ref.is_file() and ref.read_bytes() == f.read_bytes()
            bad += not same
            print(f"{'ok  ' if same else 'DIFF'} {ref}")
        shipped_content = split_path(args.split, args.root) / "content"
        fresh = {p.name for p in (tmp / "episodes" / args.split / "content").glob("*.json.gz")}
        for extra in sorted(shipped_content.glob("*.json.gz")):
            if extra.name not in fresh:
                bad += 1
                print(f"EXTRA {extra}")
    print(f"{args.split}: {len(files) - bad}/{len(files)} files reproduced bit for bit")
    cramped = _cramped(args)
    return 0 if bad == 0 and not (cramped and args.strict_starts) else 1


def _cramped(args) -> int:
    """Print the split's cramped starts (a warning); returns how many."""
    ds = load_split(args.root, args.split)
    found = cramped_starts(ds, args.scenes)
    print(
        f"{'WARN' if found else 'ok  '} {args.split}: {len(found)}/{len(ds.episodes)} cramped "
        f"starts (no planner-open cell, clearance >= {PLAN_CLEARANCE_M:.2f} m in a piece of "
        f">= {POCKET_MIN_M2:g} m^2, within {OPEN_RADIUS_M:.2f} m; the agent's "
        "navigator.no_frontier fallback walks out of them)"
    )
    for scene, eid, clearance in found:
        print(f"     {scene} episode {eid}: start clearance {clearance:.3f} m")
    return len(found)


def _validate(args) -> int:
    nav = None if args.no_navigability else navigability_checker(args.scenes)
    ds = load_split(args.root, args.split, navigable=nav)
    d = np.array([e.geodesic_distance for e in ds.episodes])
    same = [e.info.get("same_category_instances", 0) >= 2 for e in ds.episodes]
    if not args.no_navigability:
        print(f"{args.split}: every start and view point is navigable in its house")
    print(
        f"{args.split}: {len(ds.episodes)} episodes, {len(ds.scenes())} scenes, "
        f"{len(ds.goals)} goals; start distance min/median/max "
        f"{d.min():.2f}/{np.median(d):.2f}/{d.max():.2f} m; "
        f"{100 * np.mean(same):.0f}% with >= 2 instances of the goal category"
    )
    look = [e.info["lookalike"] for e in ds.episodes if "lookalike" in e.info]
    if look:
        print(
            f"{args.split}: {sum(look)}/{len(look)} look-alike episodes "
            f"({100 * np.mean(look):.1f}%)"
        )
    folder = split_path(args.split, args.root)
    for f in sorted(folder.rglob("*.json.gz")):
        print(f"{_sha256(f)}  {f}")
    return 0


def _stats(args) -> int:
    columns = {}
    for root in [args.root] + ([args.compare] if args.compare else []):
        for split in _splits(args.split):
            ds = load_split(root, split)
            versions = sorted({e.info.get("scene_version", "?") for e in ds.episodes})
            name = f"{split} v{'/'.join(str(v) for v in versions)}"
            columns[name] = goal_image_stats(ds)
    print(stats_table(columns))
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``t2nav episodes``. Introduced in notebook 05."""
    p = argparse.ArgumentParser(prog="t2nav episodes", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    for name, text in (
        ("generate", "generate a split's houses and episodes from its seeds"),
        ("verify", "regenerate a split in a temporary folder and compare with the shipped files"),
        ("validate", "load a split, check every field and navigability, print checksums"),
        ("stats", "goal-image statistics (coverages, camera) per split, as a markdown table"),
    ):
        s = sub.add_parser(name, help=text, description=text)
        s.add_argument(
            "--split",
            required=True,
            help="ci, val or train (see t2nav.worlds.generate); 'all' for generate, verify, stats",
        )
        s.add_argument("--root", default=None, help="episodes folder (default: shipped data)")
        s.add_argument("--scenes", default=None, help="scene specs folder (default: shipped)")
        if name == "verify":
            s.add_argument(
                "--strict-starts",
                action="store_true",
                help="fail (exit 1) on cramped starts instead of warning",
            )
        if name == "stats":
            s.add_argument(
                "--compare", default=None, help="a second episodes folder, in more columns"
            )
        if name == "validate":
            s.add_argument(
                "--no-navigability",
                action="store_true",
                help="check fields only (e.g. habitat-lab HM3D files, which have no scene spec)",
            )
    args = p.parse_args(argv)
    try:
        cmds = {"generate": _generate, "verify": _verify, "validate": _validate, "stats": _stats}
        return cmds[args.cmd](args)
    except ValueError as exc:
        print(f"t2nav episodes {args.cmd}: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
