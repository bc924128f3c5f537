"""The memory components of the registry (:mod:`t2nav.core.registry`): TeRM readings.

A TeRM reading turns a candidate's views into its belief and may add a condition to STOP
(:class:`t2nav.memory.readings.TeRMReading`); ``TeRMConfig.reading`` selects it. A new one is
a class with a ``(TeRMConfig)`` constructor and one line here.

Introduced in notebook 01.
"""

from __future__ import annotations

from t2nav.core.registry import register

__all__: list[str] = []

# today's: every perceived step folds its score in (kept for the record, the default)
register("term_reading", "frame_mean", "t2nav.memory.readings:FrameMean", owner=__name__)
# a view adds evidence only when new; views weighted by their temporal edge
register("term_reading", "view_evidence", "t2nav.memory.readings:ViewEvidence", owner=__name__)
# view_evidence + STOP needs the fresh close score and k agreeing linked views
register("term_reading", "multiview_gate", "t2nav.memory.gates:MultiviewGate", owner=__name__)
# view_evidence + a high rival track of the goal's label must be beaten by a margin
register("term_reading", "twin_aware", "t2nav.memory.gates:TwinAware", owner=__name__)
