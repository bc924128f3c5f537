"""Velocity, prediction, retrieval and instance consistency over a snapshot window.

:class:`TrackDynamics` reads a :class:`t2nav.memory.window.SnapshotWindow` through its public
accessors only (``observations``, ``newest``, ``snaps``, ``gamma``, ``len``) and turns the
stored tracks into the paper's outputs (section 4.2, "Velocity Estimations");
:class:`t2nav.memory.TemporalGraphMemory` owns one and forwards to it.

- **Velocity.** ``v = (p^t - p^{t-1}) / dt`` along a track. The paper prints
  ``p^t - p^{t-1} / dt``; the missing parentheses are an erratum (as printed only the
  older position would be divided). ``span = n > 1`` uses the observation ``n`` snapshots back
  (or the track's oldest one in the window), averaging out position noise; ``span = 1`` is the
  paper. The paper indexes velocity by label (``v_{l_i}``); the kit keeps one per track,
  since two chairs do not share a velocity.
- **Prediction.** ``p + k * v`` for the nodes of the newest snapshot; nodes without a velocity
  (new tracks) stay where they are.
- **Retrieval.** Every ``(t, p)`` of a label in a time window; by track, the newest
  observation of each track of a label (:meth:`TrackDynamics.retrieve_tracks`).
- **Consistency (the agent's instance score).** The decayed, accumulated evidence of a track:
  ``sum over the track's assigned edges of gamma^age * w``, where ``age`` is the age of the
  edge's newer snapshot and ``w`` already carries one ``gamma``. A track seen once scores 0;
  one matched in every snapshot with identical appearance approaches ``gamma / (1 - gamma)``.
  ``normalize=True`` divides by the largest value possible with the window's current length.

Introduced in notebook 01.
"""

from __future__ import annotations

import math

import numpy as np

from t2nav.memory.window import SnapshotWindow

__all__ = ["TrackDynamics"]


class TrackDynamics:
    """Motion, retrieval and consistency of the tracks stored in a window.

    Introduced in notebook 01.

    Parameters
    ----------
    window : SnapshotWindow
        The window read (never modified); the owner adds and drops its snapshots.
    """

    def __init__(self, window: SnapshotWindow) -> None:
        self.window = window

    def velocity(self, track, span: int = 1) -> np.ndarray | None:
        """Velocity ``(p^t - p^{t-span}) / (t - t_{-span})`` of a track, or None if seen once.

        The paper prints ``p^t - p^{t-1} / dt`` (missing parentheses, an erratum); ``span = 1``
        is the intended formula. Units: metres per unit of ``t``.

        Returns
        -------
        (3,) float64 array or None.
        """
        span = self._check_span(span)
        obs = self.window.observations(track)
        if len(obs) < 2:
            return None
        (s1, i1), (s0, i0) = obs[-1], obs[-1 - min(span, len(obs) - 1)]
        return (s1.pos[i1] - s0.pos[i0]) / (s1.t - s0.t)

    @staticmethod
    def _check_span(span) -> int:
        if isinstance(span, bool) or not isinstance(span, (int, np.integer)) or span < 1:
            raise ValueError(f"span must be an integer >= 1, got {span!r}")
        return int(span)

    def velocities(self, span: int = 1) -> np.ndarray:
        """(N, 3) velocities of the newest snapshot's nodes (NaN rows: no velocity), m per t."""
        span = self._check_span(span)
        cur = self.window.newest()
        n = len(cur.nodes)
        back_p = np.full((n, 3), np.nan)
        back_t = np.full(n, np.nan)
        j = np.arange(n)
        snap = cur
        for k in range(1, min(span, len(self.window) - 1) + 1):
            older = self.window.snaps[-1 - k]
            j = np.where(j >= 0, snap.prev[np.maximum(j, 0)], -1) if n else j
            ok = j >= 0
            if not ok.any():
                break
            back_p[ok] = older.pos[j[ok]]
            back_t[ok] = older.t
            snap = older
        return (cur.pos - back_p) / (cur.t - back_t)[:, None]

    def predict(self, k: float, span: int = 1) -> np.ndarray:
        """Positions ``p + k * v`` of the newest snapshot's nodes after ``k`` time units.

        Nodes without a velocity (tracks seen once) stay where they are.

        Returns
        -------
        (N, 3) float64 array, metres, in the newest snapshot's node order.
        """
        if not (isinstance(k, (int, float, np.integer, np.floating)) and k >= 0):
            raise ValueError(f"k must be a number >= 0, got {k!r}")
        v = np.nan_to_num(self.velocities(span), nan=0.0)
        return self.window.newest().pos + float(k) * v

    def retrieve(self, label, t_min=None, t_max=None) -> list[tuple[float, np.ndarray]]:
        """All ``(t, p)`` observations of ``label`` with ``t_min <= t <= t_max``, oldest first.

        ``p`` is a (3,) float64 copy in metres; None bounds are open.
        """
        lo = -math.inf if t_min is None else float(t_min)
        hi = math.inf if t_max is None else float(t_max)
        if lo > hi:
            raise ValueError(f"t_min must be <= t_max, got t_min={t_min!r}, t_max={t_max!r}")
        out = []
        for s in self.window.snaps:
            if lo <= s.t <= hi and len(s.nodes):
                for i in np.flatnonzero(s.labels == label):
                    out.append((s.t, s.pos[i].copy()))
        return out

    def retrieve_tracks(self, label, t_min=None, t_max=None) -> dict[int, tuple[float, object]]:
        """Retrieval by track: ``{track id: (t, id)}`` of the newest observation with
        ``t_min <= t <= t_max`` of every track of ``label`` (None bounds are open); ``id`` is
        the node's ``det_id`` (:func:`t2nav.memory.make_snapshot`; the agent passes
        scene-graph node ids), else its key.

        The track-level form of :meth:`retrieve` (the paper's temporal context retrieval), which
        the ``twin_aware`` reading reads (:mod:`t2nav.memory.gates`).
        """
        lo = -math.inf if t_min is None else float(t_min)
        hi = math.inf if t_max is None else float(t_max)
        if lo > hi:
            raise ValueError(f"t_min must be <= t_max, got t_min={t_min!r}, t_max={t_max!r}")
        out: dict[int, tuple[float, object]] = {}
        for s in self.window.snaps:
            if lo <= s.t <= hi and len(s.nodes):
                for i in np.flatnonzero(s.labels == label):
                    key = s.nodes[i]
                    out[int(s.track[i])] = (s.t, s.graph.nodes[key].get("det_id", key))
        return out

    def consistency(self, track, normalize: bool = False) -> float:
        """Decayed accumulated evidence ``sum gamma^age * w`` of a track's edges in the window.

        ``normalize=True`` divides by the value of a track matched in every snapshot of the
        window with identical appearance, giving a number in [0, 1].
        """
        obs = self.window.observations(track)
        newest = self.window.snaps[-1].seq
        total = 0.0
        for s, i in obs:
            total += self.window.gamma ** (newest - s.seq) * s.link_w[i]
        return total / self._max_consistency() if normalize else total

    def _max_consistency(self) -> float:
        n = len(self.window)
        if n < 2:
            return math.inf
        return float(np.sum(self.window.gamma ** np.arange(1, n)))

    def current_consistency(self, normalize: bool = False) -> np.ndarray:
        """(N,) :meth:`consistency` of the track of each node of the newest snapshot."""
        cur = self.window.newest()
        n = len(cur.nodes)
        total = cur.link_w.copy()
        j, snap = np.arange(n), cur
        for k in range(1, len(self.window)):
            j = np.where(j >= 0, snap.prev[np.maximum(j, 0)], -1) if n else j
            ok = j >= 0
            if not ok.any():
                break
            snap = self.window.snaps[-1 - k]
            total[ok] += self.window.gamma**k * snap.link_w[j[ok]]
        return total / self._max_consistency() if normalize else total
