"""Tables and figures from result files: the paper's Table I and II, statistics, plots.

Start at :func:`t2nav.evaluation.reporting.paper_tables.write_tables`; the package map is in
:mod:`t2nav.evaluation`.

Introduced in notebook 06.
"""

from __future__ import annotations
