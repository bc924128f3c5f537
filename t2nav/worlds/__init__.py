"""Worlds: one environment interface, two backends (embedded MiniWorld houses, habitat-sim)."""

from __future__ import annotations

from t2nav.worlds.base import Action, GoalImage, Observation, World
from t2nav.worlds.config import WorldConfig

__all__ = ["Action", "GoalImage", "Observation", "World", "WorldConfig"]
