"""Evaluation: metrics, resumable parallel runs, the paper's tables and figures (notebook 06).

- :mod:`t2nav.evaluation.metrics.episode` - the one success / SPL / distance (1.0 m and 0.1 m).
- :mod:`t2nav.evaluation.runs.lines` - result lines (schema 2), configuration hash;
  :mod:`~t2nav.evaluation.runs.files` - crash-safe files, old schemas refused.
- :mod:`t2nav.evaluation.runs.job` - :class:`~t2nav.evaluation.runs.job.EvalJob`, one configuration's job.
- :mod:`t2nav.evaluation.runs.runner` - :func:`~t2nav.evaluation.runs.runner.evaluate`: episodes over
  local processes or a Dask cluster, resumable and deterministic.
- :mod:`t2nav.evaluation.runs.episode` - one episode's record to one result line.
- :mod:`t2nav.evaluation.runs.logs` - episode records on disk, for the figures.
- :mod:`t2nav.evaluation.runs.episode_data` - episode keys, distractor counts, data hashes.
- :mod:`t2nav.evaluation.metrics.loops` - ground-truth revisits, scoring TSLC's loop detections.
- :mod:`t2nav.evaluation.runs.gitinfo` - the commit a run used and whether its tree was clean.
- :mod:`t2nav.evaluation.runs.worlds` - default world and agent factories.
- :mod:`t2nav.evaluation.runs.datasets` - datasets (embedded, HM3D) and ablation jobs.
- :mod:`t2nav.evaluation.reporting.stats` - percentile-bootstrap intervals and paired differences.
- :mod:`t2nav.evaluation.reporting.cited` - the paper's numbers (cited, never run).
- :mod:`t2nav.evaluation.reporting.table_format` - a table as Markdown and LaTeX.
- :mod:`t2nav.evaluation.runs.folders` - a run folder's files by perception and configuration.
- :mod:`t2nav.evaluation.reporting.paper_tables` - Table I and Table II (both perceptions side by side);
  :mod:`~t2nav.evaluation.reporting.stops_loops` (stop kinds, loop precision / recall);
  :mod:`~t2nav.evaluation.reporting.module_effects`.
- :mod:`t2nav.evaluation.runs.provenance` - shipped results: commits, reruns, tables.
- :mod:`t2nav.evaluation.reporting.figures` - Figures 6 and 7 and the summary plot;
  :mod:`~t2nav.evaluation.reporting.animation` - an episode GIF.
- ``cli_run``, ``cli_evaluate``, ``cli_tables``, ``cli_reproduce``, ``cli_provenance`` - the
  commands.

Submodules are imported on use, so ``import t2nav.evaluation`` stays light.
"""

from __future__ import annotations
