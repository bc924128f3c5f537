"""Exploration: which frontier the agent heads for, and when it picks another one.

:class:`FrontierExplorer` keeps the current exploration frontier of one episode. It
re-selects every ``interval_steps`` steps, when the frontier is reached (it is then never
picked again) or explored away, and at once after a TSLC loop detection
(:meth:`FrontierExplorer.reselect_now`). Selection scores the frontier clusters of
:mod:`t2nav.mapping.frontiers` by path length, information gain, goal evidence and the TSLC
blacklist; the current frontier is kept while it scores within 0.2 of the best (hysteresis:
no flip-flopping between two openings) unless it is blacklisted.

Introduced in notebook 05.
"""

from __future__ import annotations

import numpy as np

from t2nav.mapping.frontiers import Blacklist, find_frontiers, score_frontiers
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.navigation.planner import Planner

__all__ = ["FrontierExplorer"]

#: Frontier step of "re-select at the next chance".
_NEVER = -(10**9)


class FrontierExplorer:
    """The current exploration frontier of one episode.

    Parameters
    ----------
    planner : Planner, solves the path-length field frontiers are scored on
    min_cells : int, smaller frontier clusters are noise
    interval_steps : int, re-select at least this often

    Attributes
    ----------
    xy : (2,) float or None, episode-frame frontier the agent heads for, metres
    selected_step : int, step of the last selection
    bad : list of (2,) float, frontiers never to pick again (reached or unreachable)

    Introduced in notebook 05.
    """

    def __init__(self, planner: Planner, min_cells: int, interval_steps: int) -> None:
        self.planner = planner
        self.min_cells = int(min_cells)
        self.interval_steps = int(interval_steps)
        self.xy: np.ndarray | None = None
        self.selected_step = _NEVER
        self.bad: list[np.ndarray] = []

    def reselect_now(self) -> None:
        """Select again at the next :meth:`select` (after a loop detection)."""
        self.selected_step = _NEVER

    def give_up_current(self) -> None:
        """The current frontier cannot be reached: never pick it again, select anew."""
        self.bad.append(np.asarray(self.xy).copy())
        self.selected_step = _NEVER

    def select(
        self,
        occ: OccupancyMap,
        xy: np.ndarray,
        step: int,
        evidence_xy: np.ndarray,
        evidence_w: np.ndarray,
        blacklist: Blacklist,
    ) -> bool:
        """Keep or re-select the frontier for the agent at ``xy`` (2,) metres at ``step``.

        ``evidence_xy`` (m, 2) metres and ``evidence_w`` (m,) are the goal evidence of the
        matching stage. Returns True when a selection was made (the agent's distance field
        toward the old frontier is then stale), False when the current one is kept.
        """
        due = step - self.selected_step >= self.interval_steps
        if self.xy is not None and not due:
            reached = np.hypot(*(self.xy - xy)) < 0.5
            if not reached and self._still_frontier(occ, self.xy):
                return False
            if reached:  # looked from there already: never pick it again
                self.bad.append(self.xy.copy())
        fr = find_frontiers(occ, min_size=self.min_cells)
        if self.bad:
            bad = np.asarray(self.bad, dtype=np.float64).reshape(-1, 2)
            fr = [f for f in fr if not (np.hypot(*(f.xy - bad).T) < 0.5).any()]
        self.selected_step = step
        if not fr:
            self.xy = None
            return False
        pts = np.vstack([f.cells_xy for f in fr])
        fld = self.planner.field_from(occ, xy, extra_xy=pts)
        fr = score_frontiers(fr, occ, fld, evidence_xy, evidence_w, blacklist, step)
        best = fr[0]
        if not np.isfinite(best.score):
            self.xy = None
            return False
        if self.xy is not None:
            for f in fr:
                if np.hypot(*(f.xy - self.xy)) < 0.5 and f.score >= best.score - 0.2:
                    if not f.blacklisted:
                        best = f
                    break
        self.xy = np.asarray(best.xy, dtype=float).copy()
        return True

    @staticmethod
    def _still_frontier(occ: OccupancyMap, xy: np.ndarray) -> bool:
        r, c = occ.to_cell(xy)
        win = occ.explored[max(r - 3, 0) : r + 4, max(c - 3, 0) : c + 4]
        return bool((~win).any())
