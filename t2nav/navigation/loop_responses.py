"""Loop responses: what the navigator does when TSLC detects a loop.

:class:`BlacklistResponse` (``NavigatorConfig.loop_response = "blacklist"``, the kit's): a
disc of ``blacklist_radius_m`` around the matched earlier position is blacklisted in frontier
scoring for ``blacklist_steps`` steps, and the frontier is re-selected at once.

Introduced in notebook 05.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from t2nav.mapping.frontiers import Blacklist
from t2nav.navigation.config import NavigatorConfig
from t2nav.navigation.exploration import FrontierExplorer

__all__ = ["BlacklistResponse", "LoopResponse"]


@runtime_checkable
class LoopResponse(Protocol):
    """The navigator's response to a loop detection (built from a ``NavigatorConfig``).

    Introduced in notebook 05.
    """

    def respond(
        self, matched_xy: np.ndarray, step: int, blacklist: Blacklist, explorer: FrontierExplorer
    ) -> None: ...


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

    def respond(
        self, matched_xy: np.ndarray, step: int, blacklist: Blacklist, explorer: FrontierExplorer
    ) -> None:
        """Blacklist ``matched_xy`` (2,) metres from ``step`` on; re-select the frontier."""
        blacklist.add(matched_xy, self.radius_m, step + self.steps)
        explorer.reselect_now()
