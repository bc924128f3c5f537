"""Running episodes into result files: jobs, the runner, result lines and their files.

Start at :func:`t2nav.evaluation.runs.job.build_job` (command-line choices to an
:class:`~t2nav.evaluation.runs.job.EvalJob`) and
:func:`t2nav.evaluation.runs.runner.evaluate` (episodes to a resumable result file with its
resolved ``<name>.config.yaml``). The package map is in :mod:`t2nav.evaluation`.

Introduced in notebook 06.
"""

from __future__ import annotations
