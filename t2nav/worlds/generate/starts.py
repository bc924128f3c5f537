"""Cramped starts: a start the world lets the agent leave but its planner sees enclosed.

Why (issue 25)
--------------
Starts are free cells of the house eroded by the agent radius (0.10 m). The agent's planner
(``t2nav.navigation.planner``) is stricter: it dilates the obstacle cells of its 5 cm map by
the agent radius and pools them to 10 cm planning cells, so a planning cell is open only about
``agent radius + one planning cell`` = 0.20 m from an obstacle (:data:`PLAN_CLEARANCE_M`); it
forces open only the agent's own planning cell and its 8 neighbours (within about 0.15 m,
:data:`OPEN_RADIUS_M`). A start in a gap 0.25 m wide (clearance 0.12 m) is then a closed
pocket on the agent's map: the three val episodes of benchmark v3 that never moved start so.

Rule
----
On the scene's 5 cm grid, the *planner's free space* is the cells with clearance at least
:data:`PLAN_CLEARANCE_M`, split into 8-connected pieces. A start is **cramped** when no cell
within :data:`OPEN_RADIUS_M` of it belongs to a piece of at least :data:`POCKET_MIN_M2`
(1 m^2, a 1 m x 1 m square): the planner can take the agent nowhere worth exploring before
it has left its gap. The constants follow from the planner's geometry (a test ties
:data:`PLAN_CLEARANCE_M` to the planner's), none was fitted on episodes. The check reads the
scene geometry only (no rendering): about a second per house (the clearance grid).

``t2nav episodes verify`` reports the cramped starts of each split as a warning
(:func:`cramped_starts`); :attr:`GenerateConfig.avoid_cramped_starts` makes the generator
skip them (off for the shipped splits: switching it on changes episodes, a new benchmark
version).

Introduced in notebook 05.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from t2nav.worlds.config import WorldConfig
from t2nav.worlds.episodes import scene_basename
from t2nav.worlds.scene import load_scene

__all__ = [
    "OPEN_RADIUS_M",
    "PLAN_CLEARANCE_M",
    "POCKET_MIN_M2",
    "cramped_starts",
    "roomy_start_cells",
]

#: Clearance (m) of a cell the agent's planner sees open: agent radius + one 10 cm planning cell.
PLAN_CLEARANCE_M = WorldConfig.agent_radius_m + 0.10
#: The planner forces open the agent's planning cell and its neighbours: cells this close (m).
OPEN_RADIUS_M = 0.15
#: A piece of the planner's free space smaller than this (m^2) is a pocket, not a way out.
POCKET_MIN_M2 = 1.0


def roomy_start_cells(
    spec,
    cell_m: float = WorldConfig.geodesic_cell_m,
    plan_clearance_m: float = PLAN_CLEARANCE_M,
    open_radius_m: float = OPEN_RADIUS_M,
    pocket_min_m2: float = POCKET_MIN_M2,
) -> np.ndarray:
    """(H, W) bool on ``spec.free_space(cell_m)``'s grid: True where a start is not cramped.

    Parameters
    ----------
    spec : SceneSpec
    cell_m : float, grid cell (m), the scene's geodesic grid
    plan_clearance_m : float, clearance (m) of the planner's open cells
    open_radius_m : float, the planner's forced-open neighbourhood (m)
    pocket_min_m2 : float, smallest piece of the planner's free space that counts (m^2)

    Introduced in notebook 05.
    """
    if not plan_clearance_m > 0 or not open_radius_m >= 0 or not pocket_min_m2 >= 0:
        raise ValueError(
            f"roomy_start_cells: plan_clearance_m={plan_clearance_m!r}, "
            f"open_radius_m={open_radius_m!r}, pocket_min_m2={pocket_min_m2!r}"
        )
    free, _, cell = spec.free_space(cell_m=cell_m, agent_radius_m=plan_clearance_m)
    labels, _ = ndimage.label(free, structure=np.ones((3, 3), dtype=bool))
    area = np.bincount(labels.ravel()) * cell * cell
    area[0] = 0.0
    big = area[labels] >= pocket_min_m2
    if not big.any():
        return np.zeros(free.shape, dtype=bool)
    dist = ndimage.distance_transform_edt(~big) * cell
    return dist <= open_radius_m + 1e-9


def cramped_starts(dataset, scenes_folder=None, cell_m: float = WorldConfig.geodesic_cell_m):
    """The cramped starts of ``dataset``: list of ``(scene_id, episode_id, clearance_m)``.

    Parameters
    ----------
    dataset : t2nav.worlds.episodes.Dataset, its episodes' scenes are loaded from
        ``scenes_folder`` (default: the shipped scene specs)
    cell_m : float, the scenes' grid cell (m)

    Introduced in notebook 05.
    """
    out, cache = [], {}
    for e in dataset.episodes:
        key = scene_basename(e.scene_id)
        if key not in cache:
            spec = load_scene(key, scenes_folder)
            x0, _, z0, _ = spec.bounds()  # the grid's corner (SceneSpec.free_space)
            cache[key] = (spec, roomy_start_cells(spec, cell_m), (x0, z0))
        spec, roomy, origin = cache[key]
        cell = cell_m
        x, z = float(e.start_position[0]), float(e.start_position[2])
        row, col = int((z - origin[1]) // cell), int((x - origin[0]) // cell)
        inside = 0 <= row < roomy.shape[0] and 0 <= col < roomy.shape[1]
        if not inside or not roomy[row, col]:
            clearance = float(spec.clearance(np.array([[x, z]]))[0])
            out.append((key, str(e.episode_id), round(clearance, 4)))
    return out
