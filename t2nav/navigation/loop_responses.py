"""Loop responses: what the navigator does when TSLC (or the loops oracle) detects a loop.

Each response reads the detection as a :class:`~t2nav.navigation.loop_memory.LoopContext` and
writes into the episode's :class:`~t2nav.navigation.loop_memory.LoopMemory`, which every
explorer applies to its frontier scores, so each works with the ``kit`` and ``unigoal``
explorers alike (``NavigatorConfig.loop_response`` selects one):

- :class:`BlacklistResponse` (``"blacklist"``, the kit's): a disc of ``blacklist_radius_m``
  around the matched earlier position is blacklisted for ``blacklist_steps`` steps, and the
  frontier is re-selected at once.
- :class:`VisitedCostResponse` (``"visited_cost"``): the matched position is kept for the
  episode as a confirmed loop location; every frontier whose planned path (the descent of the
  explorer's distance field) passes within ``visited_radius_m`` of it pays ``visited_cost_m``
  metres of path per such location. A location within ``visited_radius_m`` of a kept one is
  the same place (kept once). The frontier is re-selected at once. While the agent stands
  within the disc of a location (as it does at the detection), every path crosses it and
  the cost changes no choice: the response acts when the agent would plan back through a
  loop's place from elsewhere.
- :class:`RedirectResponse` (``"redirect"``): the current frontier is dropped, and for
  ``redirect_steps`` steps frontiers near the cycle (the agent's positions from the matched
  step to now) pay ``redirect_cost_m * max(0, 1 - |x - c| / R)`` metres of path: ``c`` the
  cycle's centroid, ``R`` its extent (farthest position from ``c``) plus
  ``redirect_margin_m``. "Away from the cycle" is outside that disc.
- :class:`AuthorsResponse` (``"authors"``): the released T²-Nav code's response, as the kit's
  notes read it: on a detection with confidence above 0.7 the goal map's scores within a
  radius of the agent's (predicted) pose are multiplied by 0.3; its loop check runs over the
  last 30 poses. Here the frontier scores within ``authors_radius_m`` of the pose at the
  detection are multiplied by ``authors_factor`` while that pose is among the last
  ``authors_window_steps`` (30) poses, and the frontier is re-selected. The code's radius is
  30 cells compared with coordinates in metres (units mixed): read in metres it would cover
  the whole house and scale every frontier alike, changing no choice, so the kit takes the
  30 cells at the code's 5 cm cell, 1.5 m. The code scales a map that it binarises later, so
  there the response changes nothing at all; the kit applies it to the scores it chooses by.

Introduced in notebook 05.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from t2nav.navigation.config import NavigatorConfig
from t2nav.navigation.exploration import Explorer
from t2nav.navigation.loop_memory import LoopContext, LoopMemory

__all__ = [
    "AuthorsResponse",
    "BlacklistResponse",
    "LoopResponse",
    "RedirectResponse",
    "VisitedCostResponse",
]


@runtime_checkable
class LoopResponse(Protocol):
    """The navigator's response to a loop detection (built from a ``NavigatorConfig``).

    Introduced in notebook 05.
    """

    def respond(self, loop: LoopContext, memory: LoopMemory, explorer: Explorer) -> None: ...


class BlacklistResponse:
    """Blacklist the matched region for a while and re-select the frontier at once.

    Parameters
    ----------
    config : NavigatorConfig, its ``blacklist_radius_m`` (m) and ``blacklist_steps``

    Introduced in notebook 05.
    """

    def __init__(self, config: NavigatorConfig) -> None:
        self.radius_m = float(config.blacklist_radius_m)
        self.steps = int(config.blacklist_steps)

    def respond(self, loop: LoopContext, memory: LoopMemory, explorer: Explorer) -> None:
        """Blacklist ``loop.matched_xy`` from ``loop.step`` on; re-select the frontier."""
        memory.blacklist.add(loop.matched_xy, self.radius_m, loop.step + self.steps)
        explorer.reselect_now()


class VisitedCostResponse:
    """Keep the loop location as a cost on the frontiers whose path crosses it.

    Parameters
    ----------
    config : NavigatorConfig, its ``visited_radius_m`` and ``visited_cost_m`` (m)

    Introduced in notebook 05.
    """

    def __init__(self, config: NavigatorConfig) -> None:
        self.radius_m = float(config.visited_radius_m)
        self.cost_m = float(config.visited_cost_m)

    def respond(self, loop: LoopContext, memory: LoopMemory, explorer: Explorer) -> None:
        """Keep ``loop.matched_xy`` for the episode; re-select the frontier."""
        memory.add_visited(loop.matched_xy, self.radius_m, self.cost_m)
        explorer.reselect_now()


class RedirectResponse:
    """Drop the current frontier; penalise frontiers near the cycle's centroid for a while.

    Parameters
    ----------
    config : NavigatorConfig, its ``redirect_margin_m``, ``redirect_cost_m`` (m) and
        ``redirect_steps``

    Introduced in notebook 05.
    """

    def __init__(self, config: NavigatorConfig) -> None:
        self.margin_m = float(config.redirect_margin_m)
        self.cost_m = float(config.redirect_cost_m)
        self.steps = int(config.redirect_steps)

    def respond(self, loop: LoopContext, memory: LoopMemory, explorer: Explorer) -> None:
        """Penalise the disc of ``loop.cycle_xy``; drop the frontier (choose anew)."""
        memory.add_cycle(loop.cycle_xy, self.margin_m, self.cost_m, loop.step + self.steps)
        explorer.drop_current()


class AuthorsResponse:
    """The released code's response: scores near the pose times 0.3, at confidence > 0.7.

    Parameters
    ----------
    config : NavigatorConfig, its ``authors_min_confidence``, ``authors_factor``,
        ``authors_radius_m`` (m) and ``authors_window_steps``

    Introduced in notebook 05.
    """

    def __init__(self, config: NavigatorConfig) -> None:
        self.min_confidence = float(config.authors_min_confidence)
        self.factor = float(config.authors_factor)
        self.radius_m = float(config.authors_radius_m)
        self.steps = int(config.authors_window_steps)

    def respond(self, loop: LoopContext, memory: LoopMemory, explorer: Explorer) -> None:
        """Above the confidence gate: damp the scores around ``loop.pose_xy``; re-select."""
        if not float(loop.confidence) > self.min_confidence:
            return
        memory.add_damped(loop.pose_xy, self.radius_m, self.factor, loop.step + self.steps)
        explorer.reselect_now()
