"""The readings study (issue 27): candidates and rules fixed before any run, chosen on train.

- :mod:`~t2nav.evaluation.study.protocol` - the pre-registered candidate set, the train subset
  and the stage-2 threshold grid, as data;
- :mod:`~t2nav.evaluation.study.subset` - the house-spanning train subset;
- :mod:`~t2nav.evaluation.study.select` - the selection rule and the record it writes.

The command is :mod:`t2nav.evaluation.cli.study`. Introduced in notebook 08.
"""

from __future__ import annotations
