"""TeRM: temporal scene-graph memory (paper section 4.2). Introduced in notebook 01.

- :mod:`t2nav.memory.snapshot`: scene-graph snapshots from arrays (:func:`make_snapshot`).
- :mod:`t2nav.memory.similarity`: ``sim`` and the temporal edge weight, vectorised.
- :mod:`t2nav.memory.temporal`: :class:`TemporalGraphMemory`, adding snapshots; it owns a
  :class:`~t2nav.memory.linking.SnapshotLinker` (temporal edges, track assignment), a
  :class:`~t2nav.memory.window.SnapshotWindow` (storage, tracks, temporal edges) and a
  :class:`~t2nav.memory.dynamics.TrackDynamics` (velocity, prediction, retrieval, instance
  consistency) and forwards their accessors.
- :mod:`t2nav.memory.beliefs`: the belief rule the agent folds TeRM into (notebook 05), read
  the way ``TeRMConfig.reading`` names (:mod:`t2nav.memory.readings`, :mod:`t2nav.memory.gates`,
  registered in :mod:`t2nav.memory.components`).
- :mod:`t2nav.memory.plot`: figures for notebook 01.
- :mod:`t2nav.memory.config`: :class:`TeRMConfig` and the reasons for the defaults the paper
  leaves unset (alpha, sigma_p, lam, tau).
"""

from __future__ import annotations

from t2nav.memory import components  # noqa: F401  (registers the TeRM readings)
from t2nav.memory.config import ASSIGNMENTS, TeRMConfig
from t2nav.memory.similarity import (
    feature_distances,
    link_radius,
    norm_distances,
    similarity,
    temporal_edge_weight,
)
from t2nav.memory.snapshot import make_snapshot, node_table, snapshot_arrays
from t2nav.memory.temporal import TemporalGraphMemory

__all__ = [
    "ASSIGNMENTS",
    "TeRMConfig",
    "TemporalGraphMemory",
    "feature_distances",
    "link_radius",
    "make_snapshot",
    "node_table",
    "norm_distances",
    "similarity",
    "snapshot_arrays",
    "temporal_edge_weight",
]
