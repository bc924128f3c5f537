"""``t2nav calibrate``'s runs and sweeps: the verify threshold and TSLC settings, on train.

- :mod:`~t2nav.evaluation.calibration.episodes` - the stratified subset, the replay data each
  run's result line carries (runs go through :func:`t2nav.evaluation.runs.runner.evaluate`).
- :mod:`~t2nav.evaluation.calibration.sweeps` - every threshold and TSLC setting replayed
  exactly from those runs, and the choice made.

The command is :mod:`t2nav.evaluation.cli.calibrate`.

Introduced in notebook 06.
"""

from __future__ import annotations
