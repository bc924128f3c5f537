"""The re-identification measurement: ROC / AUC, the combined score, the report, and the pair
set (deterministic, framed as the verifier frames, on the shipped ci split)."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from t2nav.evaluation.reid.combine import fit_logistic
from t2nav.evaluation.reid.config import ReidPairsConfig
from t2nav.evaluation.reid.roc import auc, paired_wins, roc_curve


def test_auc_by_hand():
    assert auc([3, 4], [1, 2]) == 1.0
    assert auc([1, 2], [3, 4]) == 0.0
    # pairs (p, n): (1,1) tie, (1,2) lose, (3,1) win, (3,2) win -> (2 + 0.5) / 4
    assert auc([1, 3], [1, 2]) == pytest.approx(0.625)
    with pytest.raises(ValueError, match="positives and negatives"):
        auc([], [1.0])


def test_roc_curve_ends_and_area():
    fpr, tpr = roc_curve([0.9, 0.8, 0.3], [0.7, 0.2])
    assert (fpr[0], tpr[0], fpr[-1], tpr[-1]) == (0.0, 0.0, 1.0, 1.0)
    assert np.all(np.diff(fpr) >= 0) and np.all(np.diff(tpr) >= 0)
    area = float(np.sum(np.diff(fpr) * (tpr[1:] + tpr[:-1]) / 2))
    assert area == pytest.approx(auc([0.9, 0.8, 0.3], [0.7, 0.2]))


def test_paired_wins_by_hand():
    assert paired_wins({"a": 1.0, "b": 0.0, "c": 2.0}, {"a": 0.5, "b": 1.0, "c": 2.0}) == 0.5
    assert np.isnan(paired_wins({"a": 1.0}, {"b": 0.0}))


def test_logistic_recovers_a_separating_direction():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(400, 2))
    y = (X[:, 0] + 0.2 * rng.normal(size=400) > 0).astype(float)
    m = fit_logistic(X, y, ("signal", "noise"))
    assert m.weights[0] > 5 * abs(m.weights[1])
    s = m.decision(X)
    assert auc(s[y == 1], s[y == 0]) > 0.95
    with pytest.raises(ValueError, match="both 0 and 1"):
        fit_logistic(X, np.ones(400), ("a", "b"))


def _row(kind, half, goal, baseline, place):
    scores = dict.fromkeys(
        ("baseline_feat", "baseline_ctx", "dense", "sift", "orb", "sift_hires", "orb_hires"), 0.0
    )
    scores.update(baseline=baseline, place=place)
    return {
        "kind": kind,
        "half": half,
        "goal_key": goal,
        "goal_image": 0,
        "scores": scores,
        "ms": {"place": 1.0},
        "goal_ms": {"lite0_maps": 2.0},
        "found": True,
    }


def test_summary_ranks_a_separating_candidate_first():
    from t2nav.evaluation.reid.report import markdown, summarise

    rows = []
    for i in range(12):
        g = f"g{i}"
        rows += [
            _row("true", i % 2, g, 0.5, 0.9 + 0.001 * i),
            _row("twin", i % 2, g, 0.5, 0.5),
            _row("other", i % 2, g, 0.4, 0.6),
        ]
    rep = summarise(rows, {"split": "test"})
    assert rep["counts"] == {"true": 12, "twin": 12, "other": 12}
    assert (
        rep["roc"]["twin"]["place"]["auc"] == 1.0 and rep["roc"]["twin"]["baseline"]["auc"] == 0.5
    )
    assert rep["roc"]["twin"]["place"]["paired"] == 1.0
    for half in rep["combined"]["combined"]["halves"].values():
        assert half["twin"]["auc"] == 1.0
    table = markdown(rep)
    assert "| place | 1.000 | 1.000 | 1.000 | 1.000 |" in table


def test_config_rejects_bad_values():
    with pytest.raises(ValueError, match="max_pairs_per_kind"):
        ReidPairsConfig(max_pairs_per_kind=0)


needs_world = pytest.mark.skipif(
    importlib.util.find_spec("miniworld") is None, reason="needs MiniWorld"
)


@pytest.fixture(scope="module")
def ci_world():
    from t2nav.worlds.episodes import load_split
    from t2nav.worlds.minihouse import MiniHouseWorld

    world = MiniHouseWorld()
    yield load_split(None, "ci"), world
    world.close()


@needs_world
def test_pairs_are_deterministic_framed_and_of_every_kind(ci_world):
    from t2nav.evaluation.reid.pairs import build_pairs, pair_specs, render_pair

    ds, world = ci_world
    cfg = ReidPairsConfig(max_pairs_per_kind=3)
    a, b = build_pairs(ds, world, cfg), build_pairs(ds, world, cfg)
    assert a == b and {p.kind for p in a} == {"true", "twin", "other"}
    specs = pair_specs(ds, world.load_scene, cfg)
    for p in a:
        assert p.kind != "true" or p.object_id == p.goal_object_id
        assert p.kind == "true" or p.object_id != p.goal_object_id
        spec = world.load_scene(p.scene_id)
        obj, goal = spec.object(p.object_id), spec.object(p.goal_object_id)
        assert obj["category"] == goal["category"]
        twin = (obj.get("mesh"), obj["color"]) == (goal.get("mesh"), goal["color"])
        assert twin == (p.kind in ("true", "twin"))
        assert (p.kind, p.goal_key, p.goal_image, p.object_id, p.scene_id) in specs
        assert 0 <= p.turns <= cfg.verify_max_turns
    first, again = render_pair(world, ds, a[0], cfg), render_pair(world, ds, b[0], cfg)
    assert np.array_equal(first.rgb, again.rgb) and np.array_equal(first.goal_rgb, again.goal_rgb)
    assert first.mask.any() and first.hires_rgb.shape == (480, 640, 3)
    rows, cols = np.nonzero(first.mask)
    # framed: not cut on one side only, unless the framing turns ran out
    cut_l, cut_r = cols.min() == 0, cols.max() == first.mask.shape[1] - 1
    assert cut_l == cut_r or a[0].turns == cfg.verify_max_turns


@needs_world
def test_baseline_scores_the_true_instance_with_the_oracle(ci_world):
    from t2nav.evaluation.reid.baseline import baseline_score
    from t2nav.evaluation.reid.pairs import build_pairs, render_pair
    from t2nav.perception.detectors import OracleDetector
    from t2nav.perception.encoders import HistogramEncoder

    ds, world = ci_world
    cfg = ReidPairsConfig(max_pairs_per_kind=1)
    pair = build_pairs(ds, world, cfg)[0]
    im = render_pair(world, ds, pair, cfg)
    det, enc = OracleDetector(), HistogramEncoder()
    det.set_categories(
        {int(o["id"]): o["category"] for o in world.load_scene(pair.scene_id).objects}
    )
    ig = ds.goals[pair.goal_key].image_goals[pair.goal_image]
    from t2nav.core.frames import quaternion_to_pitch, quaternion_to_yaw

    _, _, gids = world.render_view(
        ig.position,
        quaternion_to_yaw(ig.rotation),
        ig.hfov,
        tuple(ig.image_dimensions),
        pair.scene_id,
        pitch_rad=quaternion_to_pitch(ig.rotation),
    )
    _, depth, ids = world.render_agent_view(pair.position, pair.yaw, scene_id=pair.scene_id)
    from t2nav.core.contracts import GoalImage
    from t2nav.graphs.goal_graph import build_goal_graph

    goal = GoalImage(im.goal_rgb, ig.hfov)
    gg = build_goal_graph(goal, det, enc, depth=im.goal_depth, instance_ids=gids)
    assert gg.label == world.load_scene(pair.scene_id).object(pair.goal_object_id)["category"]

    class WithIds:  # the oracle reads the view's id pass
        reads_ids = True

        def detect(self, rgb, depth, _ids=None):
            return det.detect(rgb, depth, ids)

    b = baseline_score(gg, [(im.rgb, im.depth, pair.yaw)], im.mask, WithIds(), enc, world.config)
    assert b.found and 0.0 < b.score <= 1.0
    missing = baseline_score(
        gg, [(im.rgb, im.depth, pair.yaw)], np.zeros_like(im.mask), WithIds(), enc, world.config
    )
    assert not missing.found and missing.score == 0.0


def test_blend_by_hand_and_fit_finds_the_helpful_weight():
    from t2nav.evaluation.reid.blend import blend_scores, fit_blend

    s = blend_scores([0.5, 0.5], [0.2, 0.9], 0.4, 0.5, 1.0)
    assert s == pytest.approx([0.6 * 0.5, 0.6 * 0.5 + 0.4 * 0.8])
    rows = []
    for i in range(20):  # the baseline cannot tell true from twin; place can
        g = f"g{i}"
        rows += [
            _row("true", i % 2, g, 0.5, 0.8 + 0.005 * i),
            _row("twin", i % 2, g, 0.5, 0.4),
            _row("other", i % 2, g, 0.3, 0.5),
        ]
    fit = fit_blend(rows, "place")
    assert fit["n_found"] == 60
    for half in ("held_out_0", "held_out_1", "all"):
        assert fit[half]["w_reid"] > 0 and fit[half]["auc"]["twin"] == 1.0
    assert fit["held_out_0"]["baseline_auc"]["twin"] == 0.5


def test_cli_refuses_val(capsys):
    from t2nav.evaluation.cli.reid import main

    assert main(["measure", "--split", "val", "--out", "unused.json"]) == 2
    assert "val" in capsys.readouterr().err


def test_plot_roc_draws_one_line_per_candidate():
    import matplotlib

    matplotlib.use("Agg")
    from t2nav.evaluation.reid.report import summarise
    from t2nav.evaluation.reid.roc import plot_roc

    rows = []
    for i in range(6):
        g = f"g{i}"
        rows += [
            _row("true", i % 2, g, 0.6, 0.9),
            _row("twin", i % 2, g, 0.5, 0.5),
            _row("other", i % 2, g, 0.4, 0.6),
        ]
    ax = plot_roc(summarise(rows), "twin", names=["baseline", "place"])
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["baseline (1.00)", "place (1.00)"] and len(ax.lines) == 3


@needs_world
def test_dense_sweep_on_a_tiny_grid(ci_world):
    pytest.importorskip("torch")
    pytest.importorskip("efficientnet_lite_pytorch")
    from t2nav.evaluation.reid.pairs import build_pairs
    from t2nav.evaluation.reid.sweep import pairs_from_rows, sweep_dense

    ds, world = ci_world
    pairs = build_pairs(ds, world, ReidPairsConfig(max_pairs_per_kind=2))
    assert pairs_from_rows([p.to_dict() for p in pairs]) == pairs
    grid = {"scale": (1.0,), "block": (4, 7), "min_cos": (0.5,), "ransac_cells": (1.5,)}
    rows = sweep_dense(ds, world, pairs, grid)
    assert [(r["block"], r["scale"]) for r in sorted(rows, key=lambda r: r["block"])] == [
        (4, 1.0),
        (7, 1.0),
    ]
    assert all(0.0 <= r["auc_twin"] <= 1.0 and 0.0 <= r["auc_other"] <= 1.0 for r in rows)
