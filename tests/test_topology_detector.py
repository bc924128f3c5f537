"""Tests of the TSLC loop detector (Algorithm 1)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from t2nav.topology import LoopDetector, TSLCConfig, embed, epsnet_indices
from t2nav.topology.synthetic import (
    exploring_trajectory,
    laps_trajectory,
    room_walk_trajectory,
    straight_trajectory,
)


def decisions(det):
    return [
        (s, r.detected, r.match["index"] if r.match else None, r.confidence)
        for s, _, r in det.history
    ]


def run(det, poses):
    for p in poses:
        det.update(p)
    return decisions(det)


def test_nothing_under_min_poses_and_only_every_interval():
    det = LoopDetector()
    poses = laps_trajectory(2.0)
    for i in range(9):
        assert det.update(poses[i], step=0) == (False, None, 0.0)
    assert det.stats["signatures"] == 0
    for i in range(9, 40):
        det.update(poses[i])
    assert [s for s, _, _ in det.history] == [10, 20, 30]


def test_fires_on_repeated_laps():
    det = LoopDetector()
    hist = run(det, laps_trajectory(3.0, radius=2.0, noise_m=0.02, seed=1))
    fired = [h for h in hist if h[1]]
    assert len(fired) >= 3
    lap = 2 * np.pi * 2.0 / 0.25
    assert all(s > lap for s, *_ in fired)  # only once a loop has been closed
    assert all(0.0 < c <= 1.0 for *_, c in fired)
    _, _, res = det.history[-1]
    assert res.match is None or res.match["position"].shape == (2,)


def test_window_mode_fires_on_tight_laps_only():
    det = LoopDetector(mode="window")
    assert any(h[1] for h in run(det, laps_trajectory(4.0, radius=0.8)))
    det = LoopDetector(mode="window")
    assert not any(h[1] for h in run(det, exploring_trajectory(300, seed=4)))


@pytest.mark.parametrize("mode", ["cumulative", "window"])
@pytest.mark.parametrize(
    "poses", [straight_trajectory(400), exploring_trajectory(400, seed=0)], ids=["line", "explore"]
)
def test_quiet_on_straight_exploration(mode, poses):
    det = LoopDetector(mode=mode)
    hist = run(det, poses)
    assert len(hist) == 39
    assert not any(h[1] for h in hist)


@pytest.mark.parametrize("mode", ["cumulative", "window"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pruning_never_changes_a_decision(mode, seed):
    poses = room_walk_trajectory(260, size_m=6.0, seed=seed)
    pruned = LoopDetector(mode=mode, prune_with_bounds=True)
    full = LoopDetector(mode=mode, prune_with_bounds=False)
    a, b = run(pruned, poses), run(full, poses)
    assert a == b
    assert pruned.stats["exact_w2"] <= full.stats["exact_w2"]
    if mode == "cumulative":
        assert any(h[1] for h in a)  # the comparison is not vacuous


def test_pruning_with_many_stored_signatures():
    rng = np.random.default_rng(0)
    base = LoopDetector()
    sigs = []
    for _ in range(120):
        k = rng.integers(0, 6)
        b = rng.uniform(0, 2, k)
        dgm = np.column_stack([b, b + rng.uniform(0.1, 2.5, k)])
        sigs.append(base.make_signature(dgm, rng.uniform(-1, 1, 2)))
    queries = [base.make_signature(s.diagram + 0.05, s.position) for s in sigs[:40]]
    full = LoopDetector(prune_with_bounds=False, exclude_recent_signatures=0)
    pruned = LoopDetector(exclude_recent_signatures=0)
    for det in (full, pruned):
        for s in sigs:
            det.add_signature(s)
    for q in queries:
        d_full, j_full = full.match(q)
        d_pruned, j_pruned = pruned.match(q)
        if d_full < 2.0:
            assert (d_pruned, j_pruned) == (d_full, j_full)
        else:
            assert not d_pruned < 2.0
    assert pruned.stats["exact_w2"] < full.stats["exact_w2"]


def test_vectorised_small_w2_equals_w2():
    from t2nav.topology import w2

    rng = np.random.default_rng(1)
    det = LoopDetector(exclude_recent_signatures=0)
    for _ in range(60):
        k = rng.integers(0, 3)
        b = rng.uniform(0, 2, k)
        det.add_signature(
            det.make_signature(np.column_stack([b, b + rng.uniform(0, 2, k)]), [0, 0])
        )
    cand = np.arange(60)
    for k in (1, 2, 5):
        b = rng.uniform(0, 2, k)
        cur = det.make_signature(np.column_stack([b, b + rng.uniform(0, 2, k)]), [0, 0])
        known = det.small_w2(cur, cand)
        small = np.flatnonzero(~np.isnan(known))
        assert small.size == sum(len(s.diagram) <= 1 for s in det.signatures)
        for j in small:
            assert known[j] == w2(cur.diagram, det.signatures[j].diagram)


def test_literal_algorithm_fires_on_a_straight_corridor():
    # without the two extra rules, empty diagrams match each other at distance 0
    det = LoopDetector(min_features=0, exclude_recent_signatures=0)
    hist = run(det, straight_trajectory(100))
    assert all(h[1] for h in hist[1:]) and hist[1][3] == 1.0


def test_whole_trajectory_input_equals_incremental_and_is_deterministic():
    poses = room_walk_trajectory(150, seed=7)
    inc = run(LoopDetector(), poses)
    det = LoopDetector()
    for i in range(len(poses)):
        det.update(poses[: i + 1])
    assert decisions(det) == inc
    assert run(LoopDetector(), poses) == inc
    with pytest.raises(ValueError, match="poses"):
        det.update(poses[:10])


def test_epsnet_is_incremental_greedy_net():
    poses = room_walk_trajectory(300, seed=1)
    det = LoopDetector(reduction="epsnet", epsnet_cap=1000)
    run(det, poses)
    np.testing.assert_array_equal(det.trajectory.net.indices, epsnet_indices(embed(poses), 0.3))
    capped = LoopDetector(reduction="epsnet", epsnet_cap=40)
    run(capped, poses)
    assert len(capped.signature_points()) <= 40


def test_bad_input_and_config():
    det = LoopDetector()
    with pytest.raises(ValueError, match="poses"):
        det.update([0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="poses"):
        det.update(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="mode"):
        TSLCConfig(mode="spiral")
    with pytest.raises(ValueError, match="eps_max_m"):
        TSLCConfig(eps_max_m=-1.0)
    assert LoopDetector.from_config(TSLCConfig(mode="window")).config.mode == "window"


def test_paper_style_pipeline_agrees():
    pytest.importorskip("sklearn")
    from t2nav.topology import PaperStyleLoopDetector

    poses = room_walk_trajectory(120, size_m=5.0, seed=3)
    a = run(LoopDetector(), poses)
    b = run(PaperStyleLoopDetector(), poses)
    assert [h[:3] for h in a] == [h[:3] for h in b]
    np.testing.assert_allclose([h[3] for h in a], [h[3] for h in b], atol=1e-4)


# ----------------------------------------------------------------------------- building blocks
def test_epsnet_grows_incrementally_like_one_pass():
    from t2nav.topology import EpsNet

    z = embed(room_walk_trajectory(200, seed=2))
    net = EpsNet(0.3, 3)
    added = [net.add(i, p) for i, p in enumerate(z)]
    np.testing.assert_array_equal(net.indices, epsnet_indices(z, 0.3))
    assert sum(added) == len(net) and added[0]
    np.testing.assert_array_equal(net.points, z[net.indices])
    capped = EpsNet.greedy(z, 0.3, max_points=7)
    assert capped.indices == net.indices[:7]
    with pytest.raises(ValueError, match="eps"):
        EpsNet(0.0, 3)


def test_trajectory_buffer_schedule_modes_and_input():
    from t2nav.topology import TrajectoryBuffer

    poses = laps_trajectory(2.0)
    buf = TrajectoryBuffer(TSLCConfig())
    for i in range(9):
        buf.add(poses[i])
        assert buf.due(0) is None  # fewer than min_poses
    buf.add(poses[:12])  # the whole trajectory so far: rows 9..11 are appended
    assert len(buf) == 12 and buf.due() is None and buf.due(20) == 20
    np.testing.assert_array_equal(buf.poses, poses[:12])
    np.testing.assert_array_equal(buf.points(), embed(poses[:12]))
    np.testing.assert_array_equal(buf.position, poses[11, :2])
    win = TrajectoryBuffer(TSLCConfig(mode="window", window_poses=5))
    win.add(poses[:12])
    np.testing.assert_array_equal(win.points(), embed(poses[7:12]))
    assert buf.net is None and win.net is None
    with pytest.raises(ValueError, match="already seen"):
        buf.add(poses[:5])


def test_epsnet_radius_grows_when_full():
    from t2nav.topology import TrajectoryBuffer

    poses = room_walk_trajectory(400, seed=3)
    buf = TrajectoryBuffer(TSLCConfig(reduction="epsnet", epsnet_cap=20))
    buf.add(poses)
    assert buf.epsnet_rebuilds > 0 and len(buf.net) <= 20
    eps = buf.net.eps
    assert eps == pytest.approx(0.3 * 1.25**buf.epsnet_rebuilds)
    # the rebuilt net is the greedy net of all poses at the grown radius, or its prefix
    full = epsnet_indices(embed(poses), eps)
    assert buf.net.indices == list(full[: len(buf.net)])


def test_best_match_pruned_equals_full_scan():
    from t2nav.topology import best_match, combined_distance, w2
    from t2nav.topology.matching import w2_lower_bound

    rng = np.random.default_rng(3)
    det = LoopDetector()
    sigs = []
    for _ in range(50):
        k = rng.integers(0, 6)
        b = rng.uniform(0, 2, k)
        sigs.append(det.make_signature(np.column_stack([b, b + rng.uniform(0.1, 2, k)]), [0, 0]))
    cur = sigs[0]
    cand = np.arange(1, 50)
    l2, sup = det.landscape_terms(cur, sigs[1:])
    exact = np.array([w2(cur.diagram, s.diagram) for s in sigs[1:]])
    bound = w2_lower_bound([s.w2_norm for s in sigs[1:]], cur.w2_norm, sup)
    assert np.all(bound <= exact + 1e-12)
    d_all = combined_distance(exact, l2)
    calls = []

    def w2_at(pos):
        calls.append(pos)
        return float(exact[pos])

    for theta in (0.5, 1.0, 2.0, 10.0):
        calls.clear()
        cfg = TSLCConfig(theta_w=theta)
        got = best_match(cand, l2, bound, w2_at, cfg)
        n_calls = len(calls)
        full = best_match(cand, l2, bound, w2_at, replace(cfg, prune_with_bounds=False))
        assert full == (d_all.min(), int(cand[np.argmin(d_all)]))
        if full[0] < theta:
            assert got == full
        else:
            assert not got[0] < theta
        assert n_calls < len(cand)  # the bounds spared some exact W2 solves


def test_empty_stored_diagram_never_matches():
    # issue 11 section 4: a nearly empty current diagram was "close" to an empty stored one
    det = LoopDetector(exclude_recent_signatures=0)
    for _ in range(5):
        det.add_signature(det.make_signature(np.empty((0, 2)), [0.0, 0.0]))
    tiny = det.make_signature(np.array([[0.3, 0.45]]), [0.5, 0.0])
    assert det.match(tiny) == (np.inf, -1)
    # the same query does match a stored diagram that carries a feature
    det.add_signature(det.make_signature(np.array([[0.3, 0.5]]), [0.0, 0.0]))
    d, j = det.match(tiny)
    assert j == 5 and d < 2.0
    # min_features=2: a one-point stored diagram is no candidate either
    det2 = LoopDetector(exclude_recent_signatures=0, min_features=2)
    det2.add_signature(det2.make_signature(np.array([[0.3, 0.5]]), [0.0, 0.0]))
    two = det2.make_signature(np.array([[0.3, 0.5], [0.1, 0.4]]), [0.0, 0.0])
    assert det2.match(two) == (np.inf, -1)


def test_literal_setting_matches_empty_stored_diagrams():
    det = LoopDetector(min_features=0, exclude_recent_signatures=0)
    det.add_signature(det.make_signature(np.empty((0, 2)), [0.0, 0.0]))
    tiny = det.make_signature(np.array([[0.3, 0.45]]), [0.5, 0.0])
    d, j = det.match(tiny)
    assert j == 0 and d == pytest.approx(0.7 * tiny.w2_norm + 0.3 * tiny.landscape_norm)


def test_spin_then_walk_gives_no_loop_with_guards():
    # the agent turns on the spot (empty diagrams), walks 2.7 m out and makes a tiny wiggle
    spin = np.column_stack([np.zeros(12), np.zeros(12), np.radians(30.0) * np.arange(12)])
    out = straight_trajectory(60)
    rng = np.random.default_rng(0)
    wiggle = out[-1] + np.column_stack([rng.normal(0, 0.05, (40, 2)), rng.normal(0, 0.3, 40)])
    poses = np.vstack([spin, out, wiggle])
    guarded = run(LoopDetector(), poses)
    assert not any(h[1] for h in guarded)
