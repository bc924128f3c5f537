"""t2nav: a notebook course and reproducibility kit for T²-Nav.

Subpackages mirror the course:

- :mod:`t2nav.memory` — TeRM, the temporal scene-graph memory (notebook 01).
- :mod:`t2nav.topology` — TSLC, Rips persistence, W2 and landscapes (notebooks 02-03).
- :mod:`t2nav.worlds` — the environment interface, embedded MiniWorld houses and the
  habitat-sim adapter.
- :mod:`t2nav.agent` — the instance-image-navigation agent (notebook 05).
- :mod:`t2nav.evaluation` — metrics, resumable runs and the paper's tables (notebooks 06-08).

Heavy dependencies (torch, MiniWorld, habitat-sim) are imported lazily by the modules
that need them, so ``import t2nav`` works with the core dependencies alone.
"""

from __future__ import annotations

from t2nav._setup import NotebookContext, notebook_setup
from t2nav.core.paths import DATA_DIR, REPO_ROOT

__version__ = "0.1.0"

__all__ = ["DATA_DIR", "REPO_ROOT", "NotebookContext", "__version__", "notebook_setup"]
