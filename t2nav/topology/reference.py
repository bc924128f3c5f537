"""The paper-style TSLC pipeline, kept as the baseline of tests, notebook 03 and the benchmark.

It is Algorithm 1 built from the off-the-shelf tools the paper names: a full gudhi
``RipsComplex`` simplex tree of dimension 2 for PD1, POT (through
``gudhi.wasserstein.wasserstein_distance``) for W2, and ``gudhi.representations.Landscape``
for the landscape, with the kit's conventions so that its decisions can be compared with
:class:`t2nav.topology.LoopDetector`: the landscape is divided by sqrt(2), sampled on the fixed
grid [0, eps_max] at ``resolution`` points and integrated with the trapezoid rule (so its
distance differs from the exact one by O(h^2)); no bound pruning. ``gudhi.representations``
needs scikit-learn.
"""

from __future__ import annotations

import numpy as np

from t2nav.topology.config import TSLCConfig
from t2nav.topology.detector import LoopDetector, Signature
from t2nav.topology.persistence import pd1_simplex_tree


def gudhi_landscape(dgm, k: int, t_min: float, t_max: float, resolution: int) -> np.ndarray:
    """(k, resolution) gudhi landscape divided by sqrt(2) on the fixed grid, metres.

    ``gudhi.representations`` needs scikit-learn (optional), hence the import here.

    Introduced in notebook 03.
    """
    from gudhi.representations import Landscape

    tool = Landscape(num_landscapes=k, resolution=resolution, sample_range=[t_min, t_max])
    dgm = np.asarray(dgm, dtype=float).reshape(-1, 2)
    return tool.fit_transform([dgm])[0].reshape(k, resolution) / np.sqrt(2.0)


def pot_w2(dgm_a, dgm_b) -> float:
    """W2 with the Euclidean ground metric through gudhi's POT backend.

    POT is imported here, not at the top: it loads torch when torch is installed (seconds).

    Introduced in notebook 03.
    """
    from gudhi.wasserstein import wasserstein_distance

    a = np.asarray(dgm_a, dtype=float).reshape(-1, 2)
    b = np.asarray(dgm_b, dtype=float).reshape(-1, 2)
    return float(wasserstein_distance(a, b, order=2, internal_p=2))


class PaperStyleLoopDetector(LoopDetector):
    """Algorithm 1 with gudhi simplex tree + POT + gudhi landscape; same API as LoopDetector.

    Introduced in notebook 03.

    Parameters
    ----------
    config : TSLCConfig, optional
    resolution : int
        Landscape grid size used for the trapezoid-rule distance.
    **overrides
        Fields of ``config`` to replace.
    """

    def __init__(
        self, config: TSLCConfig | None = None, resolution: int = 1001, **overrides
    ) -> None:
        self.resolution = int(resolution)
        overrides["prune_with_bounds"] = False
        super().__init__(config, **overrides)
        grid = np.linspace(self.config.landscape_t_min_m, self.config.eps_max_m, self.resolution)
        h = np.diff(grid)
        self._weights = np.concatenate([[h[0] / 2], (h[:-1] + h[1:]) / 2, [h[-1] / 2]])

    def diagram(self, points: np.ndarray) -> np.ndarray:
        return pd1_simplex_tree(points, max_edge=self.config.eps_max_m, tau_p=self.config.tau_p)

    def make_signature(self, diagram, position, step: int = -1, span=(-1, -1)) -> Signature:
        cfg = self.config
        dgm = np.asarray(diagram, dtype=float).reshape(-1, 2)
        vec = gudhi_landscape(
            dgm, cfg.landscape_layers, cfg.landscape_t_min_m, cfg.eps_max_m, self.resolution
        )
        pos = np.asarray(position, dtype=float).reshape(2)
        first, last = (int(v) for v in span)
        return Signature(dgm, vec, pos, int(step), 0.0, 0.0, first, last)

    def landscape_terms(self, cur: Signature, others):
        l2 = [np.sqrt(np.sum(self._weights * (cur.landscape - o.landscape) ** 2)) for o in others]
        return np.asarray(l2, dtype=float), np.zeros(len(l2))

    def w2_pair(self, a: Signature, b: Signature) -> float:
        return pot_w2(a.diagram, b.diagram)

    def small_w2(self, cur: Signature, cand: np.ndarray) -> np.ndarray:
        return np.full(len(cand), np.nan)  # POT for every pair

    def stored_landscape(self, index: int) -> np.ndarray:
        return self.signatures[index].landscape
