"""What the navigator decides at one step: :class:`Decision` (action, sub-goal, check, stop).

Introduced in notebook 05.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from t2nav.core.contracts import Action
from t2nav.core.record import Verification

__all__ = ["Decision"]


@dataclass(frozen=True)
class Decision:
    """What the navigator decided at one step.

    Attributes
    ----------
    action : Action
    subgoal : (2,) float or None, episode-frame sub-goal (target or frontier), metres
    verification : Verification or None, the check made before STOP at this step
    final_guess : int or None, the node chosen as final guess at this step
    stop_kind : str or None, ``"verified"`` or ``"final_guess"`` for a STOP, else None

    Introduced in notebook 05.
    """

    action: Action
    subgoal: np.ndarray | None = None
    verification: Verification | None = None
    final_guess: int | None = None
    stop_kind: str | None = None
