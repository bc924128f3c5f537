"""The evaluation's commands: ``t2nav run | evaluate | reproduce | tables | provenance |
calibrate``, one module each with ``main(argv) -> int`` (dispatched by :mod:`t2nav.cli`).

Introduced in notebook 06.
"""

from __future__ import annotations
