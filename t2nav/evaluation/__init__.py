"""Evaluation: metrics, resumable parallel runs, calibration, the paper's tables and figures.

Five subpackages, each importing only those listed before it (notebooks 06-08):

- :mod:`~t2nav.evaluation.metrics` - how one episode is scored: ``episode`` (the one success /
  SPL / distance, at 1.0 m and 0.1 m), ``loops`` (ground-truth revisits, loop detections
  scored against them).
- :mod:`~t2nav.evaluation.runs` - running episodes into result files: ``job``
  (:class:`~t2nav.evaluation.runs.job.EvalJob` and :func:`~t2nav.evaluation.runs.job.build_job`),
  ``datasets`` (embedded / HM3D, episode keys, distractors, data hashes), ``worlds`` (world
  and agent factories by registered name), ``runner``
  (:func:`~t2nav.evaluation.runs.runner.evaluate`: local processes or Dask, resumable,
  deterministic), ``episode`` (one episode to one line), ``lines`` (the line schema,
  ``config_hash``), ``files`` (crash-safe result files), ``folders`` (a run folder by
  perception and configuration), ``resolved`` (the ``<name>.config.yaml`` beside each result
  file), ``logs`` (episode records for the figures), ``gitinfo`` (the commit a run used),
  ``provenance`` (recorded commits and reruns of shipped lines).
- :mod:`~t2nav.evaluation.calibration` - ``t2nav calibrate``'s runs and sweeps on train:
  ``episodes`` (the stratified subset, the replay data each run line carries), ``sweeps``
  (the verify threshold and TSLC settings replayed from them).
- :mod:`~t2nav.evaluation.reporting` - tables and figures from result files:
  ``paper_tables`` (Table I and II, ``params.json``, their byte-for-byte regeneration),
  ``table_format`` (one table as Markdown, LaTeX and JSON), ``stats`` (bootstrap intervals,
  paired differences, the house-clustered bootstrap), ``power`` (the smallest detectable Δ),
  ``stops_loops``, ``module_effects``, ``cited`` (the paper's numbers, never run),
  ``figures`` (Figures 6 and 7, the summary plot), ``animation`` (an episode GIF).
- :mod:`~t2nav.evaluation.cli` - the commands ``run``, ``evaluate``, ``reproduce``,
  ``tables``, ``provenance`` and ``calibrate``.

Submodules are imported on use, so ``import t2nav.evaluation`` stays light.
"""

from __future__ import annotations
