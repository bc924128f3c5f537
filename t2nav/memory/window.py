"""The window part of :class:`t2nav.memory.TemporalGraphMemory`: storage and read access.

Each snapshot in the window is kept as arrays (positions, labels, track ids, the index of the
node each continues, and its incoming temporal edges), next to the networkx graph it came
from. Features are not copied: they stay in the snapshot graphs, which the memory references
(do not modify a snapshot after adding it); only the newest snapshot's features are also held,
normalised and in float64, for linking the next one.

This module holds that record and the accessors that only read it: times, snapshots, tracks,
temporal edges, a networkx view of the whole window and the memory-size report.
:mod:`t2nav.memory.temporal` adds snapshots; :mod:`t2nav.memory.dynamics` derives velocities,
predictions, retrieval and consistency.

Introduced in notebook 01.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import networkx as nx
import numpy as np

__all__ = ["SnapshotWindow"]

EMPTY_I = np.zeros(0, dtype=np.int64)
EMPTY_F = np.zeros(0, dtype=np.float64)


class Snap:
    """One snapshot in the window: its arrays, its track ids and its incoming edges."""

    __slots__ = (
        "seq",
        "t",
        "graph",
        "nodes",
        "index",
        "pos",
        "labels",
        "track",
        "prev",
        "link_w",
        "src",
        "dst",
        "w",
        "sim",
        "dt",
    )

    def nbytes(self) -> int:
        arrays = (self.pos, self.track, self.prev, self.link_w)
        arrays += (self.src, self.dst, self.w, self.sim)
        return int(sum(a.nbytes for a in arrays)) + self.labels.nbytes


class SnapshotWindow:
    """Read access to the window of a :class:`t2nav.memory.TemporalGraphMemory`.

    Subclasses fill ``_window`` (a deque of :class:`Snap`, oldest first), ``_tracks``
    ({track id: deque of (snapshot seq, node index)}), ``_by_t`` ({t: seq}), ``gamma``,
    ``K`` and ``_dim``.
    """

    gamma: float
    K: int
    _window: deque
    _tracks: dict
    _by_t: dict
    _dim: int | None
    _last_f64: np.ndarray

    def __len__(self) -> int:
        return len(self._window)

    @property
    def times(self) -> np.ndarray:
        """(n,) float array: the time of every snapshot in the window, oldest first."""
        return np.array([s.t for s in self._window])

    def _snap_at(self, t) -> Snap:
        seq = self._by_t.get(float(t))
        if seq is None:
            raise ValueError(f"t={t!r} is not in the window (times {self.times.tolist()})")
        return self._window[seq - self._window[0].seq]

    def _newest(self) -> Snap:
        if not self._window:
            raise ValueError("the memory is empty: add a snapshot first")
        return self._window[-1]

    def snapshot(self, t) -> nx.Graph:
        """The scene graph added at time ``t``."""
        return self._snap_at(t).graph

    def snapshot_weights(self) -> np.ndarray:
        """(n,) float array ``gamma^k`` of each snapshot, oldest first (newest has k = 0)."""
        return self.gamma ** np.arange(len(self._window) - 1, -1, -1, dtype=float)

    def track_of(self, t, node) -> int:
        """Track id of ``node`` of the snapshot at time ``t``."""
        s = self._snap_at(t)
        if node not in s.index:
            raise ValueError(f"node {node!r} is not in the snapshot at t={t!r}")
        return int(s.track[s.index[node]])

    @property
    def tracks(self) -> dict[int, list[tuple[float, Any]]]:
        """{track id: [(t, node key), ...] oldest first} for every track in the window."""
        first = self._window[0].seq if self._window else 0
        w = self._window
        return {
            tid: [(w[q - first].t, w[q - first].nodes[i]) for q, i in obs]
            for tid, obs in self._tracks.items()
        }

    def _track(self, track) -> deque:
        obs = self._tracks.get(int(track)) if isinstance(track, (int, np.integer)) else None
        if obs is None:
            raise ValueError(f"track {track!r} is not in the window")
        return obs

    def track_history(self, track) -> dict[str, Any]:
        """Observations of ``track``: ``t`` (n,), ``p`` (n, 3) metres, ``nodes``, ``labels``."""
        obs = self._track(track)
        first = self._window[0].seq
        snaps = [(self._window[q - first], i) for q, i in obs]
        return {
            "t": np.array([s.t for s, _ in snaps]),
            "p": np.array([s.pos[i] for s, i in snaps]).reshape(-1, 3),
            "nodes": [s.nodes[i] for s, i in snaps],
            "labels": [s.labels[i] for s, i in snaps],
        }

    @property
    def current_nodes(self) -> list:
        """Node keys of the newest snapshot, in the order of :meth:`predict`."""
        return list(self._newest().nodes)

    @property
    def current_positions(self) -> np.ndarray:
        """(N, 3) float64 positions of the newest snapshot's nodes, metres (a copy)."""
        return self._newest().pos.copy()

    @property
    def current_labels(self) -> np.ndarray:
        """(N,) labels of the newest snapshot's nodes."""
        return self._newest().labels.copy()

    def temporal_edges(self, t) -> dict[str, Any]:
        """Edges from the snapshot before ``t`` into the one at ``t``.

        Returns
        -------
        dict with ``pairs`` [(previous node key, node key)], ``similarity`` (E,),
        ``weight`` (E,) as added, ``decayed_weight`` (E,) ``gamma^age * weight``, ``dt``,
        ``assigned`` (E,) bool: the edge continues a track.
        """
        s = self._snap_at(t)
        q = s.seq - self._window[0].seq
        prev_nodes = self._window[q - 1].nodes if q > 0 else []
        age = self._window[-1].seq - s.seq
        return {
            "pairs": [(prev_nodes[i], s.nodes[j]) for i, j in zip(s.src, s.dst)],
            "similarity": s.sim,
            "weight": s.w,
            "decayed_weight": self.gamma**age * s.w,
            "dt": s.dt,
            "assigned": s.prev[s.dst] == s.src if s.src.size else np.zeros(0, bool),
        }

    def to_networkx(self) -> nx.Graph:
        """The whole window as one graph with nodes ``(t, node)``.

        Nodes carry ``p``, ``f`` (the snapshot's own, not normalised), ``l``, ``det_id``,
        ``track``; spatial edges keep the snapshot's attributes plus ``kind="spatial"``;
        temporal edges carry
        ``kind="temporal"``, ``weight``, ``decayed_weight``, ``dt``, ``sim``, ``assigned``.
        """
        g = nx.Graph()
        for s in self._window:
            for i, node in enumerate(s.nodes):
                det = s.graph.nodes[node].get("det_id")
                g.add_node(
                    (s.t, node),
                    p=s.pos[i],
                    f=s.graph.nodes[node]["f"],
                    l=s.labels[i],
                    det_id=det,
                    track=int(s.track[i]),
                )
            for u, v, data in s.graph.edges(data=True):
                g.add_edge((s.t, u), (s.t, v), kind="spatial", **data)
            if s.src.size:
                e = self.temporal_edges(s.t)
                t0 = self._window[s.seq - self._window[0].seq - 1].t
                for k, (u, v) in enumerate(e["pairs"]):
                    g.add_edge(
                        (t0, u),
                        (s.t, v),
                        kind="temporal",
                        weight=float(e["weight"][k]),
                        decayed_weight=float(e["decayed_weight"][k]),
                        dt=s.dt,
                        sim=float(e["similarity"][k]),
                        assigned=bool(e["assigned"][k]),
                    )
        return g

    def memory_report(self) -> dict[str, Any]:
        """Size of the window: counts and bytes.

        Returns
        -------
        dict with ``n_snapshots``, ``K``, ``n_nodes``, ``n_temporal_edges``, ``n_tracks``,
        ``feature_dim``, ``array_bytes`` (the memory's own arrays, including the newest
        snapshot's float64 features) and
        ``snapshot_feature_bytes`` (features still referenced by the stored graphs).
        """
        graph_bytes = 0
        for s in self._window:
            for _, d in s.graph.nodes(data=True):
                graph_bytes += np.asarray(d["f"]).nbytes
        return {
            "n_snapshots": len(self._window),
            "K": self.K,
            "n_nodes": int(sum(len(s.nodes) for s in self._window)),
            "n_temporal_edges": int(sum(s.src.size for s in self._window)),
            "n_tracks": len(self._tracks),
            "feature_dim": self._dim,
            "array_bytes": int(sum(s.nbytes() for s in self._window) + self._last_f64.nbytes),
            "snapshot_feature_bytes": int(graph_bytes),
        }
