"""Mapping configuration: the agent's global top-down grid (:mod:`t2nav.mapping.occupancy`).

Introduced in notebook 05.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["MapConfig"]


@dataclass(frozen=True)
class MapConfig:
    """The agent's global map (tags as in :class:`t2nav.agent.config.AgentConfig`).

    Introduced in notebook 05.
    """

    cell_m: float = 0.05  # design: global top-down grid resolution
    size_m: float = 36.0  # design: side of the square global map (UniGoal's)

    def __post_init__(self) -> None:
        if not self.cell_m > 0:
            raise ValueError(f"MapConfig.cell_m must be > 0, got {self.cell_m!r}")
        if not self.size_m > 4 * self.cell_m:
            raise ValueError(f"MapConfig.size_m must exceed a few cells, got {self.size_m!r}")
