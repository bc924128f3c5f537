"""The house-grouped cross-validation of the re-identification blend (t2nav.evaluation.reid.cv)."""

from __future__ import annotations

import json
import random

import numpy as np
import pytest

from t2nav.evaluation.reid.cv import (
    adopt,
    coarse_grid,
    cross_validate,
    folds_agree,
    held_out_score,
    house_folds,
)


def _row(kind, house, base, reid, found=True):
    return {
        "kind": kind,
        "scene_id": house,
        "found": found,
        "scores": {"baseline": base, "dense": reid},
    }


def _houses(n, true_reid=10.0, twin_reid=0.0):
    """One goal per house: its true view, its twin's and another instance's.

    The baseline scores true and twin alike (0.5) and the other lower (0.3).
    """
    rows = []
    for i in range(n):
        h = f"h{i}"
        rows += [
            _row("true", h, 0.5, true_reid),
            _row("twin", h, 0.5, twin_reid),
            _row("other", h, 0.3, 0.0),
        ]
    return rows


def test_house_folds_put_every_house_in_one_fold_dealt_in_turn():
    rows = [_row("true", f"house_{i:02d}", 0.5, 1.0) for i in range(13) for _ in range(3)]
    folds = house_folds(rows, 5)
    assert len(folds) == 13  # one entry per house: no house in two folds
    assert [folds[f"house_{i:02d}"] for i in range(13)] == [i % 5 for i in range(13)]
    assert sorted(np.bincount(list(folds.values()))) == [2, 2, 3, 3, 3]
    shuffled = list(rows)
    random.Random(0).shuffle(shuffled)
    assert house_folds(shuffled, 5) == folds  # the order of the pairs does not matter
    with pytest.raises(ValueError, match="folds"):
        house_folds(rows, 1)
    with pytest.raises(ValueError, match="14"):
        house_folds(rows, 14)


def test_cv_folds_hold_disjoint_houses_covering_all():
    cv = cross_validate(_houses(10), "dense", k=5)
    seen = [h for f in cv["folds"] for h in f["houses"]]
    assert sorted(seen) == sorted(f"h{i}" for i in range(10)) and len(seen) == len(set(seen))
    assert [f["houses"] for f in cv["folds"]][:2] == [["h0", "h5"], ["h1", "h6"]]


def test_cv_on_hand_built_pairs():
    # Fit on 8 houses: 16 zero counts, 8 of 10. np.percentile at 5..65 lands at index
    # <= 0.65 * 23 = 14.95 (a zero), at 70..95 at >= 16.1 (a ten): the ramp grid is {0, 10}.
    # Weight 0: true and twin tie (AUC 0.5), other is lower (AUC 1), score 0.75. Weight 0.05,
    # ramp 0-10: true 0.95 * 0.5 + 0.05 = 0.525 > twin 0.475 > other 0.285, score 1.
    rows = _houses(10)
    rows.append(_row("twin", "h3", 0.9, 100.0, found=False))  # never reaches the verifier
    cv = cross_validate(rows, "dense", k=5)
    for f in cv["folds"]:
        assert (f["w_reid"], f["reid_lo"], f["reid_hi"]) == (0.05, 0.0, 10.0)
        assert f["held_out"] == {"score": 1.0, "twin": 1.0, "other": 1.0}
        assert f["baseline"] == {"score": 0.75, "twin": 0.5, "other": 1.0}
        assert f["n_test"] == {"true": 2, "twin": 2, "other": 2} and f["fit_score"] == 1.0
    assert cv["spread"]["w_reid"] == {"min": 0.05, "max": 0.05, "std": 0.0}
    a = cv["adopted"]
    assert a["agree"] and (a["w_reid"], a["reid_lo"], a["reid_hi"]) == (0.05, 0.0, 10.0)
    # shipped 0.35, 6-20: true 0.65 * 0.5 + 0.35 * 4 / 14 = 0.425 > twin 0.325 > other 0.195
    assert cv["shipped"]["scores"] == [1.0] * 5 and cv["shipped"]["mean"] == 1.0
    # at ramp 0-10 every positive weight separates; weight 0 scores 0.75
    assert cv["curves"]["scores"][0][:3] == [0.75, 1.0, 1.0]


def test_cv_adopts_no_weight_when_the_score_misleads():
    cv = cross_validate(_houses(10, true_reid=0.0, twin_reid=10.0), "dense", k=5)
    assert all(f["w_reid"] == 0.0 and f["held_out"]["score"] == 0.75 for f in cv["folds"])
    assert cv["adopted"]["agree"] and cv["adopted"]["w_reid"] == 0.0


def test_held_out_score_by_hand():
    rows = [
        _row("true", "a", 0.6, 12.0),
        _row("true", "a", 0.4, 30.0),
        _row("twin", "a", 0.5, 20.0),
        _row("other", "a", 0.5, 6.0),
    ]
    # w 0.5, ramp 10-30: true 0.3 + 0.05 = 0.35 and 0.2 + 0.5 = 0.7, twin 0.25 + 0.25 = 0.5,
    # other 0.25: AUC twin 1/2, AUC other 1, score 0.75
    assert held_out_score(rows, "dense", 0.5, 10.0, 30.0) == {
        "score": 0.75,
        "twin": 0.5,
        "other": 1.0,
    }


def test_folds_agree_thresholds():
    fit = lambda w, lo, hi: {"w_reid": w, "reid_lo": lo, "reid_hi": hi}  # noqa: E731
    assert folds_agree([fit(0.30, 6, 20), fit(0.40, 6, 20)])["agree"]  # span 0.10
    assert not folds_agree([fit(0.30, 6, 20), fit(0.45, 6, 20)])["agree"]  # span 0.15
    # slopes 0.3 / 14 and 0.3 / 21: a factor 1.5 agrees; 0.3 / 22.4, a factor 1.6, does not
    assert folds_agree([fit(0.30, 6, 20), fit(0.30, 6, 27)])["agree"]
    assert not folds_agree([fit(0.30, 6, 20), fit(0.30, 6, 28.4)])["agree"]
    assert not folds_agree([fit(0.0, 0, 1), fit(0.05, 6, 20)])["agree"]


def test_adopt_rule_two_takes_the_flattest_within_one_standard_error():
    fits = [
        {"w_reid": 0.6, "reid_lo": 6.0, "reid_hi": 34.0},
        {"w_reid": 0.25, "reid_lo": 6.0, "reid_hi": 18.65},
    ]
    cand = lambda w, lo, hi, s: {"w_reid": w, "reid_lo": lo, "reid_hi": hi, "scores": s}  # noqa: E731
    grid = [
        cand(0.5, 6.0, 20.0, [0.80, 0.90, 0.70]),  # best: mean 0.8, sd 0.1, SE 0.0577
        cand(0.2, 6.0, 20.0, [0.76, 0.85, 0.66]),  # mean 0.7567, within
        cand(0.2, 0.0, 40.0, [0.75, 0.84, 0.65]),  # mean 0.7467, within, same weight, flatter
        cand(0.1, 6.0, 20.0, [0.70, 0.80, 0.60]),  # mean 0.70 < floor 0.7423
    ]
    a = adopt(fits, grid)
    assert not a["agree"] and a["w_span"] == 0.35
    assert (a["w_reid"], a["reid_lo"], a["reid_hi"]) == (0.2, 0.0, 40.0)
    assert a["best"] == {"w_reid": 0.5, "reid_lo": 6.0, "reid_hi": 20.0}
    assert a["best_se"] == pytest.approx(round(0.1 / np.sqrt(3), 4))
    assert a["floor"] == pytest.approx(round(0.8 - 0.1 / np.sqrt(3), 4)) and a["n_within"] == 3


def test_coarse_grid_holds_the_shipped_blend_and_weight_zero_once():
    grid = coarse_grid()
    assert (0.35, 6.0, 20.0) in grid
    assert [c for c in grid if c[0] == 0.0] == [(0.0, 0.0, 1.0)]
    assert len(grid) == 1 + 20 * 39 and len(set(grid)) == len(grid)


def test_cli_cv_writes_json_and_markdown_and_refuses_other_splits(tmp_path, capsys):
    from t2nav.evaluation.cli.reid import main

    pairs = tmp_path / "pairs.json"
    doc = {"report": {"meta": {"split": "train", "commit": "abc"}}, "pairs": _houses(10)}
    pairs.write_text(json.dumps(doc))
    out = tmp_path / "cv" / "blend_cv.json"
    assert main(["cv", "--pairs", str(pairs), "--folds", "5", "--out", str(out)]) == 0
    written = json.loads(out.read_text())
    assert written["meta"]["pairs_commit"] == "abc" and "commit" in written["meta"]
    assert written["cv"]["adopted"]["w_reid"] == 0.05
    md = out.with_suffix(".md").read_text()
    assert "Adopted: w_reid 0.05, ramp 0-10 inliers" in md and md.count("\n| 4 |") == 1
    doc["report"]["meta"]["split"] = "val"
    pairs.write_text(json.dumps(doc))
    assert main(["cv", "--pairs", str(pairs), "--out", str(tmp_path / "x.json")]) == 2
    assert "not train" in capsys.readouterr().err


def test_plot_cv_draws_one_line_per_fold():
    import matplotlib

    matplotlib.use("Agg")
    from t2nav.evaluation.reid.cv_report import plot_cv

    ax = plot_cv(cross_validate(_houses(10), "dense", k=5))
    assert len(ax.lines) == 5 + 2  # five folds, the adopted and the shipped weight


def test_matching_default_is_the_blend_the_shipped_cv_adopted():
    import inspect

    import t2nav
    import t2nav.graphs.config as matching_config
    from t2nav.graphs.config import MatchingConfig

    shipped = json.loads((t2nav.DATA_DIR / "reid" / "blend_cv.json").read_text())
    meta, a = shipped["meta"], shipped["cv"]["adopted"]
    assert meta["split"] == "train" and meta["tree_clean"] and meta["pairs_commit"]
    mc = MatchingConfig()
    assert (mc.reid, mc.w_reid, mc.reid_lo, mc.reid_hi) == (
        shipped["cv"]["candidate"],
        a["w_reid"],
        a["reid_lo"],
        a["reid_hi"],
    )
    assert meta["commit"][:7] in inspect.getsource(matching_config)  # the field comment's source
    pairs = json.loads((t2nav.DATA_DIR / "reid" / "train_pairs.json").read_text())["pairs"]
    again = cross_validate(pairs, shipped["cv"]["candidate"], shipped["cv"]["k"])
    assert json.loads(json.dumps(again)) == shipped["cv"]  # the file is what the code computes
