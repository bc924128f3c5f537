"""Redundant exploration of an episode: time spent where the agent had been, area its map knows.

The paper's claim for TSLC is less redundant exploration (issue 27, part 2); these fields
measure it on every result line, after the episode or beside it, never changing an action.

- **Redundant steps** (:func:`redundant_steps`): agent step ``t`` is spent at
  ``positions[t]`` (the position it acts from; the record holds the start first, and the
  final position, after the last action, is no step's). The ground plane (world x, z) is cut
  into square cells of :data:`CELL_M` (0.5 m) anchored at the world origin. Step ``t`` is
  **redundant** when its cell holds the position of an earlier step ``s <= t - N``, with
  ``N`` = :data:`GAP_STEPS` (30, the revisit truth's ">= 30 steps earlier",
  :mod:`t2nav.topology.revisits`). Unlike the revisit truth there is no excursion rule: a
  stay of more than ``N`` steps in one cell (turning on the spot, a long verification)
  counts as redundant from its ``N``-th step on.
- ``redundant_share_30`` = redundant steps / steps; ``revisit_steps_exploring`` = redundant
  steps whose mode (:func:`~t2nav.evaluation.metrics.loops.position_modes`) is exploring
  (None for a record without step modes).
- **Known area** (:class:`CoverageProbe`): the area the agent's own occupancy map knows,
  cells that are not unknown (:attr:`t2nav.mapping.occupancy.OccupancyMap.unknown`) times the
  cell area, read after every :data:`COVERAGE_EVERY_STEPS`-th action (10) and at the end.
  "After ``n`` steps" is after the agent's ``n``-th ``act``, which has integrated the
  observations of ``positions[0..n-1]``.
- ``area_seen_m2_at``: the known area after 100, 250 and 500 steps (:data:`AREA_STEPS`);
  an episode that ended earlier keeps its final area. ``new_area_per_m`` = final known area
  / path length (m²/m; None for a zero path). ``coverage_curve_m2``: the known area after
  10, 20, ... steps, and last the final area when the step count is not a multiple of 10
  (entry ``i`` is the area after ``min(10 (i + 1), T)`` steps), rounded to 0.01 m².

Introduced in notebook 08.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from t2nav.core.record import LEGACY_MODE, EpisodeRecord
from t2nav.evaluation.metrics.episode import path_length
from t2nav.evaluation.metrics.loops import position_modes

__all__ = [
    "AREA_STEPS",
    "CELL_M",
    "COVERAGE_EVERY_STEPS",
    "GAP_STEPS",
    "REDUNDANCY_FIELDS",
    "Coverage",
    "CoverageProbe",
    "known_area_m2",
    "redundancy_fields",
    "redundant_steps",
]

#: N: a step is redundant when its cell was visited at least N steps earlier (the revisit
#: truth's gap, :data:`t2nav.topology.revisits.MIN_GAP_STEPS`); the 30 of ``redundant_share_30``.
GAP_STEPS = 30
#: Side of the ground-plane cells of the redundancy measure, metres.
CELL_M = 0.5
#: The known area is read after every this many actions.
COVERAGE_EVERY_STEPS = 10
#: Steps after which ``area_seen_m2_at`` reports the known area.
AREA_STEPS = (100, 250, 500)
#: The result-line fields of this module (result schema 5), in line order.
REDUNDANCY_FIELDS = (
    "redundant_share_30",
    "revisit_steps_exploring",
    "area_seen_m2_at",
    "new_area_per_m",
    "coverage_curve_m2",
)


def redundant_steps(positions, cell_m: float = CELL_M, min_gap: int = GAP_STEPS):
    """Which steps are spent in a cell the agent occupied at least ``min_gap`` steps earlier.

    Parameters
    ----------
    positions : (T, 3) world positions in metres (y up; x, z horizontal), or (T, 2)
        ground-plane ones: one per step, the position the step acts from
    cell_m : float, cell side, metres
    min_gap : int, the earlier visit is at least this many steps back

    Returns
    -------
    (T,) bool array

    Introduced in notebook 08.
    """
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"positions must be (T, 2) or (T, 3) metres, got shape {p.shape}")
    if not cell_m > 0:
        raise ValueError(f"cell_m must be > 0, got {cell_m!r}")
    if int(min_gap) < 1:
        raise ValueError(f"min_gap must be >= 1, got {min_gap!r}")
    xz = p[:, [0, 2]] if p.shape[1] == 3 else p
    cells = np.floor(xz / cell_m).astype(np.int64)
    first: dict[tuple[int, int], int] = {}
    out = np.zeros(len(cells), dtype=bool)
    for t, (a, b) in enumerate(cells.tolist()):
        s = first.setdefault((a, b), t)  # the earliest visit decides: s <= t - min_gap
        out[t] = s <= t - int(min_gap)
    return out


def known_area_m2(occ) -> float:
    """Area of the cells of occupancy map ``occ`` that are not unknown, square metres.

    ``occ`` is a :class:`~t2nav.mapping.occupancy.OccupancyMap` (its ``unknown`` mask and
    ``cell_m``); it is read, never written.

    Introduced in notebook 08.
    """
    unknown = occ.unknown
    return float((unknown.size - np.count_nonzero(unknown)) * float(occ.cell_m) ** 2)


@dataclass(frozen=True)
class Coverage:
    """The known area of one episode's agent map.

    Attributes
    ----------
    areas : dict steps -> m², after every ``COVERAGE_EVERY_STEPS``-th action
    final : float, m² at the end of the episode
    steps : int, the episode's actions

    Introduced in notebook 08.
    """

    areas: dict[int, float]
    final: float
    steps: int


class CoverageProbe:
    """The ``callback`` of :func:`t2nav.agent.episode.run_episode` that reads an agent's map.

    Called after each ``act`` (``(step, frame, action)``), it reads the known area
    (:func:`known_area_m2`) of ``agent.occ`` after every ``every``-th action; :meth:`finish`
    reads it once more after the episode. An agent without an occupancy map (``occ``) gives
    no coverage (:meth:`finish` returns None). The map is only read: the agent acts as
    without the probe.

    Introduced in notebook 08.
    """

    def __init__(self, agent, every: int = COVERAGE_EVERY_STEPS) -> None:
        if int(every) < 1:
            raise ValueError(f"every must be >= 1, got {every!r}")
        self.agent = agent
        self.every = int(every)
        self.calls = 0
        self.areas: dict[int, float] = {}

    def _map(self):
        occ = getattr(self.agent, "occ", None)
        return occ if hasattr(type(occ), "unknown") else None

    def __call__(self, step: int, frame=None, action=None) -> None:
        self.calls += 1
        if int(step) + 1 != self.calls:
            raise ValueError(f"CoverageProbe: called at step {step} after {self.calls - 1} calls")
        occ = self._map()
        if occ is not None and self.calls % self.every == 0:
            self.areas[self.calls] = known_area_m2(occ)

    def finish(self, steps: int) -> Coverage | None:
        """The episode's :class:`Coverage` after ``steps`` actions (None: the agent has no map).

        Raises
        ------
        ValueError
            If the probe was not called once per action (an episode function that ignores
            its ``callback``).
        """
        occ = self._map()
        if occ is None:
            return None
        if self.calls != int(steps):
            raise ValueError(
                f"CoverageProbe: called {self.calls} times for {steps} actions; the episode "
                "function must call its callback after each act (as run_episode does)"
            )
        return Coverage(dict(self.areas), known_area_m2(occ), int(steps))


def _area_fields(cov: Coverage | None, path_m: float) -> dict:
    if cov is None:
        return {"area_seen_m2_at": None, "new_area_per_m": None, "coverage_curve_m2": None}
    every = COVERAGE_EVERY_STEPS
    at = {str(n): round(cov.areas[n] if n <= cov.steps else cov.final, 4) for n in AREA_STEPS}
    curve = [cov.areas[n] for n in range(every, cov.steps + 1, every)]
    if cov.steps % every:
        curve.append(cov.final)
    return {
        "area_seen_m2_at": at,
        "new_area_per_m": round(cov.final / path_m, 6) if path_m > 0 else None,
        "coverage_curve_m2": [round(float(a), 2) for a in curve],
    }


def redundancy_fields(record: EpisodeRecord, coverage: Coverage | None) -> dict:
    """The result-line fields :data:`REDUNDANCY_FIELDS` of ``record`` (see the module docstring).

    Parameters
    ----------
    record : EpisodeRecord, its world positions and step modes
    coverage : the agent map's :class:`Coverage` (:meth:`CoverageProbe.finish`), or None: the
        area fields are None

    Returns
    -------
    dict: ``redundant_share_30`` (float in [0, 1], None without steps),
    ``revisit_steps_exploring`` (int, None without step modes), ``area_seen_m2_at``
    ({"100", "250", "500"} -> m²), ``new_area_per_m`` (m²/m), ``coverage_curve_m2`` (list of m²)

    Introduced in notebook 08.
    """
    n = len(record.actions)
    red = redundant_steps(record.positions[:n])
    modes = position_modes(record)[:n]
    known = n > 0 and LEGACY_MODE not in modes
    explore = int(np.count_nonzero(red & (np.asarray(modes) == "exploring"))) if known else None
    if coverage is not None and coverage.steps != n:
        raise ValueError(f"coverage of {coverage.steps} steps for an episode of {n} actions")
    out = {
        "redundant_share_30": round(float(red.mean()), 6) if n else None,
        "revisit_steps_exploring": explore,
    }
    out.update(_area_fields(coverage, path_length(record.positions)))
    return out
