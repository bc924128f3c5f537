"""The window part of :class:`t2nav.memory.TemporalGraphMemory`: storage and read access.

Each snapshot in the window is kept as arrays (positions, labels, track ids, the index of the
node each continues, and its incoming temporal edges), next to the networkx graph it came
from. Features are not copied: they stay in the snapshot graphs, which the memory references
(do not modify a snapshot after adding it); only the newest snapshot's features are also held
by the linker, normalised and in float64, for linking the next one.

This module holds that record, its storage (append, drop the oldest, tracks) and the accessors
that only read it: times, snapshots, tracks, temporal edges and a networkx view of the whole
window. :mod:`t2nav.memory.linking` builds each :class:`Snap`, :mod:`t2nav.memory.temporal`
adds it, and :mod:`t2nav.memory.dynamics` derives velocities, predictions, retrieval and
consistency from the public accessors.

Introduced in notebook 01.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import networkx as nx
import numpy as np

__all__ = ["EMPTY_F", "EMPTY_I", "Snap", "SnapshotWindow"]

EMPTY_I = np.zeros(0, dtype=np.int64)
EMPTY_F = np.zeros(0, dtype=np.float64)


class Snap:
    """One snapshot in the window: its arrays, its track ids and its incoming edges.

    Introduced in notebook 01.
    """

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
    """The window of a :class:`t2nav.memory.TemporalGraphMemory`: storage and read access.

    Introduced in notebook 01.

    Parameters
    ----------
    K : int
        Snapshots kept, >= 1 (the caller drops the oldest once there are more).
    gamma : float
        Temporal discount per snapshot of age, in (0, 1).
    """

    def __init__(self, K: int, gamma: float) -> None:
        if isinstance(K, bool) or not isinstance(K, (int, np.integer)) or K < 1:
            raise ValueError(f"K must be an integer >= 1, got {K!r}")
        if not 0.0 < gamma < 1.0:
            raise ValueError(f"gamma must be in (0, 1), got {gamma!r}")
        self.K = int(K)
        self.gamma = float(gamma)
        self._window: deque[Snap] = deque()
        self._tracks: dict[int, deque[tuple[int, int]]] = {}  # track -> (snapshot seq, node)
        self._by_t: dict[float, int] = {}
        self._seq = 0

    def __len__(self) -> int:
        return len(self._window)

    # ------------------------------------------------------------------ storage
    @property
    def snaps(self) -> deque:
        """The :class:`Snap` records, oldest first (read them; do not modify them)."""
        return self._window

    def append(self, s: Snap) -> None:
        """Store ``s`` as the newest snapshot: number it and extend the tracks of its nodes."""
        s.seq = self._seq
        self._seq += 1
        tracks = self._tracks
        for i, tid in enumerate(s.track.tolist()):
            if tid in tracks:
                tracks[tid].append((s.seq, i))
            else:
                tracks[tid] = deque([(s.seq, i)])
        self._window.append(s)
        self._by_t[s.t] = s.seq

    def drop_oldest(self) -> Snap:
        """Remove and return the oldest snapshot, with every temporal edge out of it."""
        old = self._window.popleft()
        del self._by_t[old.t]
        for tid in old.track.tolist():
            dq = self._tracks[tid]
            dq.popleft()
            if not dq:
                del self._tracks[tid]
        head = self._window[0]  # its incoming edges came from the dropped snapshot
        head.src, head.dst, head.w, head.sim = EMPTY_I, EMPTY_I, EMPTY_F, EMPTY_F
        head.prev[:] = -1
        head.link_w[:] = 0.0
        head.dt = math.nan
        return old

    def newest(self) -> Snap:
        """The newest :class:`Snap`; ValueError if the window is empty."""
        if not self._window:
            raise ValueError("the memory is empty: add a snapshot first")
        return self._window[-1]

    def observations(self, track) -> list[tuple[Snap, int]]:
        """(snapshot, node index) of every observation of ``track``, oldest first."""
        obs = self._tracks.get(int(track)) if isinstance(track, (int, np.integer)) else None
        if obs is None:
            raise ValueError(f"track {track!r} is not in the window")
        first = self._window[0].seq
        return [(self._window[q - first], i) for q, i in obs]

    # ------------------------------------------------------------------ reading
    @property
    def n_tracks(self) -> int:
        """Number of tracks with an observation in the window."""
        return len(self._tracks)

    @property
    def times(self) -> np.ndarray:
        """(n,) float array: the time of every snapshot in the window, oldest first."""
        return np.array([s.t for s in self._window])

    def _snap_at(self, t) -> Snap:
        seq = self._by_t.get(float(t))
        if seq is None:
            raise ValueError(f"t={t!r} is not in the window (times {self.times.tolist()})")
        return self._window[seq - self._window[0].seq]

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

    def track_history(self, track) -> dict[str, Any]:
        """Observations of ``track``: ``t`` (n,), ``p`` (n, 3) metres, ``nodes``, ``labels``."""
        snaps = self.observations(track)
        return {
            "t": np.array([s.t for s, _ in snaps]),
            "p": np.array([s.pos[i] for s, i in snaps]).reshape(-1, 3),
            "nodes": [s.nodes[i] for s, i in snaps],
            "labels": [s.labels[i] for s, i in snaps],
        }

    @property
    def current_nodes(self) -> list:
        """Node keys of the newest snapshot, in the order of :meth:`predict`."""
        return list(self.newest().nodes)

    @property
    def current_positions(self) -> np.ndarray:
        """(N, 3) float64 positions of the newest snapshot's nodes, metres (a copy)."""
        return self.newest().pos.copy()

    @property
    def current_labels(self) -> np.ndarray:
        """(N,) labels of the newest snapshot's nodes."""
        return self.newest().labels.copy()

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
