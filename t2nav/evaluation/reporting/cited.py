"""Numbers the paper reports: cited, never run by this kit.

Table I of the paper lists other methods' results on HM3D instance-image navigation as each
method's own publication reported them; the kit cites them with that mark and never presents
them as reproduced. Table II is the paper's ablation on 200 HM3D episodes.

Table II label problem (kept visible in every output): the paper prints its rows as
"w/o TeRM" = 74.99 / 28.28 and "w/o TSLC" = 72.22 / 25.48, but its text says that *adding*
TeRM to the 66.16 / 24.83 baseline gains +8.8 SR / +3.5 SPL and *adding* TSLC gains +6.1 / +0.7.
66.16 + 8.8 = 74.96 and 24.83 + 3.5 = 28.33 match the first row; 66.16 + 6.1 = 72.26 and
24.83 + 0.7 = 25.53 match the second. So the printed rows are "baseline + TeRM" (the kit's
``term`` configuration) and "baseline + TSLC" (``tslc``); the kit maps them so.
The paper's Table I (T²-Nav 72.6 / 27.8, UniGoal 60.2 / 23.7) and Table II (75.62 / 28.38,
66.16 / 24.83) also disagree with each other; the paper does not say why (Table II uses 200
episodes; Table I's episode count is not given).

Introduced in notebook 06.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CitedRow:
    """One row of the paper's Table I (SR / SPL in percent, success at 1.0 m per the paper).

    Introduced in notebook 06.
    """

    method: str
    training_free: bool
    inputs: str
    sr: float
    spl: float


#: The paper's Table I, HM3D instance-image navigation, as printed (percent).
TABLE1_CITED: tuple[CitedRow, ...] = (
    CitedRow("Krantz et al.", False, "RGBD++", 8.3, 3.5),
    CitedRow("ZSON", False, "RGB+", 14.6, 7.3),
    CitedRow("OVRL-v2", False, "RGB++", 24.8, 11.8),
    CitedRow("IEVE", False, "RGBD++", 70.2, 25.2),
    CitedRow("PSL", False, "RGB-", 23.0, 11.4),
    CitedRow("GOAT", False, "RGBD", 37.4, 16.1),
    CitedRow("Mod-IIN", True, "RGBD++", 56.1, 23.3),
    CitedRow("UniGoal", True, "RGBD+", 60.2, 23.7),
    CitedRow("T²-Nav", True, "RGBD++", 72.6, 27.8),
)


@dataclass(frozen=True)
class AblationRow:
    """One row of the paper's Table II mapped to the kit's configuration name.

    Introduced in notebook 06.
    """

    config: str  # baseline | term | tslc | full
    label: str  # what the row means (after resolving the label problem)
    printed_label: str  # what the paper prints
    sr: float
    spl: float
    label_short: str | None = None  # short form of a misleading printed label


#: The paper's Table II (200 HM3D episodes), as printed from top to bottom, each row mapped to
#: the kit configuration its numbers belong to (see the module docstring).
TABLE2_PAPER: tuple[AblationRow, ...] = (
    AblationRow("baseline", "Baseline (UniGoal)", "Baseline", 66.16, 24.83),
    AblationRow(
        "term",
        "Baseline + TeRM",
        "w/o Temporal Reasoning Memory Module",
        74.99,
        28.28,
        "w/o TeRM",
    ),
    AblationRow(
        "tslc",
        "Baseline + TSLC",
        "w/o Topological Signatures for Loop Closure",
        72.22,
        25.48,
        "w/o TSLC",
    ),
    AblationRow("full", "T²-Nav (TeRM + TSLC)", "Proposed T²-Nav", 75.62, 28.38),
)

#: Gains over the baseline the paper's text states (SR, SPL), used to resolve the labels.
TEXT_GAINS = {"term": (8.8, 3.5), "tslc": (6.1, 0.7)}

#: Note printed under every Table II the kit writes.
TABLE2_LABEL_NOTE = (
    "The paper prints the two middle rows of Table II as 'w/o Temporal Reasoning Memory Module'"
    " (74.99 / 28.28) and 'w/o Topological Signatures for Loop Closure' (72.22 / 25.48), but its"
    " text says adding TeRM to the 66.16 / 24.83 baseline gives +8.8 / +3.5 and adding TSLC gives"
    " +6.1 / +0.7; the printed rows are therefore baseline + TeRM and baseline + TSLC, and are"
    " shown here under those names. Table II (full 75.62 / 28.38, baseline 66.16 / 24.83, 200"
    " episodes) also disagrees with the paper's Table I (72.6 / 27.8 and 60.2 / 23.7)."
)

#: Note printed under every Table I the kit writes.
TABLE1_CITED_NOTE = (
    "Rows marked 'reported by the paper' are copied from the paper's Table I (HM3D, Habitat);"
    " the kit did not run them. The paper states success within 1.0 m for its own numbers;"
    " the cited methods' numbers come from their own publications and protocols."
)
