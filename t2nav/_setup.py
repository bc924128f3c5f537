"""The one setup call every notebook makes."""

from __future__ import annotations

import os
import random
import sys
from dataclasses import dataclass

import numpy as np


def fast_mode() -> bool:
    """Return True when the tiny CI configuration should run.

    ``T2NAV_FAST=1`` (set by the README test command) or ``CI=true`` switch it on;
    ``T2NAV_FAST=0`` forces the full configuration.
    """
    flag = os.environ.get("T2NAV_FAST")
    if flag is not None:
        return flag.strip().lower() not in ("0", "false", "no", "")
    return os.environ.get("CI", "").strip().lower() in ("1", "true", "yes")


@dataclass(frozen=True)
class NotebookContext:
    """What :func:`notebook_setup` decided.

    Attributes
    ----------
    seed : int
        The seed given to Python, NumPy and (if imported) torch.
    fast : bool
        True under CI: notebooks pick their tiny configuration.
    rng : numpy.random.Generator
        A generator seeded with ``seed`` for the notebook's own sampling.
    """

    seed: int
    fast: bool
    rng: np.random.Generator


def notebook_setup(seed: int = 0, fast: bool | None = None, dpi: int = 90) -> NotebookContext:
    """Seed everything, set the figure style and print widths, and report the mode.

    Parameters
    ----------
    seed : int
        Seed for ``random``, ``numpy.random`` and torch (when torch is already imported).
    fast : bool, optional
        Force the fast (CI) or full configuration; by default :func:`fast_mode` decides.
    dpi : int
        Figure resolution in dots per inch.

    Returns
    -------
    NotebookContext
    """
    random.seed(seed)
    np.random.seed(seed)  # noqa: NPY002 - legacy global RNG that user code may still use
    if "torch" in sys.modules:
        sys.modules["torch"].manual_seed(seed)
    np.set_printoptions(precision=3, suppress=True, linewidth=110, threshold=400)
    try:
        import matplotlib as mpl

        mpl.rcParams.update(
            {
                "figure.dpi": dpi,
                "figure.figsize": (6.4, 4.0),
                "axes.grid": True,
                "grid.alpha": 0.3,
                "axes.spines.top": False,
                "axes.spines.right": False,
                "image.cmap": "viridis",
                "font.size": 10,
            }
        )
    except ImportError:  # pragma: no cover - matplotlib is a core dependency
        pass
    is_fast = fast_mode() if fast is None else bool(fast)
    return NotebookContext(seed=seed, fast=is_fast, rng=np.random.default_rng(seed))
