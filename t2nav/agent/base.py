"""The agent protocol the evaluation runner drives."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

from t2nav.worlds.base import Action, Observation


@runtime_checkable
class Agent(Protocol):
    """An instance-image-navigation policy.

    The runner calls ``reset`` with the first observation of an episode (its ``goal``
    holds the goal image), then ``act`` once per step until the world reports the
    episode over. ``episode_log`` returns the JSON-serialisable per-step log.
    """

    def reset(self, observation: Observation, seed: int = 0) -> None: ...

    def act(self, observation: Observation) -> Action: ...

    def episode_log(self) -> dict[str, Any]: ...
