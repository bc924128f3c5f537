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


#: Width, in CSS pixels, of a code cell's output area in JupyterLab 4.7 at its default
#: layout in a 1280 px browser window (848 px measured by tests/test_course_browser.py). Wider
#: figures are scaled down to fit.
NOTEBOOK_WIDTH_PX = 850

#: Smallest legible text: 8 pt as displayed (1 pt = 4/3 CSS px).
MIN_FONT_PT = 8.0

#: The course's one figure style (set by :func:`notebook_setup`). At 100 dpi the default
#: 6.4 x 4 in figure is 640 px wide, shown unscaled, and its smallest text (ticks and legend,
#: 10 pt) is 13.9 px high; a figure up to 11 in wide keeps that text at 8 pt or more.
FIGURE_STYLE: dict[str, object] = {
    "figure.dpi": 100,
    "figure.figsize": (6.4, 4.0),
    "figure.titlesize": 13,
    "font.size": 11,
    "axes.titlesize": 12,
    "axes.labelsize": 11,
    "xtick.labelsize": 10,
    "ytick.labelsize": 10,
    "legend.fontsize": 10,
    "legend.title_fontsize": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "image.cmap": "viridis",
    "lines.linewidth": 1.8,
    "lines.markersize": 6,
}


def apply_figure_style(dpi: int = 100) -> None:
    """Set matplotlib's rcParams to :data:`FIGURE_STYLE` at ``dpi`` dots per inch.

    Introduced in notebook 00.
    """
    import matplotlib as mpl

    mpl.rcParams.update({**FIGURE_STYLE, "figure.dpi": dpi})


def smallest_text_pt(fig, width_px: float = NOTEBOOK_WIDTH_PX) -> float:
    """Height of the figure's smallest visible text as a notebook shows it, in points.

    Introduced in notebook 00.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A drawn figure (its text objects are inspected after ``fig.canvas.draw()``).
    width_px : float
        Width of the output area in CSS pixels; a wider figure is shown scaled down.

    Returns
    -------
    float
        ``size_pt * dpi / 72 * scale * 3 / 4`` for the smallest non-empty visible text,
        ``inf`` when the figure has no text. Compare with :data:`MIN_FONT_PT`.
    """
    if width_px <= 0:
        raise ValueError(f"width_px must be positive, got {width_px}")
    fig.canvas.draw()
    from matplotlib.text import Text

    sizes = [
        t.get_fontsize()
        for t in fig.findobj(Text)
        if t.get_visible() and t.get_text().strip() and t.get_alpha() != 0
    ]
    if not sizes:
        return float("inf")
    shown_px = fig.get_figwidth() * fig.dpi
    scale = min(1.0, width_px / shown_px)
    return min(sizes) * fig.dpi / 72.0 * scale * 0.75


def notebook_setup(seed: int = 0, fast: bool | None = None, dpi: int = 100) -> NotebookContext:
    """Seed everything, set the course's figure style and print widths, and report the mode.

    Introduced in notebook 00. Warnings are left alone: one that a notebook prints is a bug
    to fix, not to silence.

    Parameters
    ----------
    seed : int
        Seed for ``random``, ``numpy.random`` and torch (when torch is already imported).
    fast : bool, optional
        Force the fast (CI) or full configuration; by default :func:`fast_mode` decides.
    dpi : int
        Figure resolution in dots per inch; :data:`FIGURE_STYLE`'s sizes assume 100.

    Returns
    -------
    NotebookContext
    """
    random.seed(seed)
    np.random.seed(seed)  # noqa: NPY002 - legacy global RNG that user code may still use
    if "torch" in sys.modules:
        sys.modules["torch"].manual_seed(seed)
    np.set_printoptions(precision=3, suppress=True, linewidth=110, threshold=400)
    apply_figure_style(dpi)
    is_fast = fast_mode() if fast is None else bool(fast)
    return NotebookContext(seed=seed, fast=is_fast, rng=np.random.default_rng(seed))
