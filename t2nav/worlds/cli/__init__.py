"""The worlds' command-line tools, one module per ``t2nav`` command.

- :mod:`~t2nav.worlds.cli.episodes`: ``t2nav episodes generate | verify | validate`` (the
  episode splits);
- :mod:`~t2nav.worlds.cli.worlds`: ``t2nav worlds export`` (the embedded houses as HM3D-style
  mesh scenes for MeshWorld).

They live here rather than in ``episodes/`` and ``mesh/``: a command imports the generator,
the episode format and the scenes together, and inside ``episodes/`` it would make
``episodes`` and ``generate`` import each other (``lint-imports`` forbids the cycle).

Introduced in notebook 05.
"""

from __future__ import annotations
