"""TeRM readings: how a candidate's views become its belief, and what STOP needs (issue 27).

The paper gives TeRM's temporal edge ``(gamma * exp(-lam * Delta_ij), Delta t)`` but not how an
agent reads it. A reading is a registered component (kind ``term_reading``,
:mod:`t2nav.memory.components`) selected by ``TeRMConfig.reading``; the navigator sees only
:meth:`TeRMReading.belief` and :meth:`TeRMReading.stop_ok`.

- **frame_mean** (today's, the default, bit for bit): every perceived step folds its score in,
  ``b_t = (m b_{t-1} + s_t) / (m + 1)`` with ``m = w_edge * mass_{t-1}`` (``w_edge = gamma
  e^(-lam Delta)``, about 0.95 for an unchanged cached feature). The same cached feature comes
  back step after step, so after 10 steps the carried mass is about 8 and a close view weighs
  about 1/9 (notebook 01). STOP is never gated.
- **view_evidence** (:class:`ViewEvidence`): a view adds evidence only when it is new: a new
  encoding of the node (its feature changed), or a camera that moved more than
  ``view_move_m`` or whose bearing from the object turned more than ``view_turn_deg`` since the
  last counted view. A view that is not new replaces the score of the last counted one (the
  same evidence measured again adds no mass). The belief is the mean of the counted views'
  scores weighted by their temporal edge to the newest view,
  ``w_i = gamma^(t - t_i) * exp(-lam * Delta_i)`` if ``sim(p_i, p_t) > tau`` else 0, where
  ``Delta_i = ||f_i - f_t||_2`` is the paper's appearance distance between the encoding the
  view was scored with and the node's newest encoding (unit-normalised when
  ``normalize_features``), ``t - t_i`` is in steps and ``sim`` is TeRM's
  ``alpha 1[l_i = l_j] + (1 - alpha) exp(-||p_i - p_t|| / sigma_p)`` between the node's
  position then and now. A view without a feature has ``Delta = 0``. Shifting ``t`` scales
  every weight by the same factor, so a belief does not change between views.

:mod:`t2nav.memory.gates` adds ``multiview_gate`` and ``twin_aware`` on top of view_evidence.

Introduced in notebook 01.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from t2nav.memory.config import TeRMConfig

__all__ = ["FrameMean", "TeRMReading", "View", "ViewEvidence"]


class View(NamedTuple):
    """One perceived view of a goal-category candidate, as a reading receives it.

    Attributes
    ----------
    node : int, scene-graph node id
    position : (3,) float array, the node's position at this step, metres
    feature : (d,) float array or None, the node's current (cached) encoding
    label : the node's label
    score : float, this step's per-view match score in [0, 1]
    link : float, weight of the TeRM temporal edge continuing its track, -1.0 without one
    track : int or None, its TeRM track id
    camera_xy : (2,) float array or None, the camera's position, metres

    Introduced in notebook 01.
    """

    node: int
    position: np.ndarray
    feature: np.ndarray | None
    label: object
    score: float
    link: float
    track: int | None
    camera_xy: np.ndarray | None


class TeRMReading:
    """The interface the navigator reads, and the frame_mean arithmetic (today's).

    Parameters
    ----------
    config : TeRMConfig

    Introduced in notebook 01.
    """

    name = "frame_mean"

    def __init__(self, config: TeRMConfig | None = None) -> None:
        self.config = config if config is not None else TeRMConfig()
        self.reset(None)

    def reset(self, memory) -> None:
        """Forget every belief (a new episode); ``memory`` is the episode's TeRM window."""
        self.memory = memory
        self._node: dict[int, tuple[float, float, int]] = {}  # node -> (belief, mass, step)
        self._track: dict[int, tuple[float, float]] = {}  # TeRM track -> (belief, mass)

    def belief(self, node_id: int, default: float | None = None):
        """Current belief of ``node_id`` in [0, 1], ``default`` if never observed."""
        v = self._node.get(node_id)
        return default if v is None else v[0]

    def beliefs(self) -> dict[int, float]:
        """Every observed node's belief."""
        return {k: v[0] for k, v in self._node.items()}

    def mass(self, node_id: int) -> float:
        """Evidence mass carried by ``node_id``'s belief (0 if never observed)."""
        v = self._node.get(node_id)
        return 0.0 if v is None else v[1]

    def fold(self, step: int, view: View) -> float:
        """Fold one view into its node's belief and return the belief (frame_mean)."""
        s, w, tid, nid = float(view.score), view.link, view.track, view.node
        if tid is not None and w >= 0.0 and tid in self._track:
            b0, m0 = self._track[tid]
            m = w * m0
        elif nid in self._node:
            b0, m0, last = self._node[nid]
            m = m0 * self.config.gamma ** max(step - last, 1)
        else:
            b0, m = 0.0, 0.0
        b = (m * b0 + s) / (m + 1.0)
        self._node[nid] = (b, m + 1.0, step)
        if tid is not None:
            self._track[tid] = (b, m + 1.0)
        return b

    def stop_bound(self, node_id: int, close_score: float) -> float:
        """The highest verify threshold at which STOP at ``node_id`` may go ahead, beside
        ``belief >= threshold``: ``inf`` when the reading never objects, ``-inf`` when it
        objects at every threshold. Call it once per judged view (a reading may record it).

        ``close_score`` is the fresh per-view score of the close, re-encoded view. frame_mean
        never objects. A replay of a run at ``verify_score = inf`` passes threshold ``tau``
        exactly when ``min(belief, bound) >= tau``
        (:func:`t2nav.navigation.verification.replay_threshold`).
        """
        return math.inf

    def stop_ok(self, node_id: int, close_score: float, threshold: float) -> bool:
        """Whether STOP at ``node_id`` may go ahead at ``threshold`` (``stop_bound >= it``)."""
        return bool(self.stop_bound(node_id, close_score) >= float(threshold))


#: frame_mean is the interface's own arithmetic.
FrameMean = TeRMReading


class _Counted(NamedTuple):
    step: int
    score: float
    feature: np.ndarray | None  # the raw encoding (to tell a new one)
    unit: np.ndarray | None  # the encoding Delta is measured on
    camera_xy: np.ndarray | None
    position: np.ndarray


class ViewEvidence(TeRMReading):
    """Beliefs from distinct views weighted by their temporal edge (see the module docstring).

    Introduced in notebook 01.
    """

    name = "view_evidence"

    def reset(self, memory) -> None:
        super().reset(memory)
        self._views: dict[int, list[_Counted]] = {}
        self._label: dict[int, object] = {}

    def views(self, node_id: int) -> list[tuple[int, float]]:
        """``(step, score)`` of each counted view of ``node_id``, oldest first."""
        return [(v.step, v.score) for v in self._views.get(node_id, [])]

    def _unit(self, f: np.ndarray | None) -> np.ndarray | None:
        if f is None:
            return None
        f = np.asarray(f, dtype=np.float64)
        if not self.config.normalize_features:
            return f
        n = float(np.linalg.norm(f))
        return f / n if n > 0 else f

    def is_new(self, last: _Counted, view: View) -> bool:
        """Whether ``view`` is new against the last counted view of its node."""
        f = view.feature
        if (last.feature is None) != (f is None):
            return True
        if f is not None and not np.array_equal(last.feature, np.asarray(f)):
            return True  # a new encoding
        cam, old = view.camera_xy, last.camera_xy
        if cam is None or old is None:
            return False
        cam, old = np.asarray(cam, dtype=np.float64), np.asarray(old, dtype=np.float64)
        if float(np.hypot(*(cam - old))) > self.config.view_move_m:
            return True
        obj = np.asarray(view.position, dtype=np.float64)[:2]
        a, b = cam - obj, old - obj
        if float(np.hypot(*a)) == 0.0 or float(np.hypot(*b)) == 0.0:
            return False
        turn = abs(math.atan2(a[0] * b[1] - a[1] * b[0], float(a @ b)))
        return math.degrees(turn) > self.config.view_turn_deg

    def edge_weights(self, node_id: int, step: int) -> np.ndarray:
        """(n,) weights ``gamma^(step - t_i) exp(-lam Delta_i)`` (0 unlinked) of the counted
        views of ``node_id`` toward its newest one."""
        views = self._views.get(node_id, [])
        if not views:
            return np.zeros(0)
        cfg, now = self.config, views[-1]
        p_now = np.asarray(now.position, dtype=np.float64)
        out = np.zeros(len(views))
        for i, v in enumerate(views):
            d = float(np.linalg.norm(np.asarray(v.position, dtype=np.float64) - p_now))
            sim = cfg.alpha + (1.0 - cfg.alpha) * math.exp(-d / cfg.sigma_p_m)
            if i < len(views) - 1 and not sim > cfg.tau:
                continue
            delta = 0.0
            if v.unit is not None and now.unit is not None:
                delta = float(np.linalg.norm(v.unit - now.unit))
            out[i] = cfg.gamma ** (step - v.step) * math.exp(-cfg.lam * delta)
        return out

    def fold(self, step: int, view: View) -> float:
        """Count ``view`` if it is new (else refresh the last counted score); the belief."""
        nid = view.node
        views = self._views.setdefault(nid, [])
        self._label[nid] = view.label
        f = None if view.feature is None else np.array(view.feature)
        cam = None if view.camera_xy is None else np.array(view.camera_xy, dtype=np.float64)
        pos = np.asarray(view.position, dtype=np.float64).copy()
        if not views or self.is_new(views[-1], view):
            views.append(_Counted(int(step), float(view.score), f, self._unit(f), cam, pos))
        else:
            views[-1] = views[-1]._replace(score=float(view.score), position=pos)
        w = self.edge_weights(nid, step)
        s = np.array([v.score for v in views])
        b = float(w @ s / w.sum())
        self._node[nid] = (b, float(w.sum()), int(step))
        return b
