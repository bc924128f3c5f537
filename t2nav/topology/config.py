"""TSLC configuration."""

from __future__ import annotations

from dataclasses import dataclass

#: Trajectory modes of :class:`t2nav.topology.LoopDetector`: ``cumulative`` (Algorithm 1 as
#: written, the shipped lines'), ``window`` (the authors' code) and ``segments`` (issue 27: the
#: last ``segment_poses`` poses against stored segments that end before the current one begins).
MODES = ("cumulative", "window", "segments")
#: Point-set reductions for the cumulative mode.
REDUCTIONS = ("none", "epsnet")


@dataclass(frozen=True)
class TSLCConfig:
    """Hyper-parameters of topological loop closure (paper section 4.3 and 5.1).

    ``r``, ``eps_max_m``, ``tau_p``, ``theta_w``, ``interval_steps``, ``min_poses`` and the
    two weights are the paper's (tag ``paper`` after each field; ``design``: the kit's
    choice; ``train``: set by ``t2nav calibrate`` on the train split, see
    :class:`t2nav.agent.config.AgentConfig` for the agent's TSLC values). Everything else is
    a documented choice of this kit (see :mod:`t2nav.topology.detector`): the paper gives no
    R_search, no landscape grid, no trajectory mode and no rule against matching a signature
    with its own recent past.
    Introduced in notebook 02 (used in notebook 03).
    """

    r: float = 0.5  # paper: weight of the heading coordinate r * sin(theta), metres
    eps_max_m: float = 5.0  # paper: maximum Rips edge length; deaths are capped here
    tau_p: float = 0.1  # paper: minimum persistence d - b kept in PD1, metres
    theta_w: float = 2.0  # paper: detection threshold on the combined distance
    interval_steps: int = 10  # paper: a signature every this many steps
    min_poses: int = 10  # paper: no signature below this many poses
    w2_weight: float = 0.7  # paper
    landscape_weight: float = 0.3  # paper
    r_search_m: float = 3.0  # design: compare only with signatures stored this close
    landscape_layers: int = 3  # design: k in lambda_1..lambda_k
    landscape_t_min_m: float = 0.0  # design: landscape domain [t_min, eps_max_m]
    landscape_resolution: int = 100  # design: grid of the stored landscape (display only)
    mode: str = "cumulative"  # paper: "cumulative" (Algorithm 1), "window" or "segments" (MODES)
    window_poses: int = 30  # design: W, the window mode's number of recent poses
    segment_poses: int = 60  # design: the segments mode's stretch (stride: interval_steps)
    min_features: int = 1  # design: points needed in BOTH the current and the stored PD1
    exclude_recent_signatures: int = 3  # design: never match the last few stored signatures
    reduction: str = "none"  # design: "none" (exact) or "epsnet" (cumulative mode only)
    epsnet_radius_m: float = 0.3  # design: greedy eps-net radius in the embedded space
    epsnet_cap: int = 150  # design: the radius grows by epsnet_growth until the net fits
    epsnet_growth: float = 1.25  # design
    prune_with_bounds: bool = True  # design: skip exact W2 that the norm bounds decide

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"TSLCConfig.mode must be one of {MODES}, got {self.mode!r}")
        if self.reduction not in REDUCTIONS:
            raise ValueError(
                f"TSLCConfig.reduction must be one of {REDUCTIONS}, got {self.reduction!r}"
            )
        positive = ("eps_max_m", "theta_w", "r_search_m", "epsnet_radius_m")
        for name in positive:
            value = getattr(self, name)
            if not value > 0:
                raise ValueError(f"TSLCConfig.{name} must be > 0, got {value!r}")
        counts = ("interval_steps", "landscape_layers", "landscape_resolution", "window_poses")
        for name in counts + ("segment_poses",):
            value = getattr(self, name)
            if int(value) < 1:
                raise ValueError(f"TSLCConfig.{name} must be >= 1, got {value!r}")
        for name in ("tau_p", "w2_weight", "landscape_weight", "min_poses", "min_features"):
            value = getattr(self, name)
            if value < 0:
                raise ValueError(f"TSLCConfig.{name} must be >= 0, got {value!r}")
        if self.exclude_recent_signatures < 0:
            raise ValueError(
                "TSLCConfig.exclude_recent_signatures must be >= 0, "
                f"got {self.exclude_recent_signatures!r}"
            )
        if self.epsnet_cap < 3 or not self.epsnet_growth > 1:
            raise ValueError(
                f"TSLCConfig.epsnet_cap must be >= 3 and epsnet_growth > 1, got "
                f"{self.epsnet_cap!r} and {self.epsnet_growth!r}"
            )
        if not self.landscape_t_min_m < self.eps_max_m:
            raise ValueError(
                f"TSLCConfig.landscape_t_min_m must be < eps_max_m, got {self.landscape_t_min_m!r}"
            )
