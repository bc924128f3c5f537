"""The path-changing settings ``t2nav calibrate`` sweeps with runs of their own.

``navigator.approach_score`` changes which candidates are approached, and
``navigator.final_guess_frac`` when the final guess starts: both change the path itself, so
neither can be replayed from one run the way the verify threshold is (a run at a larger
``final_guess_frac`` follows the smaller one's path only up to the earlier start). Each pair
of values (the product of ``--approach-grid`` and ``--guess-grid``) is a **variant**: its own
runs at ``verify_score = inf``, in its own folder of the runs folder (:func:`variant_dir`,
resumable like every run), its verify thresholds replayed exactly from them. The variant of
the base configuration keeps the folder ``<runs>/<perception>/`` itself.

Introduced in notebook 06.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

__all__ = ["APPROACH_KEY", "GUESS_KEY", "parse_grid", "variant_dir", "variants"]

#: The swept fields, as ``--set`` keys.
APPROACH_KEY = "navigator.approach_score"
GUESS_KEY = "navigator.final_guess_frac"

#: Each swept field's short name in a variant folder and in the tables.
SHORT = {APPROACH_KEY: "approach_score", GUESS_KEY: "final_guess_frac"}


def parse_grid(text: str | None, flag: str, lo: float, hi: float) -> tuple[float, ...] | None:
    """``"0.2,0.3,0.4"`` as floats in ``[lo, hi]`` (None for None).

    Raises
    ------
    ValueError
        A value that is not a number or lies outside ``[lo, hi]`` (the message names ``flag``).

    Introduced in notebook 06.
    """
    if text is None:
        return None
    out = []
    for part in text.split(","):
        try:
            v = float(part)
        except ValueError:
            raise ValueError(f"{flag}: {part!r} is not a number (in {text!r})") from None
        if not (math.isfinite(v) and lo <= v <= hi):
            raise ValueError(f"{flag}: {v} is outside [{lo}, {hi}] (in {text!r})")
        out.append(v)
    if len(set(out)) != len(out):
        raise ValueError(f"{flag}: repeated values in {text!r}")
    return tuple(out)


def variants(approach: tuple[float, ...], guess: tuple[float, ...]) -> list[dict[str, float]]:
    """Every ``{APPROACH_KEY: a, GUESS_KEY: f}`` of the two grids' product, in grid order.

    Introduced in notebook 06.
    """
    return [{APPROACH_KEY: a, GUESS_KEY: f} for a, f in itertools.product(approach, guess)]


def variant_dir(root: Path, values: dict[str, float], base: dict[str, float]) -> Path:
    """The folder of a variant's runs: ``root`` for the base values, else a subfolder named
    by the values that differ (``approach_score=0.2,final_guess_frac=0.9``).

    Introduced in notebook 06.
    """
    parts = [f"{SHORT[k]}={values[k]:g}" for k in SHORT if values[k] != base[k]]
    return root / ",".join(parts) if parts else root
