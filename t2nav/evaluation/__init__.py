"""Evaluation: metrics, resumable parallel runs, the paper's tables and figures (notebook 05).

- :mod:`t2nav.evaluation.metrics` - success, SPL and distance at 1.0 m and 0.1 m.
- :mod:`t2nav.evaluation.results` - result lines, configuration hash, crash-safe files.
- :mod:`t2nav.evaluation.runner` - :func:`~t2nav.evaluation.runner.evaluate`: episodes over
  local processes or a Dask cluster, resumable and deterministic.
- :mod:`t2nav.evaluation.episode_run` - one episode to one result line; logs; per-episode data.
- :mod:`t2nav.evaluation.factories` - default world and agent factories.
- :mod:`t2nav.evaluation.jobs` - datasets (embedded, HM3D) and ablation jobs.
- :mod:`t2nav.evaluation.stats` - percentile-bootstrap intervals and paired differences.
- :mod:`t2nav.evaluation.cited` - the paper's numbers (cited, never run).
- :mod:`t2nav.evaluation.tables` - Table I, Table II and module effects (Markdown, LaTeX).
- :mod:`t2nav.evaluation.figures` - Figures 6 and 7 and an episode GIF.

Submodules are imported on use, so ``import t2nav.evaluation`` stays light.
"""

from __future__ import annotations
