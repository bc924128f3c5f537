"""TeRM readings that gate STOP: ``multiview_gate`` and ``twin_aware`` (issue 27).

Both keep :class:`t2nav.memory.readings.ViewEvidence`'s beliefs (distinct views weighted by
their temporal edge) and add a condition to STOP, beside the navigator's
``belief >= verify threshold``:

- **multiview_gate** (:class:`MultiviewGate`): the fresh close score (the re-encoded, framed
  view the navigator judges) is at or above the verify threshold, and at least ``gate_views``
  (k) distinct counted views of the node, linked to its newest view by a temporal edge
  (``sim > tau``), scored at or above ``gate_agree_score``. The close view is one of them.
- **twin_aware** (:class:`TwinAware`): TeRM's label-level retrieval (the paper's temporal
  context retrieval, :meth:`t2nav.memory.TemporalGraphMemory.retrieve_tracks`) lists every
  track of the goal's label in the window. A rival track scores high when its node's score (its
  own close score if it was judged, else its belief) is at least ``twin_high_score``. With a
  high rival, STOP needs the judged node's close score to beat every high rival's score by
  ``twin_margin``; with none, nothing is added. Rivals seen only outside the window (K
  snapshots) are not listed: that is what K bounds.

Introduced in notebook 01.
"""

from __future__ import annotations

import math

import numpy as np

from t2nav.memory.readings import ViewEvidence

__all__ = ["MultiviewGate", "TwinAware"]


class MultiviewGate(ViewEvidence):
    """view_evidence beliefs; STOP needs a fresh close score and k agreeing views.

    Introduced in notebook 01.
    """

    name = "multiview_gate"

    def agreeing_views(self, node_id: int) -> int:
        """Counted views of ``node_id`` linked to its newest one, scored >= gate_agree_score."""
        views = self._views.get(node_id, [])
        if not views:
            return 0
        linked = self.edge_weights(node_id, views[-1].step) > 0.0
        scores = np.array([v.score for v in views])
        return int(np.sum(linked & (scores >= self.config.gate_agree_score)))

    def stop_bound(self, node_id: int, close_score: float) -> float:
        """``close_score`` when :meth:`agreeing_views` ``>= gate_views``, else ``-inf``: STOP at
        a threshold needs the close score at or above it and k agreeing views."""
        if self.agreeing_views(node_id) >= int(self.config.gate_views):
            return float(close_score)
        return -math.inf


class TwinAware(ViewEvidence):
    """view_evidence beliefs; with a high rival of the same label, STOP needs a lead.

    Introduced in notebook 01.
    """

    name = "twin_aware"

    def reset(self, memory) -> None:
        super().reset(memory)
        self._close: dict[int, float] = {}

    def rival_scores(self, node_id: int) -> dict[int, float]:
        """{node id: score} of the other tracks of ``node_id``'s label in TeRM's window.

        A node judged before scores its close score, the others their belief.
        """
        label = self._label.get(node_id)
        if self.memory is None or label is None:
            return {}
        out: dict[int, float] = {}
        for _, (_, node) in self.memory.retrieve_tracks(label).items():
            node = int(node)
            if node == int(node_id) or node in out:
                continue
            score = self._close.get(node, self.belief(node))
            if score is not None:
                out[node] = float(score)
        return out

    def stop_bound(self, node_id: int, close_score: float) -> float:
        """``inf`` without a rival scoring >= twin_high_score, or when ``close_score`` beats the
        best high rival by ``twin_margin``; else ``-inf`` (the condition does not depend on
        the threshold). Records ``close_score`` for later rivals."""
        close = float(close_score)
        self._close[int(node_id)] = close
        cfg = self.config
        high = [s for s in self.rival_scores(node_id).values() if s >= cfg.twin_high_score]
        if not high or close >= max(high) + cfg.twin_margin:
            return math.inf
        return -math.inf
