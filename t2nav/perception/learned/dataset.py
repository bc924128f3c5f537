"""Training and evaluation frames: renders of generated houses with instance masks as labels.

:func:`render_frames` generates each house with :func:`t2nav.worlds.generate_scene`, places
a camera at seeded random free-space poses and renders RGB, metric depth and the exact
instance-id image (:meth:`t2nav.worlds.minihouse.MiniHouseWorld.render_view`). Labels come
from the spec's object categories; the ids themselves are relabelled per frame (1..K in
raster order of first pixel), so no world id survives into a :class:`FrameSet`.

Poses
-----
- A share ``object_view_fraction`` of frames is aimed at a random object from a free cell
  ``view_distance_m`` away (heading jittered by up to a third of the HFOV); the rest look
  along a uniformly random heading from a uniformly random free cell.
- A share ``camera_jitter_fraction`` draws camera height and HFOV from the config's ranges
  (goal images from other cameras); the rest use the agent's camera (0.88 m, 79 deg).
- One ``numpy.random.default_rng((frame_seed, house seed))`` per house: a house's frames do
  not depend on which other houses are in the set, so per-house caches can be reused.

Introduced in notebook 04.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from t2nav.perception.learned.config import DataConfig
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.minihouse import MiniHouseWorld
from t2nav.worlds.scene import generate_scene

__all__ = ["FrameSet", "house_frames", "render_frames", "vocabulary"]

AGENT_CAMERA_M = WorldConfig().camera_height_m
AGENT_HFOV_DEG = WorldConfig().hfov_deg


@dataclass
class FrameSet:
    """Rendered frames with per-pixel labels.

    Attributes
    ----------
    rgb : (N, H, W, 3) uint8
    depth : (N, H, W) float16, metres along the optical axis (0 = no return)
    sem : (N, H, W) uint8, class index (0 = background, k = ``categories[k - 1]``)
    inst : (N, H, W) uint8, instance index within the frame (0 = none, 1..K)
    house : (N,) int64, house seed of each frame
    categories : tuple of str, the vocabulary (class k >= 1 is ``categories[k - 1]``)

    Introduced in notebook 04.
    """

    rgb: np.ndarray
    depth: np.ndarray
    sem: np.ndarray
    inst: np.ndarray
    house: np.ndarray
    categories: tuple[str, ...]

    def __len__(self) -> int:
        return int(len(self.rgb))

    def save(self, path: str | Path) -> Path:
        """Write a compressed ``.npz``; returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp.npz")
        arrays = {k: getattr(self, k) for k in ("rgb", "depth", "sem", "inst", "house")}
        np.savez_compressed(tmp, categories=np.array(self.categories, dtype=str), **arrays)
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> FrameSet:
        """Read a set written by :meth:`save`."""
        with np.load(Path(path)) as z:
            arrays = {k: z[k] for k in ("rgb", "depth", "sem", "inst", "house")}
            cats = tuple(str(c) for c in z["categories"])
        return cls(categories=cats, **arrays)

    @classmethod
    def concat(cls, sets: list[FrameSet]) -> FrameSet:
        """Frames of several sets with one vocabulary."""
        if not sets:
            raise ValueError("FrameSet.concat: no sets given")
        cats = sets[0].categories
        if any(s.categories != cats for s in sets):
            raise ValueError("FrameSet.concat: the sets have different vocabularies")
        keys = ("rgb", "depth", "sem", "inst", "house")
        return cls(
            categories=cats, **{k: np.concatenate([getattr(s, k) for s in sets]) for k in keys}
        )


def vocabulary(seeds, categories=None) -> tuple[str, ...]:
    """Sorted categories of the houses ``seeds`` (restricted to ``categories`` if given).

    Introduced in notebook 04.
    """
    if categories is not None:
        return tuple(sorted(str(c) for c in categories))
    cats = set()
    for s in seeds:
        cats.update(o["category"] for o in generate_scene(int(s)).objects)
    return tuple(sorted(cats))


def _visible(segs: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n,) bool: the segments from points ``a`` (n, 2) to ``b`` (2,) cross no wall (m, 2, 2)."""
    if len(segs) == 0 or len(a) == 0:
        return np.ones(len(a), bool)
    r = (b - a)[:, None, :]
    s = (segs[:, 1] - segs[:, 0])[None]
    qp = segs[None, :, 0] - a[:, None, :]
    den = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[..., 0] * s[..., 1] - qp[..., 1] * s[..., 0]) / den
        u = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / den
    hit = (np.abs(den) > 1e-12) & (t > 1e-6) & (t < 1 - 1e-6) & (u >= 0) & (u <= 1)
    return ~hit.any(axis=1)


def _poses(spec, n: int, cfg: DataConfig, rng: np.random.Generator) -> list[tuple]:
    free, origin, cell = spec.free_space(0.05, WorldConfig().agent_radius_m)
    rows, cols = np.nonzero(free)
    cells = origin + (np.stack([cols, rows], axis=1) + 0.5) * cell  # (m, 2) x, z
    objs = list(spec.objects)
    out = []
    for _ in range(n):
        jitter = rng.random() < cfg.camera_jitter_fraction
        h = float(rng.uniform(*cfg.camera_height_m)) if jitter else AGENT_CAMERA_M
        hfov = float(rng.uniform(*cfg.hfov_deg)) if jitter else AGENT_HFOV_DEG
        xz = cells[int(rng.integers(len(cells)))]
        yaw = float(rng.uniform(-math.pi, math.pi))
        if objs and rng.random() < cfg.object_view_fraction:
            o = objs[int(rng.integers(len(objs)))]
            c = np.array([o["position"][0], o["position"][2]])
            d = np.hypot(*(cells - c).T)
            near = np.flatnonzero((d >= cfg.view_distance_m[0]) & (d <= cfg.view_distance_m[1]))
            if len(near) > 64:  # a random subset, then keep those with a line of sight
                near = rng.choice(near, size=64, replace=False)
            near = near[_visible(spec.wall_segments(), cells[near], c)]
            if len(near):
                xz = cells[int(near[rng.integers(len(near))])]
                v = c - xz
                yaw = math.atan2(-v[0], -v[1]) + math.radians(hfov) / 3 * rng.uniform(-1, 1)
        out.append((np.array([xz[0], h, xz[1]]), yaw, hfov))
    return out


def _relabel(ids: np.ndarray, cls_of: dict[int, int]):
    sem = np.zeros(ids.shape, np.uint8)
    inst = np.zeros(ids.shape, np.uint8)
    uniq, first = np.unique(ids.ravel(), return_index=True)
    k = 0
    for i in np.argsort(first, kind="stable"):
        wid = int(uniq[i])
        if wid == 0 or cls_of.get(wid, 0) == 0 or k == 255:
            continue
        k += 1
        m = ids == wid
        sem[m], inst[m] = cls_of[wid], k
    return sem, inst


def house_frames(seed: int, cfg: DataConfig, categories: tuple[str, ...]) -> FrameSet:
    """Render ``cfg.frames_per_house`` labelled frames of house ``seed``.

    Introduced in notebook 04.
    """
    spec = generate_scene(int(seed))
    cls_of = {
        o["id"]: categories.index(o["category"]) + 1 if o["category"] in categories else 0
        for o in spec.objects
    }
    rng = np.random.default_rng([int(cfg.frame_seed), int(seed)])
    h, w = (int(v) for v in cfg.size_px)
    n = int(cfg.frames_per_house)
    rgb = np.zeros((n, h, w, 3), np.uint8)
    depth = np.zeros((n, h, w), np.float16)
    sem = np.zeros((n, h, w), np.uint8)
    inst = np.zeros((n, h, w), np.uint8)
    world = MiniHouseWorld(max_cached_scenes=1)
    try:
        world.add_scene(spec)
        for i, (cam, yaw, hfov) in enumerate(_poses(spec, n, cfg, rng)):
            rgb[i], d, ids = world.render_view(
                cam, yaw, hfov_deg=hfov, size=(h, w), scene_id=spec.scene_id
            )
            depth[i] = d.astype(np.float16)
            sem[i], inst[i] = _relabel(ids, cls_of)
    finally:
        world.close()
    house = np.full(n, int(seed), np.int64)
    return FrameSet(rgb, depth, sem, inst, house, tuple(categories))


def _cache_key(cfg: DataConfig, categories: tuple[str, ...]) -> str:
    d = asdict(replace(cfg, seeds=()))
    d["vocabulary"] = list(categories)
    return hashlib.sha1(json.dumps(d, sort_keys=True).encode()).hexdigest()[:12]


def render_frames(cfg: DataConfig, cache_dir=None, categories=None, progress=None) -> FrameSet:
    """Frames of every house of ``cfg.seeds``, cached per house under ``cache_dir``.

    Parameters
    ----------
    cfg : DataConfig
    cache_dir : folder for per-house ``.npz`` files (keyed by the config minus the seeds and
        by the vocabulary), or None for no cache
    categories : vocabulary to label with; default :func:`vocabulary` of the houses
    progress : callable(str) or None, called once per house

    Introduced in notebook 04.
    """
    cats = tuple(categories) if categories is not None else vocabulary(cfg.seeds, cfg.categories)
    folder = Path(cache_dir) / _cache_key(cfg, cats) if cache_dir is not None else None
    sets = []
    for n, seed in enumerate(cfg.seeds):
        path = folder / f"house_{int(seed)}.npz" if folder is not None else None
        if path is not None and path.is_file():
            fs = FrameSet.load(path)
        else:
            fs = house_frames(int(seed), cfg, cats)
            if path is not None:
                fs.save(path)
        sets.append(fs)
        if progress is not None:
            progress(f"[{n + 1}/{len(cfg.seeds)}] house {seed}: {len(fs)} frames")
    return FrameSet.concat(sets)
