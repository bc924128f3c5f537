"""Episode generator: InstanceImageNav splits in procedurally generated MiniWorld houses.

For each house (a :class:`~t2nav.worlds.scene.SceneSpec` from a seed) the generator picks goal
instances, computes their view points and goal-image cameras, samples start poses spread in
geodesic distance and writes habitat-lab's format with :func:`t2nav.worlds.episodes.save_split`.
Every choice below is a constant of :class:`GenerateConfig`; the shipped splits use defaults.

Choices
-------
- Goals (scene version 2): instances of HM3D's six InstanceImageNav goal categories only
  (:data:`~t2nav.worlds.scene.GOAL_CATEGORIES`: bed, chair, couch, plant, table, tv); the
  other categories are distractors. Goals with a look-alike come first (at most
  ``lookalike_goals`` = 2 per house), then instances of categories with at least two
  instances (the agent must find *the* instance, not the class), round-robin over
  categories; a house contributes up to ``goals_per_scene`` = 5 goals.
- Look-alikes: every house has two twin groups (:mod:`t2nav.worlds.scene`: two instances of
  a goal category with the same mesh, colour and size, in different rooms where possible).
  A goal with a twin makes a look-alike episode, ``info["lookalike"] = True`` (the twins'
  ids are in the goal's ``lookalike_ids``): only the surroundings (room, neighbouring objects)
  tell the goal from its twin. Episodes cycle over a house's goals, two look-alike goals of
  five make 4 of 10 episodes, so the design share is 40%. Measured shares of the shipped
  splits: ci 6/12, val 100/240 (41.7%; v2 101/240), train 160/400 (40.0%); tests require at least a
  third on val and train.
- Neighbours: a goal image is kept only if it also shows a neighbour, another instance
  that is neither the goal nor one of its look-alikes, over at least 0.5% of its pixels
  (``min_neighbour_fraction``), so that the context that tells twins apart is in the image.
- Reachability: all view points and starts lie in the largest connected piece of free space
  (the 5 cm grid eroded by the 0.10 m agent radius, 8-connected).
- View points (habitat's ``view_points``): free cells on a 0.10 m lattice whose centre lies
  within 1.0 m of the object's footprint and sees the object centre past no wall; rotation
  faces the object. ``iou`` is the IoU between the object's projected 3-D box and the central
  half-size rectangle of a frame from that pose (0 when no wall-free line of sight; those are
  dropped). A goal needs at least 10 view points (0.1 m^2 of view region), so no goal hides
  in a corner reachable from one spot only. The 0.10 m lattice keeps every point of the view
  region within 0.071 m of a view point, so habitat's 0.1 m success threshold is attainable.
- Goal images (scene version 3), GOAT-bench's InstanceImageNav rules
  (``goat/dataset/iin_goal_generator.py``; :func:`~t2nav.worlds.generate.goals.image_goals`):
  camera positions on rings of radius 0.5, 1.0, 1.5 and 2.0 m around the object's box centre,
  one every 10 deg, kept when they lie in the reachable free space (the 5 cm grid eroded by
  the agent radius, so never inside a wall or an object); visited in a seeded random order,
  each with its own camera: height uniform in [0.8, 1.5] m, HFOV a whole number of degrees
  uniform in [60, 120], yaw and pitch aimed at the box centre plus uniform +-5 deg jitter
  each (stored in ``image_goals``: ``position[1]`` = camera height, ``rotation`` = yaw then
  pitch, :func:`t2nav.core.frames.yaw_pitch_to_quaternion`). A candidate is kept when
  object coverage > 0.7 and frame coverage > 0.0232 * A + 0.02, and (v2's guarantee above)
  a neighbour shows; the first 3 kept make the goal's images. An object none of whose
  candidates passes is skipped as a goal (the next candidate object of the house is tried).
  Definitions here: frame coverage = the object's visible pixels / image pixels; object
  coverage = its visible pixels in the image / the pixels of its full, unoccluded projection
  (the object drawn alone, :meth:`~t2nav.worlds.minihouse.MiniHouseWorld.render_object_mask`,
  in a 3x wider render of the same focal length; a projection reaching that render's border
  is not measured and the candidate is dropped). GOAT-bench measures object coverage on
  voxelised point clouds instead of pixels. A is the surface area in m^2 of the object's
  3-D box without its floor face (GOAT-bench: the area of the object's point cloud; the
  kit's objects are boxes or meshes with a box extent, so the box stands in for it).
  Image size: GOAT-bench renders 512 x 512; the kit renders 128 x 128, the same factor 4
  as its 160 x 120 agent camera against habitat's 640 x 480. Both coverages are shares of
  pixels, so the rule's numbers carry over unchanged; only the pixel count behind them
  shrinks (frame coverage 0.02 is 328 px here). The agent's own camera stays habitat IIN's
  (:class:`~t2nav.worlds.config.WorldConfig`: 0.88 m, 79 deg, level). Statistics beside
  v2's: ``data/episodes/goal_images_v3.md`` (``t2nav episodes stats``).
  Version 2 (retired): heights U[0.8, 1.5] m, HFOV U[60, 120] deg (not whole), square sides
  128-192 px, no pitch, cameras 0.5-3.0 m from the footprint with +-12 deg of yaw jitter,
  kept if frame coverage in [0.04, 0.60], nothing cut off by the frame border (>= 0.95) and
  at most 10% of the object's box hidden.
- Starts: geodesic distance to the nearest view point in [2, 15] m (HM3D val episodes run
  about 1-20 m; houses here are 8-13 m across). A target distance is drawn uniformly in that
  range (clipped to the house's maximum) and the start is the free cell closest to it, so the
  split spreads over distances instead of piling up at short ones. Yaw uniform in [0, 2 pi).
  A start may lie in a gap barely wider than the agent (clearance >= 0.10 m) that the agent's
  planner sees closed (:mod:`~t2nav.worlds.generate.starts`: *cramped* starts, which
  ``t2nav episodes verify`` reports); ``avoid_cramped_starts`` (off for the shipped splits,
  a new benchmark version when on) takes the nearest roomy cell to the drawn distance instead.
- Determinism: one ``numpy.random.default_rng((scene seed, 0x7A11))`` per house; output floats
  rounded to 5 decimals; the renderer (Mesa llvmpipe) is deterministic on one machine kind.
  Goal-image acceptance depends on rendered pixel counts, so another Mesa may change them.

Modules: :mod:`~t2nav.worlds.generate.config` (constants, splits),
:mod:`~t2nav.worlds.generate.views` (projection, line of sight),
:mod:`~t2nav.worlds.generate.goals` (goals, view points, goal images),
:mod:`~t2nav.worlds.generate.starts` (cramped starts) and
:mod:`~t2nav.worlds.generate.split` (episodes of a house, whole splits).

Introduced in notebook 05.
"""

from __future__ import annotations

from t2nav.worlds.generate.config import SPLITS, GenerateConfig, SplitSpec
from t2nav.worlds.generate.split import generate_split, navigability_checker, scene_episodes
from t2nav.worlds.generate.views import line_of_sight, project_box_iou

__all__ = [
    "SPLITS",
    "GenerateConfig",
    "SplitSpec",
    "generate_split",
    "line_of_sight",
    "navigability_checker",
    "project_box_iou",
    "scene_episodes",
]
