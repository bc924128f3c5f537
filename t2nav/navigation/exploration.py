"""Exploration: which frontier the agent heads for, and when it picks another one.

:class:`FrontierExplorer` keeps the current exploration frontier of one episode. It
re-selects every ``interval_steps`` steps, when the frontier is reached (it is then never
picked again) or explored away, and at once after a TSLC loop detection
(:meth:`FrontierExplorer.reselect_now`). Selection scores the frontier clusters of
:mod:`t2nav.mapping.frontiers` by path length, information gain, goal evidence and the TSLC
blacklist; the current frontier is kept while it scores within 0.2 of the best (hysteresis:
no flip-flopping between two openings) unless it is blacklisted. The costs and factors other
loop responses leave (:class:`~t2nav.navigation.loop_memory.LoopMemory`) are applied after
the score, at 1 / 6 per metre of path (the score's ``dist_ref_m``).

The kit's three anti-loop rules are switches of ``NavigatorConfig`` (all on by default, the
kit's behaviour): ``kit_skip_reached`` (a reached frontier is never picked again),
``kit_hysteresis`` (the 0.2 band) and ``kit_gain_evidence`` (the gain and evidence terms of
the score; off, the score is path length and blacklist only). ``NavigatorConfig.explorer =
"kit"`` selects this explorer (:func:`kit_explorer`); ``"unigoal"`` selects UniGoal's
(:mod:`t2nav.navigation.unigoal`).

Introduced in notebook 05.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from t2nav.mapping.frontiers import Blacklist, find_frontiers, score_frontiers
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.navigation.config import NavigatorConfig
from t2nav.navigation.loop_memory import LoopMemory
from t2nav.navigation.planner import Planner

__all__ = ["Explorer", "FrontierExplorer", "kit_explorer"]

#: Frontier step of "re-select at the next chance".
_NEVER = -(10**9)

#: The kit's score per metre of path (1 / ``dist_ref_m`` of :func:`score_frontiers`).
KIT_PER_M = 1.0 / 6.0


@runtime_checkable
class Explorer(Protocol):
    """The exploration frontier of one episode (built from ``(NavigatorConfig, Planner)``).

    ``xy`` is the frontier (2,) metres or None; :meth:`select` keeps or re-chooses it and says
    whether it chose; the navigator calls :meth:`give_up_current` when the frontier cannot be
    reached, and the loop responses :meth:`reselect_now` and :meth:`drop_current`.

    Introduced in notebook 05.
    """

    xy: np.ndarray | None

    def select(
        self, occ, xy, step, evidence_xy, evidence_w, blacklist, memory=None, goal_xy=None
    ) -> bool: ...

    def reselect_now(self) -> None: ...

    def give_up_current(self) -> None: ...

    def drop_current(self) -> None: ...


class FrontierExplorer:
    """The current exploration frontier of one episode.

    Parameters
    ----------
    planner : Planner, solves the path-length field frontiers are scored on
    min_cells : int, smaller frontier clusters are noise
    interval_steps : int, re-select at least this often
    skip_reached, hysteresis, gain_evidence : bool, the three anti-loop rules (module
        docstring); all True is the kit's behaviour

    Attributes
    ----------
    xy : (2,) float or None, episode-frame frontier the agent heads for, metres
    selected_step : int, step of the last selection
    bad : list of (2,) float, frontiers never to pick again (reached or unreachable)

    Introduced in notebook 05.
    """

    def __init__(
        self,
        planner: Planner,
        min_cells: int,
        interval_steps: int,
        skip_reached: bool = True,
        hysteresis: bool = True,
        gain_evidence: bool = True,
    ) -> None:
        self.planner = planner
        self.min_cells = int(min_cells)
        self.interval_steps = int(interval_steps)
        self.skip_reached = bool(skip_reached)
        self.hysteresis = bool(hysteresis)
        self.gain_evidence = bool(gain_evidence)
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

    def drop_current(self) -> None:
        """A loop response drops the current frontier: never pick it again, select anew."""
        if self.xy is not None:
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
        memory: LoopMemory | None = None,
        goal_xy: np.ndarray | None = None,
    ) -> bool:
        """Keep or re-select the frontier for the agent at ``xy`` (2,) metres at ``step``.

        ``evidence_xy`` (m, 2) metres and ``evidence_w`` (m,) are the goal evidence of the
        matching stage; ``memory`` holds the loop responses' costs (optional); ``goal_xy``
        is unused (the kit reads the goal through the evidence). Returns True when a
        selection was made (the agent's distance field toward the old frontier is then
        stale), False when the current one is kept.
        """
        due = step - self.selected_step >= self.interval_steps
        if self.xy is not None and not due:
            reached = np.hypot(*(self.xy - xy)) < 0.5
            if not reached and self._still_frontier(occ, self.xy):
                return False
            if reached and self.skip_reached:  # looked from there already: never again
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
        terms = {} if self.gain_evidence else {"w_gain": 0.0, "w_goal": 0.0}
        fr = score_frontiers(fr, occ, fld, evidence_xy, evidence_w, blacklist, step, **terms)
        if memory is not None and memory.acts(step):
            cells = np.array([f.xy for f in fr])
            new = memory.adjust([f.score for f in fr], cells, fld, step, KIT_PER_M)
            for f, v in zip(fr, new):
                f.score = float(v)
            fr = [fr[i] for i in sorted(range(len(fr)), key=lambda i: (-fr[i].score, i))]
        best = fr[0]
        if not np.isfinite(best.score):
            self.xy = None
            return False
        if self.xy is not None and self.hysteresis:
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


def kit_explorer(config: NavigatorConfig, planner: Planner) -> FrontierExplorer:
    """The kit's explorer (registered as ``"kit"``) from a ``NavigatorConfig``.

    Introduced in notebook 05.
    """
    return FrontierExplorer(
        planner,
        config.frontier_min_cells,
        config.frontier_interval_steps,
        skip_reached=config.kit_skip_reached,
        hysteresis=config.kit_hysteresis,
        gain_evidence=config.kit_gain_evidence,
    )
