"""TemporalGraphMemory: TeRM's sliding window of scene graphs (paper section 4.2).

What it does, and the choices the paper leaves open:

- **Window.** The last ``K`` snapshots are kept; adding snapshot ``K + 1`` drops the oldest
  and every temporal edge into or out of it, so memory is bounded by ``K`` snapshots.
  Snapshot ages ``k = 0, 1, ...`` count snapshots back from the newest (the paper's
  ``G_{t-k}``) and weigh ``gamma^k``.
- **Temporal edges and tracks.** :meth:`TemporalGraphMemory.add` links each new snapshot to
  the previous one: an edge for every pair with ``sim > tau``, weighted
  ``gamma * exp(-lam * ||f_i - f_j||)``, and a one-to-one track assignment among the edges
  (:mod:`t2nav.memory.linking` gives the formulas and the choices the paper leaves open).
- **Composition.** The memory owns three parts and forwards their accessors, so callers use
  the memory alone: a :class:`t2nav.memory.linking.SnapshotLinker` (``linker``: temporal edges
  and track ids of each new graph), a :class:`t2nav.memory.window.SnapshotWindow` (``window``:
  storage, tracks, temporal edges, the networkx view) and a
  :class:`t2nav.memory.dynamics.TrackDynamics` (``dynamics``: velocity, prediction, retrieval,
  instance consistency, documented there).

Introduced in notebook 01.
"""

from __future__ import annotations

import math
from typing import Any

import networkx as nx
import numpy as np

from t2nav.memory.config import TeRMConfig
from t2nav.memory.dynamics import TrackDynamics
from t2nav.memory.linking import SnapshotLinker
from t2nav.memory.window import SnapshotWindow

__all__ = ["TemporalGraphMemory"]


class TemporalGraphMemory:
    """Sliding window of the last ``K`` scene-graph snapshots with temporal edges and tracks.

    Parameters
    ----------
    K : int
        Snapshots kept, >= 1 (paper: 100).
    gamma : float
        Temporal discount per snapshot of age, in (0, 1) (paper: 0.95).
    lam : float
        Appearance decay rate of edge weights, > 0, per unit feature distance.
    tau : float
        Minimum similarity for a temporal edge, in [0, 1] (edges need ``sim > tau``).
    alpha : float
        Weight of label agreement in the similarity, in [0, 1].
    sigma_p : float
        Spatial decay length of the similarity, metres.
    normalize_features : bool
        L2-normalise features before their distances (default True).
    assignment : {"similarity", "joint"}
        Score the one-to-one track assignment maximises.

    Attributes
    ----------
    linker : SnapshotLinker
        Builds each added graph's record: temporal edges into the previous one, track ids.
    window : SnapshotWindow
        The stored snapshots (read them; the memory adds and drops).
    dynamics : TrackDynamics
        Velocity, prediction, retrieval and consistency over ``window``.

    Introduced in notebook 01.
    """

    def __init__(
        self,
        K: int = TeRMConfig.K,
        gamma: float = TeRMConfig.gamma,
        lam: float = TeRMConfig.lam,
        tau: float = TeRMConfig.tau,
        alpha: float = TeRMConfig.alpha,
        sigma_p: float = TeRMConfig.sigma_p_m,
        normalize_features: bool = TeRMConfig.normalize_features,
        assignment: str = TeRMConfig.assignment,
    ) -> None:
        self.window = SnapshotWindow(K=K, gamma=gamma)  # checks K and gamma; the linker the rest
        self.linker = SnapshotLinker(
            gamma, lam, tau, alpha, sigma_p, normalize_features, assignment=assignment
        )
        self.dynamics = TrackDynamics(self.window)

    @classmethod
    def from_config(cls, config: TeRMConfig) -> TemporalGraphMemory:
        """Build a memory from a :class:`t2nav.memory.TeRMConfig`."""
        return cls(
            K=config.K,
            gamma=config.gamma,
            lam=config.lam,
            tau=config.tau,
            alpha=config.alpha,
            sigma_p=config.sigma_p_m,
            normalize_features=config.normalize_features,
            assignment=config.assignment,
        )

    # ------------------------------------------------------------------ parameters (read-only)
    @property
    def K(self) -> int:
        """Snapshots kept."""
        return self.window.K

    @property
    def gamma(self) -> float:
        """Temporal discount per snapshot of age."""
        return self.window.gamma

    @property
    def lam(self) -> float:
        """Appearance decay rate of edge weights, per unit feature distance."""
        return self.linker.lam

    @property
    def tau(self) -> float:
        """Minimum similarity for a temporal edge."""
        return self.linker.tau

    @property
    def alpha(self) -> float:
        """Weight of label agreement in the similarity."""
        return self.linker.alpha

    @property
    def sigma_p(self) -> float:
        """Spatial decay length of the similarity, metres."""
        return self.linker.sigma_p

    @property
    def normalize_features(self) -> bool:
        """Whether features are L2-normalised before their distances."""
        return self.linker.normalize_features

    @property
    def assignment(self) -> str:
        """Score the one-to-one track assignment maximises."""
        return self.linker.assignment

    def __len__(self) -> int:
        return len(self.window)

    # ------------------------------------------------------------------ adding
    def add(self, snapshot: nx.Graph, t: float) -> dict[str, Any]:
        """Add the snapshot observed at time ``t``, link it to the previous one, assign tracks.

        Parameters
        ----------
        snapshot : networkx.Graph
            Nodes with ``p`` (3,) metres, ``f`` (d,), ``l`` (see :func:`make_snapshot`).
        t : float
            Time step of the snapshot; strictly larger than the previous one.

        Returns
        -------
        dict with
            ``t``, ``dt`` (None for the first snapshot), ``nodes`` (node keys, in order),
            ``edges`` (E, 2) int array of (previous-node index, new-node index),
            ``similarity`` (E,), ``weight`` (E,) the edges' ``gamma * exp(-lam * Delta)``,
            ``track`` (N,) int track id per node, ``prev`` (N,) int index of the node it
            continues (-1 = new track), ``assignment`` {node key: track id},
            ``new_tracks`` list of track ids opened, ``dropped_t`` time of the snapshot that
            left the window (or None).
        """
        t = self._check_time(t)
        last = self.window.snaps[-1] if len(self) else None
        s, new_tracks = self.linker.link(snapshot, t, last)
        self.window.append(s)
        out = {
            "t": t,
            "dt": None if last is None else s.dt,
            "nodes": s.nodes,
            "edges": np.stack([s.src, s.dst], axis=1),
            "similarity": s.sim,
            "weight": s.w,
            "track": s.track.copy(),
            "prev": s.prev.copy(),
            "assignment": dict(zip(s.nodes, s.track.tolist())),
            "new_tracks": new_tracks,
        }
        out["dropped_t"] = self.window.drop_oldest().t if len(self) > self.K else None
        return out

    def _check_time(self, t) -> float:
        try:
            t = float(t)
        except (TypeError, ValueError):
            raise ValueError(f"t must be a number, got {t!r}") from None
        if not math.isfinite(t):
            raise ValueError(f"t must be finite, got {t!r}")
        if len(self) and t <= self.window.snaps[-1].t:
            raise ValueError(f"t must increase: got t={t} after t={self.window.snaps[-1].t}")
        return t

    def memory_report(self) -> dict[str, Any]:
        """Size of the window: counts and bytes.

        Returns
        -------
        dict with ``n_snapshots``, ``K``, ``n_nodes``, ``n_temporal_edges``, ``n_tracks``,
        ``feature_dim``, ``array_bytes`` (the memory's own arrays, including the newest
        snapshot's float64 features) and
        ``snapshot_feature_bytes`` (features still referenced by the stored graphs).
        """
        snaps = self.window.snaps
        graph_bytes = 0
        for s in snaps:
            for _, d in s.graph.nodes(data=True):
                graph_bytes += np.asarray(d["f"]).nbytes
        return {
            "n_snapshots": len(self),
            "K": self.K,
            "n_nodes": int(sum(len(s.nodes) for s in snaps)),
            "n_temporal_edges": int(sum(s.src.size for s in snaps)),
            "n_tracks": self.window.n_tracks,
            "feature_dim": self.linker.dim,
            "array_bytes": int(sum(s.nbytes() for s in snaps) + self.linker.feature_bytes),
            "snapshot_feature_bytes": int(graph_bytes),
        }

    # ------------------------------------------------------------------ reading the window
    @property
    def n_tracks(self) -> int:
        """Number of tracks with an observation in the window."""
        return self.window.n_tracks

    @property
    def times(self) -> np.ndarray:
        """(n,) float array: the time of every snapshot in the window, oldest first."""
        return self.window.times

    @property
    def tracks(self) -> dict[int, list[tuple[float, Any]]]:
        """{track id: [(t, node key), ...] oldest first}; see :attr:`SnapshotWindow.tracks`."""
        return self.window.tracks

    @property
    def current_nodes(self) -> list:
        """Node keys of the newest snapshot, in the order of :meth:`predict`."""
        return self.window.current_nodes

    @property
    def current_positions(self) -> np.ndarray:
        """(N, 3) float64 positions of the newest snapshot's nodes, metres (a copy)."""
        return self.window.current_positions

    @property
    def current_labels(self) -> np.ndarray:
        """(N,) labels of the newest snapshot's nodes."""
        return self.window.current_labels

    def snapshot(self, t) -> nx.Graph:
        """The scene graph added at time ``t``."""
        return self.window.snapshot(t)

    def snapshot_weights(self) -> np.ndarray:
        """(n,) float array ``gamma^k`` of each snapshot, oldest first (newest has k = 0)."""
        return self.window.snapshot_weights()

    def track_of(self, t, node) -> int:
        """Track id of ``node`` of the snapshot at time ``t``."""
        return self.window.track_of(t, node)

    def track_history(self, track) -> dict[str, Any]:
        """Observations of ``track``; see :meth:`SnapshotWindow.track_history`."""
        return self.window.track_history(track)

    def temporal_edges(self, t) -> dict[str, Any]:
        """Edges into the snapshot at ``t``; see :meth:`SnapshotWindow.temporal_edges`."""
        return self.window.temporal_edges(t)

    def to_networkx(self) -> nx.Graph:
        """The whole window as one graph; see :meth:`SnapshotWindow.to_networkx`."""
        return self.window.to_networkx()

    # ------------------------------------------------------------------ dynamics of the tracks
    def velocity(self, track, span: int = 1) -> np.ndarray | None:
        """(3,) velocity of a track or None; see :meth:`TrackDynamics.velocity`."""
        return self.dynamics.velocity(track, span=span)

    def velocities(self, span: int = 1) -> np.ndarray:
        """(N, 3) velocities of the newest snapshot's nodes; see :class:`TrackDynamics`."""
        return self.dynamics.velocities(span=span)

    def predict(self, k: float, span: int = 1) -> np.ndarray:
        """(N, 3) positions ``p + k * v`` after ``k`` time units; see :class:`TrackDynamics`."""
        return self.dynamics.predict(k, span=span)

    def retrieve(self, label, t_min=None, t_max=None) -> list[tuple[float, np.ndarray]]:
        """All ``(t, p)`` of ``label`` with ``t_min <= t <= t_max``; see :class:`TrackDynamics`."""
        return self.dynamics.retrieve(label, t_min=t_min, t_max=t_max)

    def retrieve_tracks(self, label, t_min=None, t_max=None) -> dict[int, tuple[float, Any]]:
        """``{track: (t, det_id)}`` of each track of ``label``; see :class:`TrackDynamics`."""
        return self.dynamics.retrieve_tracks(label, t_min=t_min, t_max=t_max)

    def consistency(self, track, normalize: bool = False) -> float:
        """Decayed evidence ``sum gamma^age * w`` of a track; see :class:`TrackDynamics`."""
        return self.dynamics.consistency(track, normalize=normalize)

    def current_consistency(self, normalize: bool = False) -> np.ndarray:
        """(N,) :meth:`consistency` of each node of the newest snapshot."""
        return self.dynamics.current_consistency(normalize=normalize)
