"""TSLC: topological signatures for loop closure (paper section 4.3). Notebooks 02-03.

- :func:`embed`, :func:`embed_enhanced`: poses to points (``embedding``).
- :func:`pd1`: the filtered H1 diagram of the Rips filtration (``persistence``).
- :func:`w2`, :func:`landscape`, :func:`landscape_distance`: comparing diagrams (``matching``).
- :class:`LoopDetector`: Algorithm 1, incremental, with bound pruning and an eps-net
  (``detector``); :class:`PaperStyleLoopDetector` is the gudhi + POT baseline (``reference``).

Each module's docstring lists the choices it makes where the paper is silent or wrong.
"""

from __future__ import annotations

from t2nav.topology.config import TSLCConfig
from t2nav.topology.detector import LoopDetector, LoopResult, Signature
from t2nav.topology.embedding import embed, embed_enhanced, epsnet_indices
from t2nav.topology.matching import (
    diagram_norm,
    landscape,
    landscape_distance,
    landscape_grid,
    pl_landscape,
    w2,
    w2_cost_matrix,
)
from t2nav.topology.persistence import pd1, pd1_simplex_tree
from t2nav.topology.reference import PaperStyleLoopDetector

__all__ = [
    "LoopDetector",
    "LoopResult",
    "PaperStyleLoopDetector",
    "Signature",
    "TSLCConfig",
    "diagram_norm",
    "embed",
    "embed_enhanced",
    "epsnet_indices",
    "landscape",
    "landscape_distance",
    "landscape_grid",
    "pd1",
    "pd1_simplex_tree",
    "pl_landscape",
    "w2",
    "w2_cost_matrix",
]
