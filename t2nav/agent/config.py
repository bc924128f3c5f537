"""Agent configuration, including the ablation switches."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from t2nav.memory.config import TeRMConfig
from t2nav.topology.config import TSLCConfig

#: The four configurations of the paper's Table II, by name.
ABLATIONS = ("baseline", "term", "tslc", "full")


@dataclass(frozen=True)
class AgentConfig:
    """Settings of the T²-Nav agent.

    ``use_term`` and ``use_tslc`` are the ablation switches: both off is the UniGoal-like
    baseline, both on is full T²-Nav. Every other field is shared by all four
    configurations so that they differ only by the modules under test.
    """

    use_term: bool = True
    use_tslc: bool = True
    map_cell_m: float = 0.05  # global top-down grid resolution
    map_size_m: float = 36.0  # side of the square global map
    encoder: str = "efficientnet-lite0"  # or "openclip:<arch>:<pretrained tag or .pt path>"
    detector: str = "oracle"  # masks + labels from the world's id image, never ids
    term: TeRMConfig = field(default_factory=TeRMConfig)
    tslc: TSLCConfig = field(default_factory=TSLCConfig)

    @classmethod
    def ablation(cls, name: str, **overrides) -> AgentConfig:
        """Return the configuration ``name`` in :data:`ABLATIONS` (baseline, term, tslc, full)."""
        if name not in ABLATIONS:
            raise ValueError(f"unknown ablation {name!r}; expected one of {ABLATIONS}")
        base = cls(**overrides)
        return replace(base, use_term=name in ("term", "full"), use_tslc=name in ("tslc", "full"))
