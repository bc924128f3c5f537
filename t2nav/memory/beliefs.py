"""TeRM in the loop: candidate beliefs that accumulate along temporal edges.

Every step the goal-category objects seen in the frame form a snapshot (position from this
frame's depth, the node's cached feature, label) for :class:`t2nav.memory.TemporalGraphMemory`,
and each gets a per-view match score from :mod:`t2nav.graphs.matching`.

- **TeRM on** (``use_term``): a candidate's belief is the evidence-weighted mean of its per-view
  scores along its track, ``b_t = (m * b_{t-1} + s_t) / (m + 1)`` with the carried mass
  ``m = w_edge * mass_{t-1}`` and ``w_edge = gamma * exp(-lam * ||f_i - f_j||)`` the weight of
  the temporal edge that continues the track. An edge needs ``sim > tau`` (label and position
  agree), so a view that places the object elsewhere or a different-looking crop carries
  little of the old belief; one misleading view moves the belief by at most ``1 / (m + 1)``.
  Tracks that break (the object left the view) resume from the scene-graph node's last belief
  with its mass decayed by ``gamma ** gap``: the scene graph's merge is the long-range link,
  TeRM's edges the short-range one.
- **TeRM off** (the baseline, UniGoal-like): the belief is the latest per-view score.
- **Readings** (issue 27): the rule above is the ``frame_mean`` reading
  (:mod:`t2nav.memory.readings`), the default; ``TeRMConfig.reading`` selects another
  registered one, and :meth:`CandidateBeliefs.stop_ok` is its condition on STOP.
- **Velocity.** ``predicted_xy`` extrapolates ``p + k v`` with TeRM's track velocity (span 5
  snapshots) only when the speed exceeds ``min_speed_m_per_step`` (5 cm per step): in a
  static house depth noise alone gives small non-zero velocities, and extrapolating them
  would drag the target off a still object.

Introduced in notebook 05.
"""

from __future__ import annotations

import math

import numpy as np

from t2nav.core.registry import lookup
from t2nav.memory.config import TeRMConfig
from t2nav.memory.readings import View
from t2nav.memory.snapshot import make_snapshot
from t2nav.memory.temporal import TemporalGraphMemory

__all__ = ["CandidateBeliefs"]


class CandidateBeliefs:
    """Per-candidate beliefs, with or without TeRM, read the way ``config.reading`` names.

    Parameters
    ----------
    use_term : bool
    config : TeRMConfig
    min_speed_m_per_step : float, velocity gate for prediction

    Attributes
    ----------
    reading : TeRMReading, the registered reading of ``config.reading`` (TeRM on)

    Introduced in notebook 05.
    """

    def __init__(
        self, use_term: bool, config: TeRMConfig | None = None, min_speed_m_per_step: float = 0.05
    ) -> None:
        self.use_term = bool(use_term)
        self.config = config if config is not None else TeRMConfig()
        self.min_speed = float(min_speed_m_per_step)
        self.reading = lookup("term_reading", self.config.reading)(self.config)
        self.reset()

    def reset(self) -> None:
        """Forget every belief and track (a new episode)."""
        self.memory = TemporalGraphMemory.from_config(self.config) if self.use_term else None
        self.reading.reset(self.memory)
        self._latest: dict[int, tuple[float, int]] = {}  # TeRM off: node -> (score, step)
        self._view: dict[int, float] = {}  # node -> its last per-view score
        self._node_track: dict[int, int] = {}

    def belief(self, node_id: int, default: float | None = None):
        """Current belief of ``node_id`` in [0, 1], ``default`` if never observed."""
        if self.use_term:
            return self.reading.belief(node_id, default)
        v = self._latest.get(node_id)
        return default if v is None else v[0]

    def beliefs(self) -> dict[int, float]:
        """Every observed node's belief."""
        if self.use_term:
            return self.reading.beliefs()
        return {k: v[0] for k, v in self._latest.items()}

    def mass(self, node_id: int) -> float:
        """Evidence mass carried by ``node_id``'s belief (0 if never observed)."""
        if self.use_term:
            return self.reading.mass(node_id)
        return 1.0 if node_id in self._latest else 0.0

    def view_score(self, node_id: int, default: float = 0.0) -> float:
        """The per-view score of ``node_id``'s last observed view (the fresh close score when
        the navigator judges it), ``default`` if never observed.

        Introduced in notebook 01.
        """
        return float(self._view.get(node_id, default))

    def stop_ok(self, node_id: int, close_score: float, threshold: float) -> bool:
        """The reading's condition on STOP at ``node_id`` beside ``belief >= threshold``
        (always True without TeRM and for frame_mean).

        Introduced in notebook 01.
        """
        if not self.use_term:
            return True
        return bool(self.reading.stop_ok(node_id, close_score, threshold))

    def stop_bound(self, node_id: int, close_score: float) -> float:
        """The highest verify threshold at which the reading lets STOP at ``node_id`` go ahead
        (``inf`` without TeRM and for frame_mean;
        :meth:`t2nav.memory.readings.TeRMReading.stop_bound`).

        Introduced in notebook 01.
        """
        if not self.use_term:
            return math.inf
        return float(self.reading.stop_bound(node_id, close_score))

    def update(self, step: int, observations, camera_xy=None) -> dict[int, float]:
        """Fold one step's per-view scores in.

        Parameters
        ----------
        step : int
        observations : list of (node_id, position (3,), feature (d,) or None, label, score)
        camera_xy : (2,) float array or None, the camera's position, metres (the readings
            that count distinct views read it; frame_mean does not)

        Returns
        -------
        dict node_id -> belief for the observed nodes.
        """
        out: dict[int, float] = {}
        for nid, _, _, _, s in observations:
            self._view[nid] = float(s)
        if not self.use_term:
            for nid, _, _, _, s in observations:
                self._latest[nid] = (float(s), step)
                out[nid] = float(s)
            return out
        obs = [o for o in observations if o[2] is not None]
        links: dict[int, float] = {}
        tracks: dict[int, int] = {}
        if obs:
            g = make_snapshot(
                np.array([o[1] for o in obs], dtype=np.float64),
                np.array([o[2] for o in obs], dtype=np.float32),
                [o[3] for o in obs],
                ids=[o[0] for o in obs],
            )
            res = self.memory.add(g, t=float(step))
            wmap = {(int(a), int(b)): float(w) for (a, b), w in zip(res["edges"], res["weight"])}
            for j, o in enumerate(obs):
                tracks[o[0]] = int(res["track"][j])
                p = int(res["prev"][j])
                links[o[0]] = wmap.get((p, j), 0.0) if p >= 0 else -1.0
        for nid, pos, feat, label, s in observations:
            tid = tracks.get(nid)
            view = View(nid, pos, feat, label, float(s), links.get(nid, -1.0), tid, camera_xy)
            out[nid] = self.reading.fold(step, view)
            if tid is not None:
                self._node_track[nid] = tid
        return out

    def decision_scores(self, scores: dict[int, float]) -> dict[int, float]:
        """The scores the agent decides on: TeRM beliefs (a node never observed keeps its
        current score) with TeRM on, this step's ``scores`` (node id -> score) without.

        Introduced in notebook 05.
        """
        if self.use_term:
            return {k: self.belief(k, v) for k, v in scores.items()}
        return dict(scores)

    def predicted_xy(self, node_id: int, position: np.ndarray, k: float) -> np.ndarray:
        """Where to look for ``node_id`` in ``k`` steps: TeRM's ``p + k v`` when it moves."""
        pos = np.asarray(position, dtype=np.float64)
        if not self.use_term or node_id not in self._node_track or len(self.memory) == 0:
            return pos[:2]
        tid = self._node_track[node_id]
        try:
            v = self.memory.velocity(tid, span=5)
        except (KeyError, ValueError):
            return pos[:2]
        if v is None or float(np.linalg.norm(v[:2])) < self.min_speed:
            return pos[:2]
        return pos[:2] + k * np.asarray(v)[:2]
