"""Numbers the paper reports: cited, never run by this kit.

Table I of the paper lists other methods' results on HM3D instance-image navigation as each
method's own publication reported them; the kit cites them with that mark and never presents
them as reproduced. :data:`TABLE1_LATER` adds newer HM3D results as MG-Nav's Table 1 collects
them (arXiv 2511.22609). Table II is the paper's ablation on 200 HM3D episodes.

Two columns say what a cited number measured. **Success distance**: habitat-lab's
InstanceImageNav benchmark (Krantz et al.) and Mod-IIN score success within 0.1 m of a view
point, IEVE sets none and so gets habitat-lab's default success measure, 0.2 m, and UniGoal,
T²-Nav and the rows MG-Nav collects (its protocol: HM3D IIN v3 val, 1000 episodes, 500 steps)
use 1.0 m; "–" where the kit has not checked the method's protocol. SR is comparable only at
the same distance. **Pre-explored**: BSC-Nav, GaussNav and MG-Nav build their scene memory
before the episode starts, so their SPL (and SR) are not comparable with online agents such as
UniGoal and T²-Nav, which see each house for the first time in the episode.

Errata of the paper's Table II kept visible in the README: its values are not proportions of
its 200 episodes (75.62% of 200 is 151.24 episodes, 66.16% is 132.32), so they cannot be the
SR of one run of 200 episodes (:func:`episodes_implied`).

Table II label problem (kept visible in every output): the paper prints its rows as
"w/o TeRM" = 74.99 / 28.28 and "w/o TSLC" = 72.22 / 25.48, but its text says that *adding*
TeRM to the 66.16 / 24.83 baseline gains +8.8 SR / +3.5 SPL and *adding* TSLC gains +6.1 / +0.7.
66.16 + 8.8 = 74.96 and 24.83 + 3.5 = 28.33 match the first row; 66.16 + 6.1 = 72.26 and
24.83 + 0.7 = 25.53 match the second. So the printed rows are "baseline + TeRM" (the kit's
``term`` configuration) and "baseline + TSLC" (``tslc``); the kit maps them so.
Read as printed instead, each label gives a module's gain as T²-Nav minus the row without it:
75.62 − 74.99 = +0.6 SR for TeRM and 75.62 − 72.22 = +3.4 for TSLC. The explorers' Table II
(:mod:`t2nav.evaluation.reporting.study_tables`) shows both readings, the labels' computed
from the cited rows (:func:`label_gains`, :func:`cited_readings`, :func:`readings_note`).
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
    training_free: bool | None  # None: not checked
    inputs: str
    sr: float
    spl: float
    success_distance_m: float | None = None  # None: the method's protocol is not checked
    pre_explored: bool | None = False  # scene memory built before the episode; None: unknown
    source: str = "reported by the paper (HM3D)"


#: The paper's Table I, HM3D instance-image navigation, as printed (percent).
#: Success distances (paper and reference code): habitat-lab's benchmark and Mod-IIN 0.1 m,
#: IEVE habitat-lab's default 0.2 m, UniGoal / T²-Nav and MG-Nav's protocol 1.0 m.
TABLE1_CITED: tuple[CitedRow, ...] = (
    CitedRow("Krantz et al.", False, "RGBD++", 8.3, 3.5, 0.1),
    CitedRow("ZSON", False, "RGB+", 14.6, 7.3, None),
    CitedRow("OVRL-v2", False, "RGB++", 24.8, 11.8, None),
    CitedRow("IEVE", False, "RGBD++", 70.2, 25.2, 0.2),
    CitedRow("PSL", False, "RGB-", 23.0, 11.4, None),
    CitedRow("GOAT", False, "RGBD", 37.4, 16.1, None, None),
    CitedRow("Mod-IIN", True, "RGBD++", 56.1, 23.3, 0.1),
    CitedRow("UniGoal", True, "RGBD+", 60.2, 23.7, 1.0),
    CitedRow("T²-Nav", True, "RGBD++", 72.6, 27.8, 1.0),
)

#: Newer HM3D IIN results as MG-Nav's Table 1 collects them (arXiv 2511.22609; HM3D IIN v3 val,
#: 1000 episodes, success within 1.0 m, 500 steps). All three build their scene memory before
#: the episode. IEVE (70.2 / 25.2) is in that table too and already in :data:`TABLE1_CITED`.
TABLE1_LATER: tuple[CitedRow, ...] = tuple(
    CitedRow(m, None, "–", sr, spl, 1.0, True, "reported by MG-Nav, Table 1 (HM3D v3)")
    for m, sr, spl in (
        ("BSC-Nav", 71.4, 57.2),
        ("GaussNav", 72.5, 57.8),
        ("MG-Nav", 78.5, 59.3),
    )
)


def episodes_implied(percent: float, n_episodes: int = 200) -> float:
    """How many of ``n_episodes`` a rate of ``percent`` is (75.62% of 200 = 151.24).

    A rate measured on one run of ``n_episodes`` must give a whole number.

    Introduced in notebook 06.
    """
    return percent * n_episodes / 100.0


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

#: The row of :data:`TABLE2_PAPER` each module's "w/o" label is printed on.
PRINTED_WITHOUT = {"term": "w/o TeRM", "tslc": "w/o TSLC"}


def label_gains() -> dict[str, tuple[float, float]]:
    """Each module's gain (SR, SPL) if the printed labels are read as written: T²-Nav minus
    the row printed "w/o <module>" (75.62 − 74.99 for TeRM, 75.62 − 72.22 for TSLC).

    Returns
    -------
    {"term": (ΔSR, ΔSPL), "tslc": (ΔSR, ΔSPL)} in percent points, from :data:`TABLE2_PAPER`

    Introduced in notebook 06.
    """
    full = next(r for r in TABLE2_PAPER if r.config == "full")
    out = {}
    for module, short in PRINTED_WITHOUT.items():
        without = next(r for r in TABLE2_PAPER if r.label_short == short)
        out[module] = (full.sr - without.sr, full.spl - without.spl)
    return out


def cited_readings() -> dict[str, dict[str, tuple[float, float]]]:
    """Both readings of the paper's Table II as module gains (SR, SPL, percent points):
    ``"text"`` (:data:`TEXT_GAINS`, over the baseline) and ``"labels"`` (:func:`label_gains`,
    T²-Nav minus each "w/o" row). Cited, never run by the kit.

    Introduced in notebook 06.
    """
    return {"text": dict(TEXT_GAINS), "labels": label_gains()}


def readings_note() -> str:
    """The note under the explorers' Table II: both readings of the cited gains, the labels'
    computed from the cited rows.

    Introduced in notebook 06.
    """
    by = {r.config: r for r in TABLE2_PAPER}
    g = label_gains()
    full = by["full"]
    parts = []
    for module, name in (("term", "TeRM"), ("tslc", "TSLC")):
        without = next(r for r in TABLE2_PAPER if r.label_short == PRINTED_WITHOUT[module])
        t_sr, t_spl = TEXT_GAINS[module]
        parts.append(
            f"{name}: text {t_sr:+.1f} / {t_spl:+.1f} over the baseline, labels"
            f" {full.sr:.2f} − {without.sr:.2f} = {g[module][0]:+.1f} SR and"
            f" {full.spl:.2f} − {without.spl:.2f} = {g[module][1]:+.1f} SPL"
        )
    return (
        "Cited columns are the paper's Table II (200 HM3D episodes, UniGoal's explorer),"
        " never run here: its baseline and T²-Nav as printed, and on the + rows each module's"
        " gain in percent points, read two ways. Text: the gains its text states for adding"
        " each module to the baseline. Labels: its rows read as printed ('w/o TeRM', 'w/o"
        " TSLC'), each module's gain being T²-Nav minus the row without it. "
        + "; ".join(parts)
        + "."
    )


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
    "Rows marked 'reported by the paper' are copied from the paper's Table I (HM3D, Habitat),"
    " rows marked 'reported by MG-Nav' from MG-Nav's Table 1 (arXiv 2511.22609, HM3D IIN v3"
    " val, 1000 episodes, 500 steps); the kit did not run them. 'Success at' is the success"
    " distance of each method's protocol (– where the kit has not checked it): compare SR only"
    " at the same distance. 'Pre-explored' methods (BSC-Nav, GaussNav, MG-Nav) build their"
    " scene memory before the episode, so their SR and SPL are not comparable with online"
    " agents such as UniGoal and T²-Nav."
)
