"""The re-identification pair set: (goal image, close view) pairs from a split's houses.

Each pair shows the goal image of a goal beside a close view of one instance of the goal's
category, of one of three kinds (:data:`~t2nav.evaluation.reid.config.KINDS`): the goal's own
instance (``true``), its twin (same mesh, colour and size, ``twin``) or another instance of
its category (``other``). The close view is what the agent judges when it verifies
(:mod:`t2nav.navigation.verification`):

- **Where**: a view point of the instance (the generator's rule,
  :func:`t2nav.worlds.generate.goals.view_points`: free, reachable, in sight) whose distance to
  the instance's centre is within ``stop_distance_m``; when none is that close, the nearest
  quarter of them. One is drawn per pair.
- **Heading**: facing the instance, plus a uniform jitter of ``yaw_jitter_deg`` (the agent's
  heading moves in 30 deg turns, so it rarely faces an object square on).
- **Framing**: the agent's own rule (:func:`~t2nav.navigation.verification.framing_turn`) on
  the instance's pixels, at most ``verify_max_turns`` turns, never turning back.

Each pair is rendered at the agent's resolution and, for the local-feature candidate only, at
``hires_factor`` times it. Houses are split into two halves by their sorted index (even / odd)
for the combined score's fit. Determinism: every draw comes from
``default_rng((scene seed, object id, goal image, seed))``; the same split and config give the
same pairs, pixel for pixel.

Introduced in notebook 04.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from t2nav.core.frames import quaternion_to_yaw, wrap_angle
from t2nav.evaluation.reid.config import KINDS, ReidPairsConfig
from t2nav.navigation.verification import framing_turn
from t2nav.worlds.config import WorldConfig
from t2nav.worlds.generate.config import GenerateConfig
from t2nav.worlds.generate.goals import lookalikes, view_points
from t2nav.worlds.generate.views import main_component, object_centre
from t2nav.worlds.geodesic import GeodesicMap

__all__ = ["PairImages", "ReidPair", "build_pairs", "pair_specs", "render_pair"]


@dataclass(frozen=True)
class ReidPair:
    """One pair: which goal image, which instance, and the view's pose (world frame).

    Introduced in notebook 04.
    """

    kind: str
    scene_id: str
    half: int  # 0 or 1: the house's half of the split
    goal_key: str
    goal_image: int
    goal_object_id: int
    object_id: int
    position: tuple[float, float, float]  # the agent on the floor, m
    yaw: float  # rad, after framing
    turns: int  # framing turns made

    def to_dict(self) -> dict:
        """JSON-friendly fields."""
        return asdict(self)


@dataclass
class PairImages:
    """The rendered pair: goal image and the close view (RGB, depth, instance mask).

    Introduced in notebook 04.
    """

    goal_rgb: np.ndarray  # (h, w, 3) uint8
    goal_depth: np.ndarray  # (h, w) float32 m (read by the oracle detector only)
    goal_hfov_deg: float
    rgb: np.ndarray  # (H, W, 3) uint8, the agent's resolution
    depth: np.ndarray  # (H, W) float32 m
    mask: np.ndarray  # (H, W) bool, the instance's pixels
    hires_rgb: np.ndarray  # (f H, f W, 3) uint8


def pair_specs(dataset, scene_of, cfg: ReidPairsConfig | None = None) -> list[tuple]:
    """Every candidate pair of ``dataset`` before sampling: (kind, goal key, image, object id).

    ``scene_of(scene_id)`` gives a scene's :class:`~t2nav.worlds.scene.SceneSpec`.

    Introduced in notebook 04.
    """
    cfg = cfg or ReidPairsConfig()
    out = []
    for key in sorted(dataset.goals):
        g = dataset.goals[key]
        scene_id = next(e.scene_id for e in dataset.episodes if e.goal_key == key)
        spec = scene_of(scene_id)
        obj = spec.object(int(g.object_id))
        twins = sorted(int(o["id"]) for o in lookalikes(spec, obj))
        same = spec.categories().get(g.object_category, [])
        others = sorted(int(i) for i in same if int(i) != g.object_id and int(i) not in twins)
        for img in range(min(cfg.images_per_goal, len(g.image_goals))):
            out.append(("true", key, img, int(g.object_id), scene_id))
            out += [("twin", key, img, t, scene_id) for t in twins]
            rng = np.random.default_rng((int(spec.seed) & 0xFFFFFFFF, int(g.object_id), img, 7))
            pick = rng.permutation(others)[: cfg.others_per_goal] if others else []
            out += [("other", key, img, int(o), scene_id) for o in pick]
    return out


def _evenly(items: list, n: int) -> list:
    if len(items) <= n:
        return list(items)
    idx = np.unique(np.round(np.linspace(0, len(items) - 1, n)).astype(int))
    return [items[i] for i in idx]


class _Scenes:
    """Per-scene geodesic grids and reachable free space, built once."""

    def __init__(self, world, world_cfg: WorldConfig, gen: GenerateConfig) -> None:
        self.world, self.world_cfg, self.gen = world, world_cfg, gen
        self._maps: dict[str, tuple] = {}

    def spec(self, scene_id: str):
        return self.world.load_scene(scene_id)

    def grids(self, scene_id: str):
        if scene_id not in self._maps:
            gm = GeodesicMap.from_scene(
                self.spec(scene_id), self.gen.cell_m, self.gen.agent_radius_m
            )
            self._maps[scene_id] = (gm, main_component(gm.free))
        return self._maps[scene_id]


def _close_points(scenes: _Scenes, scene_id: str, obj: dict, stop_m: float) -> list:
    gm, main = scenes.grids(scene_id)
    vps = view_points(scenes.spec(scene_id), gm, main, obj, scenes.world_cfg, scenes.gen)
    if not vps:
        return []
    centre = object_centre(obj)[[0, 2]]
    d = np.array([np.hypot(*(np.take(v.agent_state.position, [0, 2]) - centre)) for v in vps])
    close = np.flatnonzero(d <= stop_m)
    if len(close) == 0:
        close = np.argsort(d, kind="stable")[: max(1, len(d) // 4)]
    return [vps[i] for i in close]


def _frame(world, scene_id: str, pos, yaw: float, object_id: int, cfg, turn_rad: float):
    """The agent's framing turns on the instance's pixels; (yaw, turns) or None if unseen."""
    turns, last = 0, None
    while True:
        _, _, ids = world.render_agent_view(pos, yaw, scene_id=scene_id)
        mask = ids == object_id
        if not mask.any():
            return None
        rows, cols = np.flatnonzero(mask.any(1)), np.flatnonzero(mask.any(0))
        bbox = (rows[0], cols[0], rows[-1] + 1, cols[-1] + 1)
        turn = framing_turn(bbox, mask.shape[1])
        if turn is None or turns >= cfg.verify_max_turns or (last is not None and turn != last):
            return yaw, turns
        yaw = float(wrap_angle(yaw + (turn_rad if turn.name == "TURN_LEFT" else -turn_rad)))
        turns, last = turns + 1, turn


def build_pairs(dataset, world, cfg: ReidPairsConfig | None = None) -> list[ReidPair]:
    """Sampled, framed pairs of ``dataset`` (at most ``max_pairs_per_kind`` of each kind).

    Parameters
    ----------
    dataset : :class:`~t2nav.worlds.episodes.Dataset`, the split's episodes and goals
    world : :class:`~t2nav.worlds.minihouse.MiniHouseWorld`, renders the framing views
    cfg : ReidPairsConfig

    Returns
    -------
    list of ReidPair, kinds in :data:`KINDS` order; instances never seen from any close
    view point are left out.

    Introduced in notebook 04.
    """
    cfg = cfg or ReidPairsConfig()
    world_cfg = world.config
    scenes = _Scenes(world, world_cfg, GenerateConfig())
    specs = pair_specs(dataset, scenes.spec, cfg)
    halves = {s: i % 2 for i, s in enumerate(sorted({s[4] for s in specs}))}
    turn_rad = math.radians(world_cfg.turn_angle_deg)
    out: list[ReidPair] = []
    for kind in KINDS:
        for _, key, img, oid, scene_id in _evenly(
            [s for s in specs if s[0] == kind], cfg.max_pairs_per_kind
        ):
            spec = scenes.spec(scene_id)
            obj = spec.object(oid)
            seed = (int(spec.seed) & 0xFFFFFFFF, oid, img, int(cfg.seed))
            rng = np.random.default_rng(seed)
            points = _close_points(scenes, scene_id, obj, cfg.stop_distance_m)
            for k in rng.permutation(len(points)):
                vp = points[int(k)].agent_state
                jitter = math.radians(cfg.yaw_jitter_deg) * float(rng.uniform(-1.0, 1.0))
                yaw0 = quaternion_to_yaw(vp.rotation) + jitter
                framed = _frame(world, scene_id, vp.position, yaw0, oid, cfg, turn_rad)
                if framed is None:
                    continue
                pos = tuple(round(float(v), 5) for v in vp.position)
                goal = dataset.goals[key]
                out.append(
                    ReidPair(
                        kind,
                        scene_id,
                        halves[scene_id],
                        key,
                        img,
                        int(goal.object_id),
                        oid,
                        pos,
                        round(framed[0], 6),
                        framed[1],
                    )
                )
                break
    return out


def render_pair(world, dataset, pair: ReidPair, cfg: ReidPairsConfig | None = None) -> PairImages:
    """Render ``pair``'s goal image and close view (agent resolution and high resolution).

    Introduced in notebook 04.
    """
    cfg = cfg or ReidPairsConfig()
    ig = dataset.goals[pair.goal_key].image_goals[pair.goal_image]
    goal_rgb, goal_depth, _ = world.render_image_goal(ig, scene_id=pair.scene_id)
    rgb, depth, ids = world.render_agent_view(pair.position, pair.yaw, scene_id=pair.scene_id)
    wc = world.config
    f = int(cfg.hires_factor)
    cam = np.asarray(pair.position, dtype=float) + np.array([0.0, wc.camera_height_m, 0.0])
    hires, _, _ = world.render_view(
        cam, pair.yaw, size=(f * wc.height_px, f * wc.width_px), scene_id=pair.scene_id, ids=False
    )
    return PairImages(
        goal_rgb, goal_depth, float(ig.hfov), rgb, depth, ids == pair.object_id, hires
    )
