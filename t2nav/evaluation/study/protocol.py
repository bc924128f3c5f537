"""The readings study's protocol, fixed before any of its runs (issue 27 part 5).

Everything the study may choose among is listed here, and nothing else is chosen. The README's
section "The readings study: protocol" states the same in prose; ``t2nav study plan`` prints it.

**Stage 1: each module's reading, on train.** Learned perception, the ``unigoal`` explorer,
today's thresholds (verify from ``VERIFY_SCORES``, approach 0.2, final guess from 0.6 of the
budget), the house-spanning train subset (:data:`PER_HOUSE` episodes in each of the 40 train
houses, :func:`t2nav.evaluation.study.subset.spanning`). Each candidate is one run of its
configuration (``term`` = baseline + TeRM, ``tslc`` = baseline + TSLC) with its overrides.

- TeRM: four readings. Each is run on a small grid of TeRM's own parameters, along one axis
  of how readily views are linked (:data:`TERM_POINTS`: the defaults, a looser and a stricter
  point). alpha and tau stay at 0.5 / 0.6: the agent feeds TeRM goal-label candidates only,
  where alpha, tau and sigma_p act together through the link radius
  ``sigma_p ln((1 - alpha) / (tau - alpha))`` (0.40 / 0.80 / 1.61 m at the three points), so
  the sigma_p axis spans them. ``view_evidence`` also runs one shorter view distance.
  ``multiview_gate`` and ``twin_aware`` share view_evidence's belief arithmetic, so they take
  its chosen TeRM point and view distance (wave 2) and run their own knobs' grid.
- TSLC: detection in ``segments`` mode (the cumulative mode matches its own previous diagram,
  notebook 03), each of the four registered loop responses at its stated defaults.

**The rule** (:func:`t2nav.evaluation.study.select.choose`): within a group, the candidate with
the best train SR@1 m; candidates within one episode of the best SR tie, and the highest SPL
among them wins; a remaining tie goes to the one listed first. The module's reading is chosen by
the same rule among its groups' winners. The reference run (baseline) is not a candidate: a
reading is chosen even when every candidate is below the baseline.

**Stage 2: thresholds, on train** (:data:`STAGE2`). For each configuration of Table II's
headline (baseline, +TeRM, +TSLC and both, with the chosen readings) under each perception, on
``unigoal`` and the same subset: one run at ``verify_score = inf`` whose checks replay every
verify threshold of :data:`VERIFY_GRID` exactly (``t2nav calibrate``'s replay). The approach
score and the final-guess start stay at today's values for every configuration, so every
configuration gets the same tuning budget: one threshold, on one grid. The rule is the same
(best SR, SPL within one episode, then the lower threshold).

**Val, once** (:data:`VAL_RUNS`): every candidate group's chosen reading and response, and
today's readings, on both explorers under learned perception at today's thresholds (the
specification table); Table II's headline configurations at their stage-2 thresholds, on both
explorers and under both perceptions (kit takes unigoal's thresholds: no tuning of its own).

Introduced in notebook 08.
"""

from __future__ import annotations

import math

__all__ = [
    "EXPLORER",
    "PER_HOUSE",
    "PERCEPTION",
    "PROTOCOL_VERSION",
    "STAGE1",
    "STAGE2",
    "TERM_POINTS",
    "VERIFY_GRID",
    "candidates",
]

#: Bumped whenever anything below changes; records name the version they followed.
PROTOCOL_VERSION = 1

#: Stage 1 runs on learned perception and the paper's comparison explorer.
PERCEPTION = "learned"
EXPLORER = "unigoal"
SPLIT = "train"

#: Episodes per train house in the subset (40 houses -> 120 episodes).
PER_HOUSE = 3

#: TeRM's own parameters: the defaults, a looser point (links to 1.61 m, appearance halves at
#: chord 1.0) and a stricter one (0.40 m, chord 0.25).
TERM_POINTS = {
    "default": {"term.lam": 2.0 * math.log(2.0), "term.sigma_p_m": 0.5},
    "loose": {"term.lam": math.log(2.0), "term.sigma_p_m": 1.0},
    "strict": {"term.lam": 4.0 * math.log(2.0), "term.sigma_p_m": 0.25},
}

#: Fields a wave-2 group inherits from its parent group's winner.
INHERITED = ("term.lam", "term.sigma_p_m", "term.view_move_m")


def _term(reading: str, point: str, **extra) -> dict:
    return {"term.reading": reading, **TERM_POINTS[point], **extra}


#: Stage-1 groups: name -> {"module", "config", "wave", "inherits" (group or None),
#: "candidates": [(candidate name, overrides)]}. Every run also gets ``navigator.explorer``.
STAGE1 = {
    "term.frame_mean": {
        "module": "term",
        "config": "term",
        "wave": 1,
        "inherits": None,
        "candidates": [(p, _term("frame_mean", p)) for p in ("default", "loose", "strict")],
    },
    "term.view_evidence": {
        "module": "term",
        "config": "term",
        "wave": 1,
        "inherits": None,
        "candidates": [
            *[(p, _term("view_evidence", p, **{"term.view_move_m": 1.0})) for p in TERM_POINTS],
            ("default.move0.5", _term("view_evidence", "default", **{"term.view_move_m": 0.5})),
        ],
    },
    "term.multiview_gate": {
        "module": "term",
        "config": "term",
        "wave": 2,
        "inherits": "term.view_evidence",
        "candidates": [
            (
                f"k{k}.agree{a}",
                {
                    "term.reading": "multiview_gate",
                    "term.gate_views": k,
                    "term.gate_agree_score": a,
                },
            )
            for k, a in ((2, 0.2), (3, 0.2), (2, 0.35))
        ],
    },
    "term.twin_aware": {
        "module": "term",
        "config": "term",
        "wave": 2,
        "inherits": "term.view_evidence",
        "candidates": [
            (
                f"high{h}.margin{m}",
                {"term.reading": "twin_aware", "term.twin_high_score": h, "term.twin_margin": m},
            )
            for h, m in ((0.4, 0.1), (0.3, 0.1), (0.4, 0.2))
        ],
    },
    **{
        f"tslc.{r}": {
            "module": "tslc",
            "config": "tslc",
            "wave": 1,
            "inherits": None,
            "candidates": [("segments", {"tslc.mode": "segments", "navigator.loop_response": r})],
        }
        for r in ("blacklist", "visited_cost", "redirect", "authors")
    },
}

#: The reference run beside stage 1 (not a candidate).
REFERENCE = ("baseline", {})

#: Verify thresholds replayed in stage 2 (0.30 to 0.80 by 0.025).
VERIFY_GRID = tuple(round(0.30 + 0.025 * i, 3) for i in range(21))

#: Stage 2: configurations (with the chosen readings), perceptions, the replayed grid.
STAGE2 = {
    "configs": ("baseline", "term", "tslc", "full"),
    "perceptions": ("learned", "oracle"),
    "verify_grid": VERIFY_GRID,
    "fixed": {"navigator.approach_score": 0.2, "navigator.final_guess_frac": 0.6},
}


def candidates(group: str, inherited: dict | None = None) -> list[tuple[str, dict]]:
    """The runs of stage-1 ``group``: [(candidate name, overrides)], the explorer included.

    Parameters
    ----------
    group : a key of :data:`STAGE1`
    inherited : for a wave-2 group, the winning overrides of its parent group; the fields of
        :data:`INHERITED` are taken from it

    Raises
    ------
    ValueError
        An unknown group, or a wave-2 group without ``inherited``.

    Introduced in notebook 08.
    """
    if group not in STAGE1:
        raise ValueError(f"study group must be one of {sorted(STAGE1)}, got {group!r}")
    spec = STAGE1[group]
    base = {"navigator.explorer": EXPLORER}
    if spec["inherits"] is not None:
        if inherited is None:
            raise ValueError(
                f"study group {group!r} inherits from {spec['inherits']!r}: pass its winner"
            )
        base.update({k: inherited[k] for k in INHERITED if k in inherited})
    return [(name, {**base, **over}) for name, over in spec["candidates"]]
