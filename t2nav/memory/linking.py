"""Linking a new scene graph to the previous snapshot: temporal edges and tracks (section 4.2).

:class:`SnapshotLinker` turns each graph handed to :meth:`t2nav.memory.TemporalGraphMemory.add`
into a :class:`t2nav.memory.window.Snap` whose temporal edges point into the previous snapshot
and whose nodes carry track ids. It keeps the one piece of state linking needs: the previous
snapshot's features, normalised and in float64, and the next free track id.

- **Temporal edges.** Every pair (node ``i`` of the previous snapshot, node ``j`` of the new
  one) with ``sim > tau`` gets an edge
  ``(w_ij, dt) = (gamma * exp(-lam * ||f_i - f_j||), t - t_prev)``. Only consecutive
  snapshots are linked, as in the paper: an object missed for one snapshot starts a new track.
  Features are L2-normalised before ``||f_i - f_j||`` when ``normalize_features`` is on (the
  default, so ``lam`` does not depend on the encoder's scale; a zero vector stays zero).
  Edges are stored as arrays per snapshot, not as networkx edges, so that ``add`` stays a
  few vectorised numpy calls; :meth:`TemporalGraphMemory.to_networkx` builds the graph.
  Feature distances are computed for the linked pairs only (``sim > tau`` first), exactly
  when edges are sparse and as ``||a||^2 + ||b||^2 - 2 a.b`` (float64) when they are dense.
  The dense product uses ``np.einsum`` rather than ``@``: multithreaded BLAS on a busy 2-core
  machine took up to 48 ms for this 50 x 1280 x 50 product (0.34 ms when idle).
- **Tracks (not in the paper).** Which node at ``t`` is which node at ``t - 1`` comes from a
  one-to-one assignment among the temporal edges that maximises the summed similarity
  (``scipy.optimize.linear_sum_assignment`` with non-edges scored 0, which is a maximum-weight
  bipartite matching because every edge scores > tau >= 0). ``assignment="joint"`` scores
  edges by ``sim * exp(-lam * Delta)`` instead. An unmatched node opens a new track id.

Introduced in notebook 01.
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
from scipy.optimize import linear_sum_assignment

from t2nav.memory.config import ASSIGNMENTS
from t2nav.memory.similarity import norm_distances, similarity
from t2nav.memory.snapshot import snapshot_arrays
from t2nav.memory.window import EMPTY_F, EMPTY_I, Snap

__all__ = ["SnapshotLinker"]


class SnapshotLinker:
    """Builds linked :class:`Snap` records, one per added scene graph.

    The parameters are those of :class:`t2nav.memory.TemporalGraphMemory`.

    Introduced in notebook 01.

    Parameters
    ----------
    gamma : float
        Temporal discount carried by every edge weight, in (0, 1).
    lam : float
        Appearance decay rate of edge weights, > 0, per unit feature distance.
    tau : float
        Minimum similarity for a temporal edge, in [0, 1].
    alpha : float
        Weight of label agreement in the similarity, in [0, 1].
    sigma_p : float
        Spatial decay length of the similarity, metres.
    normalize_features : bool
        L2-normalise features before their distances.
    assignment : {"similarity", "joint"}
        Score the one-to-one track assignment maximises.
    """

    def __init__(
        self,
        gamma: float,
        lam: float,
        tau: float,
        alpha: float,
        sigma_p: float,
        normalize_features: bool,
        assignment: str,
    ) -> None:
        if not 0.0 < gamma < 1.0:
            raise ValueError(f"gamma must be in (0, 1), got {gamma!r}")
        if not lam > 0.0:
            raise ValueError(f"lam must be > 0, got {lam!r}")
        if not 0.0 <= tau <= 1.0:
            raise ValueError(f"tau must be in [0, 1], got {tau!r}")
        if not 0.0 <= alpha <= 1.0:
            raise ValueError(f"alpha must be in [0, 1], got {alpha!r}")
        if not sigma_p > 0.0:
            raise ValueError(f"sigma_p must be > 0 metres, got {sigma_p!r}")
        if assignment not in ASSIGNMENTS:
            raise ValueError(f"assignment must be one of {ASSIGNMENTS}, got {assignment!r}")
        self.gamma = float(gamma)
        self.lam = float(lam)
        self.tau = float(tau)
        self.alpha = float(alpha)
        self.sigma_p = float(sigma_p)
        self.normalize_features = bool(normalize_features)
        self.assignment = assignment
        self.dim: int | None = None  # feature dimension, fixed by the first non-empty graph
        self.next_track = 0
        self._last_f64 = np.zeros((0, 0))
        self._last_sqn = EMPTY_F

    @property
    def feature_bytes(self) -> int:
        """Bytes of the previous snapshot's float64 features the linker holds."""
        return int(self._last_f64.nbytes)

    def link(self, snapshot: nx.Graph, t: float, last: Snap | None) -> tuple[Snap, list[int]]:
        """The :class:`Snap` of ``snapshot`` at time ``t``, linked to ``last`` (None: first).

        Returns
        -------
        (snap, new_tracks): the record (``seq`` unset: the window numbers it) and the track
        ids it opened.
        """
        nodes, pos, feat, labels = snapshot_arrays(snapshot, dim=self.dim)
        n = len(nodes)
        if n and self.dim is None:
            self.dim = int(feat.shape[1])
        f64 = feat.astype(np.float64)
        if self.normalize_features and n:
            norms = np.linalg.norm(f64, axis=1)
            f64 /= np.where(norms > 0.0, norms, 1.0)[:, None]
        sqn = np.einsum("nd,nd->n", f64, f64)
        s = Snap()
        s.t, s.graph, s.nodes = t, snapshot, nodes
        s.index = {node: i for i, node in enumerate(nodes)}
        s.pos, s.labels = pos, labels  # features stay in the graph; only the newest in float64
        s.prev = np.full(n, -1, dtype=np.int64)
        s.link_w = np.zeros(n)
        s.track = np.full(n, -1, dtype=np.int64)
        s.src, s.dst, s.w, s.sim = EMPTY_I, EMPTY_I, EMPTY_F, EMPTY_F
        s.dt = t - last.t if last is not None else math.nan
        if last is not None and n and len(last.nodes):
            self._edges(last, s, f64, sqn)
        new = np.flatnonzero(s.track < 0)
        s.track[new] = np.arange(self.next_track, self.next_track + new.size)
        self.next_track += int(new.size)
        self._last_f64, self._last_sqn = f64, sqn
        return s, s.track[new].tolist()

    def _edges(self, last: Snap, s: Snap, f64: np.ndarray, sqn: np.ndarray) -> None:
        sim = similarity(last.pos, last.labels, s.pos, s.labels, self.alpha, self.sigma_p)
        mask = sim > self.tau
        src, dst = np.nonzero(mask)
        if src.size == 0:
            return
        rows_any = np.flatnonzero(mask.any(axis=1))
        cols_any = np.flatnonzero(mask.any(axis=0))
        pos_r = np.searchsorted(rows_any, src)
        pos_c = np.searchsorted(cols_any, dst)
        prev_f = self._last_f64
        delta = np.zeros((rows_any.size, cols_any.size))
        if 4 * src.size <= delta.size:  # sparse edges: exact distances of the linked pairs only
            diff = prev_f[src] - f64[dst]
            delta[pos_r, pos_c] = np.sqrt(np.einsum("ed,ed->e", diff, diff))
        else:  # dense edges: all linked rows x columns at once, without BLAS threads
            a, b = prev_f[rows_any], f64[cols_any]
            delta = norm_distances(a, b, self._last_sqn[rows_any], sqn[cols_any])
        appear = np.exp(-self.lam * delta)
        sub_sim = sim[np.ix_(rows_any, cols_any)]
        sub_mask = mask[np.ix_(rows_any, cols_any)]
        score = sub_sim * appear if self.assignment == "joint" else sub_sim
        r, c = linear_sum_assignment(np.where(sub_mask, score, 0.0), maximize=True)
        keep = sub_mask[r, c]
        r, c = r[keep], c[keep]
        weight = self.gamma * appear
        s.src, s.dst = src, dst
        s.sim, s.w = sim[src, dst], weight[pos_r, pos_c]
        s.prev[cols_any[c]] = rows_any[r]
        s.track[cols_any[c]] = last.track[rows_any[r]]
        s.link_w[cols_any[c]] = weight[r, c]
