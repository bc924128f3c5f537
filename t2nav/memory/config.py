"""TeRM configuration.

K and gamma are the paper's (section 5.1). alpha, sigma_p, lambda and tau are not given by the
paper; the kit's values and their reasons:

- ``alpha = 0.5`` with ``tau = 0.6``: a pair of different labels scores at most alpha = 0.5
  < tau, so a temporal edge always needs the labels to agree (a chair is never linked to a
  table however close they are), and the spatial term alone decides among same-label nodes.
- ``sigma_p_m = 0.5``: with alpha = 0.5 and tau = 0.6 a same-label pair is linked when
  ``||p_i - p_j|| < sigma_p * ln((1 - alpha) / (tau - alpha)) = 0.5 * ln 5 = 0.80 m``
  (:func:`t2nav.memory.link_radius`). Centroids of depth-projected masks move by 0.2-0.5 m
  between consecutive steps (noise of about 0.1 m per axis, partial views, a 0.25 m forward
  step); 0.8 m keeps those links while two chairs at a table (0.6-1 m apart) still get clearly
  different similarities (0.84 at 0.2 m against 0.62 at 0.7 m), so the one-to-one assignment
  separates them.
- ``lam = 2 ln 2 = 1.386`` per unit of L2 distance between **unit-normalised** features
  (``normalize_features = True``): the appearance weight halves at a chord distance of 0.5
  (cosine 0.875), which is about where CNN/CLIP embeddings of one instance seen from adjacent
  viewpoints (cosine 0.8-0.95) separate from other instances of the class (0.6-0.8).
  Normalising makes lam independent of the encoder's feature scale and dimension; set
  ``normalize_features = False`` to apply the paper's formula to raw features.
- ``assignment = "similarity"``: tracks come from the one-to-one assignment that maximises
  the summed similarity over the temporal edges (the kit's choice; the paper does not say);
  ``"joint"`` maximises ``sim * exp(-lam * Delta)`` so appearance also breaks ties.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Assignment scores :class:`t2nav.memory.TemporalGraphMemory` accepts.
ASSIGNMENTS = ("similarity", "joint")


@dataclass(frozen=True)
class TeRMConfig:
    """Hyper-parameters of the temporal reasoning memory (paper section 4.2).

    K and gamma are the paper's (tag ``paper`` after each field); alpha, sigma_p_m, lam and
    tau are not given by the paper and are the kit's choices (``design``, reasons in
    :mod:`t2nav.memory.config`). Introduced in notebook 01.
    """

    K: int = 100  # paper: snapshots kept in the sliding window
    gamma: float = 0.95  # paper: temporal discount per snapshot of age, in (0, 1)
    alpha: float = 0.5  # design: weight of label agreement in sim(), in [0, 1]
    sigma_p_m: float = 0.5  # design: spatial decay length in sim(), metres
    lam: float = 2.0 * math.log(2.0)  # design: appearance decay, 1 / feature-distance units
    tau: float = 0.6  # design: minimum similarity for a temporal edge, in [0, 1]
    normalize_features: bool = True  # design: L2-normalise node features before Delta_ij
    assignment: str = "similarity"  # design: track assignment score, one of ASSIGNMENTS
