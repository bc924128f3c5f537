"""How one episode is scored, from the world's positions (never from the agent's log).

- :mod:`~t2nav.evaluation.metrics.episode` - the one success / SPL / distance to goal, at
  1.0 m and 0.1 m, and their means (:func:`~t2nav.evaluation.metrics.episode.record_metrics`).
- :mod:`~t2nav.evaluation.metrics.loops` - ground-truth revisits of an episode and how many
  loop detections match them.

Introduced in notebook 06.
"""

from __future__ import annotations
