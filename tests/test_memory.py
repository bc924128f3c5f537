"""Tests of t2nav.memory (TeRM) against hand-computed values and brute force."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest
from scipy.spatial.distance import cdist

from t2nav.memory import (
    TemporalGraphMemory,
    TeRMConfig,
    feature_distances,
    link_radius,
    make_snapshot,
    node_table,
    norm_distances,
    similarity,
    snapshot_arrays,
    temporal_edge_weight,
)


def snap(positions, labels, features=None, d=4):
    """A snapshot whose features default to identical all-ones rows (appearance weight gamma)."""
    positions = np.asarray(positions, dtype=float).reshape(-1, 3)
    if features is None:
        features = np.ones((len(positions), d), dtype=np.float32)
    return make_snapshot(positions, features, labels)


def mem(**kw):
    base = {"K": 100, "gamma": 0.9, "lam": 1.0, "tau": 0.6, "alpha": 0.5, "sigma_p": 0.5}
    base.update(kw)
    return TemporalGraphMemory(**base)


# ---------------------------------------------------------------- formulas
def test_similarity_hand_computed():
    # distance 5 m, sigma_p = 5 m: exp(-1)
    same = similarity([0, 0, 0], "chair", [3, 4, 0], "chair", alpha=0.5, sigma_p=5.0)
    other = similarity([0, 0, 0], "chair", [3, 4, 0], "table", alpha=0.5, sigma_p=5.0)
    assert same == pytest.approx(0.5 + 0.5 * math.exp(-1.0), abs=1e-12)
    assert same == pytest.approx(0.6839397205857212, abs=1e-12)
    assert other == pytest.approx(0.18393972058572117, abs=1e-12)
    assert similarity([1, 2, 3], 7, [1, 2, 3], 7, alpha=0.3, sigma_p=0.1) == pytest.approx(1.0)


def test_similarity_matrix_matches_pairwise_formula():
    rng = np.random.default_rng(1)
    pa, pb = rng.normal(size=(4, 3)), rng.normal(size=(6, 3))
    la, lb = rng.choice(["a", "b"], 4), rng.choice(["a", "b"], 6)
    s = similarity(pa, la, pb, lb, alpha=0.3, sigma_p=0.7)
    assert s.shape == (4, 6)
    for i, j in itertools.product(range(4), range(6)):
        want = 0.3 * (la[i] == lb[j]) + 0.7 * math.exp(-np.linalg.norm(pa[i] - pb[j]) / 0.7)
        assert s[i, j] == pytest.approx(want, abs=1e-12)


def test_temporal_edge_weight_hand_computed():
    w = temporal_edge_weight([0.0, 0.0], [3.0, 4.0], gamma=0.95, lam=0.1)
    assert w == pytest.approx(0.95 * math.exp(-0.5), abs=1e-12)
    assert w == pytest.approx(0.5762041, abs=1e-7)
    assert temporal_edge_weight([1.0, 2.0], [1.0, 2.0], gamma=0.8, lam=3.0) == pytest.approx(0.8)


def test_temporal_edge_weight_matrix_and_float32_distances():
    rng = np.random.default_rng(2)
    fa = rng.normal(size=(5, 1280)).astype(np.float32)
    fb = (fa[[0, 2, 4]] + 1e-3 * rng.normal(size=(3, 1280))).astype(np.float32)
    ref = cdist(fa.astype(np.float64), fb.astype(np.float64))
    np.testing.assert_allclose(feature_distances(fa, fb), ref, rtol=1e-9, atol=1e-9)
    w = temporal_edge_weight(fa, fb, gamma=0.95, lam=0.2)
    np.testing.assert_allclose(w, 0.95 * np.exp(-0.2 * ref), rtol=1e-9)
    assert w.shape == (5, 3)


def test_link_radius_is_where_similarity_meets_tau():
    assert link_radius(0.5, 0.5, 0.6) == pytest.approx(0.5 * math.log(5.0))
    r = link_radius(0.4, 0.8, 0.7)
    assert similarity([0, 0, 0], 1, [r, 0, 0], 1, alpha=0.4, sigma_p=0.8) == pytest.approx(0.7)
    assert link_radius(0.5, 0.5, 0.6, same_label=False) == 0.0
    assert link_radius(0.5, 0.5, 0.4) == math.inf
    assert link_radius(0.5, 0.5, 0.5) == math.inf  # sim > 0.5 at every finite distance
    assert link_radius(1.0, 0.5, 1.0) == 0.0  # sim = 1 is never > tau = 1
    assert link_radius(1.0, 0.5, 0.9) == math.inf


# ---------------------------------------------------------------- snapshots
def test_make_snapshot_attributes_and_relations():
    f = np.arange(6, dtype=np.float32).reshape(2, 3)
    g = make_snapshot([[0, 0, 0], [3, 4, 0]], f, ["a", "b"], ids=[11, 12], relations=[(0, 1)])
    assert set(g.nodes) == {0, 1}
    assert g.nodes[1]["det_id"] == 12 and g.nodes[1]["l"] == "b"
    assert g.nodes[1]["f"].dtype == np.float32
    np.testing.assert_array_equal(g.nodes[1]["p"], [3.0, 4.0, 0.0])
    assert g.edges[0, 1]["relation"] == "near"
    assert g.edges[0, 1]["distance_m"] == pytest.approx(5.0)
    nodes, pos, feats, labels = snapshot_arrays(g)
    assert nodes == [0, 1] and pos.shape == (2, 3) and feats.dtype == np.float32
    assert list(labels) == ["a", "b"]
    assert "det_id" in node_table(g).splitlines()[0]


# ---------------------------------------------------------------- edges and the tau cut
def test_tau_cut_and_edge_values():
    # alpha 0.5, sigma_p 0.5, tau 0.6: same-label link radius 0.5 ln 5 = 0.805 m
    m = mem()
    m.add(snap([[0, 0, 0], [5, 0, 0], [9, 0, 0]], ["chair", "chair", "lamp"]), t=0)
    out = m.add(snap([[0.7, 0, 0], [5.9, 0, 0], [9, 0, 0]], ["chair", "chair", "bed"]), t=1)
    # 0 -> 0 at 0.7 m is linked, 1 -> 1 at 0.9 m is not, lamp -> bed at 0 m is not
    assert out["edges"].tolist() == [[0, 0]]
    assert out["similarity"][0] == pytest.approx(0.5 + 0.5 * math.exp(-1.4))
    assert out["weight"][0] == pytest.approx(0.9)  # identical features
    assert out["dt"] == 1.0
    assert out["prev"].tolist() == [0, -1, -1]
    assert out["new_tracks"] == [3, 4]


def test_tau_is_strict():
    m = mem(alpha=1.0, tau=1.0)
    m.add(snap([[0, 0, 0]], ["a"]), 0)
    assert m.add(snap([[0, 0, 0]], ["a"]), 1)["edges"].shape == (0, 2)
    m = mem(alpha=1.0, tau=0.99)
    m.add(snap([[0, 0, 0]], ["a"]), 0)
    assert m.add(snap([[50, 0, 0]], ["a"]), 1)["edges"].tolist() == [[0, 0]]


@pytest.mark.parametrize("normalize", [True, False])
def test_edge_weights_use_feature_distance(normalize):
    fa = np.array([[3.0, 0.0], [0.0, 2.0]], dtype=np.float32)
    fb = np.array([[3.0, 4.0], [0.0, 1.0]], dtype=np.float32)
    m = mem(normalize_features=normalize, lam=0.5, tau=0.0, alpha=0.5)
    m.add(make_snapshot([[0, 0, 0], [0.1, 0, 0]], fa, ["a", "a"]), 0)
    out = m.add(make_snapshot([[0, 0, 0], [0.1, 0, 0]], fb, ["a", "a"]), 2)
    ua = fa / np.linalg.norm(fa, axis=1, keepdims=True) if normalize else fa
    ub = fb / np.linalg.norm(fb, axis=1, keepdims=True) if normalize else fb
    want = temporal_edge_weight(ua, ub, gamma=0.9, lam=0.5)
    i, j = out["edges"].T
    np.testing.assert_allclose(out["weight"], want[i, j], rtol=1e-6)
    assert out["edges"].shape == (4, 2) and out["dt"] == 2.0
    e = m.temporal_edges(2)
    assert e["pairs"] == [(0, 0), (0, 1), (1, 0), (1, 1)]
    np.testing.assert_allclose(e["decayed_weight"], e["weight"])  # newest snapshot: age 0


# ---------------------------------------------------------------- bounded window
def test_window_is_bounded_and_drops_edges():
    m = mem(K=3)
    for t in range(10):
        m.add(snap([[0.1 * t, 0, 0], [4, 0, 0]], ["chair", "lamp"]), t)
    assert len(m) == 3
    assert m.times.tolist() == [7.0, 8.0, 9.0]
    report = m.memory_report()
    assert report["n_snapshots"] == 3 and report["n_nodes"] == 6
    assert report["n_temporal_edges"] == 4  # the oldest snapshot's incoming edges are gone
    assert report["n_tracks"] == 2
    assert all(t >= 7 for obs in m.tracks.values() for t, _ in obs)
    assert m.temporal_edges(7)["pairs"] == []
    with pytest.raises(ValueError, match="t=6"):
        m.snapshot(6)
    tid = m.track_of(9, 0)
    assert tid == m.track_of(7, 0) == 0  # the track id outlives the dropped snapshots
    # consistency counts the two edges left: gamma^1 * gamma + gamma^0 * gamma
    assert m.consistency(tid) == pytest.approx(0.9**2 + 0.9)
    assert m.consistency(tid, normalize=True) == pytest.approx(1.0)


def test_norm_distances_from_given_squared_norms():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(6, 5)), rng.normal(size=(4, 5))
    sq_a, sq_b = np.einsum("nd,nd->n", a, a), np.einsum("nd,nd->n", b, b)
    d = norm_distances(a, b, sq_a, sq_b)
    np.testing.assert_allclose(d, cdist(a, b), atol=1e-12)
    np.testing.assert_array_equal(feature_distances(a, b), d)
    assert norm_distances(a, a, (a * a).sum(1), (a * a).sum(1)).min() >= 0.0  # clipped at 0


def test_window_storage_observations_and_oldest_drop():
    m = mem(K=2)
    for t in range(3):
        m.add(snap([[0.1 * t, 0, 0]], ["chair"]), t)
    w = m.window  # the memory's storage: observations, dropping the oldest
    assert len(m) == len(w) == 2 and m.n_tracks == 1 and w.newest() is w.snaps[-1]
    obs = w.observations(0)
    assert [(s.t, i) for s, i in obs] == [(1.0, 0), (2.0, 0)]
    assert [s.seq for s in w.snaps] == [1, 2]
    assert w.snaps[0].src.size == 0 and w.snaps[0].prev.tolist() == [-1]  # edges from t=0 gone
    old = w.drop_oldest()
    assert old.t == 1.0 and len(m) == 1 and [s.t for s, _ in w.observations(0)] == [2.0]
    with pytest.raises(ValueError, match="track 5"):
        w.observations(5)
    with pytest.raises(ValueError, match="empty"):
        mem().window.newest()


def test_window_of_one():
    m = mem(K=1)
    m.add(snap([[0, 0, 0]], ["a"]), 0)
    out = m.add(snap([[0.1, 0, 0]], ["a"]), 1)
    assert out["prev"].tolist() == [0] and out["dropped_t"] == 0.0
    assert len(m) == 1 and m.velocity(m.track_of(1, 0)) is None


# ---------------------------------------------------------------- track assignment
def test_assignment_is_one_to_one_maximum_similarity():
    # the greedy choice for new node 0 (closest old node is 1) would leave new node 1 unlinked
    m = mem()
    m.add(snap([[0, 0, 0], [0.6, 0, 0]], ["chair", "chair"]), 0)
    out = m.add(snap([[0.35, 0, 0], [0.9, 0, 0]], ["chair", "chair"]), 1)
    assert out["prev"].tolist() == [0, 1]
    assert out["assignment"] == {0: 0, 1: 1}


def test_assignment_matches_brute_force():
    rng = np.random.default_rng(3)
    for _ in range(25):
        n, k = rng.integers(1, 5), rng.integers(1, 5)
        pa, pb = rng.uniform(0, 1.5, (n, 3)), rng.uniform(0, 1.5, (k, 3))
        la, lb = rng.choice(["a", "b"], n), rng.choice(["a", "b"], k)
        m = mem()
        m.add(snap(pa, la), 0)
        out = m.add(snap(pb, lb), 1)
        s = similarity(pa, la, pb, lb, alpha=0.5, sigma_p=0.5)
        edge = s > 0.6
        best = 0.0
        for r in range(min(n, k) + 1):
            for rows in itertools.permutations(range(n), r):
                for cols in itertools.combinations(range(k), r):
                    if all(edge[i, j] for i, j in zip(rows, cols)):
                        best = max(best, sum(s[i, j] for i, j in zip(rows, cols)))
        got = sum(s[i, j] for j, i in enumerate(out["prev"]) if i >= 0)
        assert got == pytest.approx(best, abs=1e-12)
        assert all(edge[i, j] for j, i in enumerate(out["prev"]) if i >= 0)
        matched = [i for i in out["prev"] if i >= 0]
        assert len(matched) == len(set(matched))


def test_joint_assignment_uses_appearance():
    fa, fb = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    before = make_snapshot([[0, 0, 0], [0.5, 0, 0]], [fa, fb], ["chair", "chair"])
    after = make_snapshot([[0.2, 0, 0], [0.3, 0, 0]], [fb, fa], ["chair", "chair"])
    by_sim, joint = mem(), mem(assignment="joint", lam=2.0)
    for m in (by_sim, joint):
        m.add(before, 0)
    assert by_sim.add(after, 1)["prev"].tolist() == [0, 1]  # positions only
    assert joint.add(after, 1)["prev"].tolist() == [1, 0]  # appearance decides


# ---------------------------------------------------------------- velocity and prediction
def test_velocity_and_prediction_of_a_moving_object():
    m = mem()
    for t in (0, 2, 4, 6):  # dt = 2: the box moves 0.3 m per snapshot, 0.15 m per time unit
        m.add(snap([[0.3 * t / 2, 1.0, 0], [5, 5, 0]], ["box", "lamp"]), t)
    box = m.track_of(6, 0)
    assert box == m.track_of(0, 0)
    np.testing.assert_allclose(m.velocity(box), [0.15, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(m.velocity(m.track_of(6, 1)), [0.0, 0.0, 0.0], atol=1e-12)
    m.add(snap([[1.2, 1.0, 0], [5, 5, 0], [2, 2, 2]], ["box", "lamp", "cup"]), 8)
    pred = m.predict(4)
    np.testing.assert_allclose(pred[0], [1.2 + 4 * 0.15, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(pred[1], [5, 5, 0], atol=1e-12)
    np.testing.assert_allclose(pred[2], [2, 2, 2])  # new node: no velocity, stays
    v = m.velocities()
    assert np.isnan(v[2]).all() and not np.isnan(v[:2]).any()
    np.testing.assert_allclose(m.predict(0), m.current_positions)


def test_velocity_span_averages_noise():
    m = mem()
    xs = [0.0, 0.12, 0.18, 0.33, 0.40]  # noisy 0.1 m per step
    for t, x in enumerate(xs):
        m.add(snap([[x, 0, 0]], ["box"]), t)
    tid = m.track_of(4, 0)
    np.testing.assert_allclose(m.velocity(tid), [0.40 - 0.33, 0, 0], atol=1e-12)  # paper
    np.testing.assert_allclose(m.velocity(tid, span=4), [0.10, 0, 0], atol=1e-12)
    np.testing.assert_allclose(m.velocity(tid, span=50), [0.10, 0, 0], atol=1e-12)
    np.testing.assert_allclose(m.velocities(span=4)[0], [0.10, 0, 0], atol=1e-12)
    assert m.velocity(m.track_of(0, 0)) is not None
    m2 = mem()
    m2.add(snap([[0, 0, 0]], ["box"]), 0)
    assert m2.velocity(0) is None


# ---------------------------------------------------------------- retrieval
def test_retrieve_by_label_and_window():
    m = mem()
    m.add(snap([[0, 0, 0], [1, 0, 0]], ["chair", "table"]), 0)
    m.add(snap([[0.1, 0, 0]], ["chair"]), 1)
    m.add(snap([[3, 3, 0], [0.2, 0, 0], [1, 0, 0]], ["chair", "chair", "table"]), 2)
    got = m.retrieve("chair", 1, 2)
    assert [t for t, _ in got] == [1.0, 2.0, 2.0]
    np.testing.assert_allclose(np.array([p for _, p in got]), [[0.1, 0, 0], [3, 3, 0], [0.2, 0, 0]])
    assert [t for t, _ in m.retrieve("table")] == [0.0, 2.0]
    assert m.retrieve("sofa") == []
    assert m.retrieve("chair", t_max=0.5)[0][0] == 0.0


# ---------------------------------------------------------------- consistency
def test_consistency_hand_computed():
    gamma, lam = 0.9, 1.0
    m = mem(gamma=gamma, lam=lam, normalize_features=False)
    feats = [[0.0, 0.0], [0.0, 0.5], [0.0, 0.5], [0.3, 0.9]]
    for t, f in enumerate(feats):
        m.add(make_snapshot([[0, 0, 0]], np.array([f]), ["vase"]), t)
    w1, w2, w3 = gamma * math.exp(-lam * 0.5), gamma, gamma * math.exp(-lam * 0.5)
    want = gamma**2 * w1 + gamma * w2 + w3
    tid = m.track_of(3, 0)
    assert m.consistency(tid) == pytest.approx(want, abs=1e-12)
    assert m.consistency(tid, normalize=True) == pytest.approx(want / (0.9 + 0.81 + 0.729))
    assert m.current_consistency() == pytest.approx([want])
    np.testing.assert_allclose(m.snapshot_weights(), [0.729, 0.81, 0.9, 1.0])


def test_consistency_rewards_persistent_tracks():
    m = mem()
    for t in range(6):  # the chair is seen every step; the table only at t = 0, 2, 4, 5
        pos, lab = [[0, 0, 0]], ["chair"]
        if t in (0, 2, 4, 5):
            pos, lab = pos + [[3, 0, 0]], lab + ["table"]
        m.add(snap(pos, lab), t)
    c = m.current_consistency()
    assert c[0] == pytest.approx(m.consistency(m.track_of(5, 0)))
    assert c[1] == pytest.approx(m.consistency(m.track_of(5, 1)))
    assert c[0] > 4 * c[1] > 0.0
    assert m.consistency(m.track_of(0, 1)) == 0.0  # seen once


# ---------------------------------------------------------------- graph views, config
def test_to_networkx_and_report():
    m = mem()
    rel = [(0, 1, "next to")]
    m.add(make_snapshot([[0, 0, 0], [1, 0, 0]], np.eye(2, 4), ["a", "b"], relations=rel), 0)
    m.add(make_snapshot([[0, 0, 0], [1, 0, 0]], np.eye(2, 4), ["a", "b"], relations=rel), 1)
    g = m.to_networkx()
    kinds = [d["kind"] for _, _, d in g.edges(data=True)]
    assert g.number_of_nodes() == 4
    assert kinds.count("spatial") == 2 and kinds.count("temporal") == 2
    assert g.edges[(0.0, 0), (1.0, 0)]["assigned"] is True
    assert g.edges[(0.0, 0), (1.0, 0)]["dt"] == 1.0
    assert g.nodes[(1.0, 1)]["track"] == 1
    report = m.memory_report()
    assert report["feature_dim"] == 4 and report["array_bytes"] > 0


def test_from_config_and_empty_snapshots():
    cfg = TeRMConfig(K=5, gamma=0.8, tau=0.7)
    m = TemporalGraphMemory.from_config(cfg)
    assert (m.K, m.gamma, m.tau, m.sigma_p, m.lam) == (5, 0.8, 0.7, cfg.sigma_p_m, cfg.lam)
    m.add(nx.Graph(), 0)
    assert m.predict(3).shape == (0, 3) and m.current_consistency().shape == (0,)
    out = m.add(snap([[0, 0, 0]], ["a"]), 1)
    assert out["new_tracks"] == [0]
    assert m.add(nx.Graph(), 2)["edges"].shape == (0, 2)


def test_defaults_come_from_the_config_and_parameters_are_read_only():
    m, cfg = TemporalGraphMemory(), TeRMConfig()
    got = (m.K, m.gamma, m.lam, m.tau, m.alpha, m.sigma_p, m.normalize_features, m.assignment)
    want = (cfg.K, cfg.gamma, cfg.lam, cfg.tau, cfg.alpha, cfg.sigma_p_m)
    assert got == want + (cfg.normalize_features, cfg.assignment)
    with pytest.raises(AttributeError):
        m.tau = 0.1  # the linker already holds tau: a silent change would not apply
    assert m.dynamics.window is m.window


# ---------------------------------------------------------------- bad input
def _graph(nodes):
    g = nx.Graph()
    for key, attrs in nodes.items():
        g.add_node(key, **attrs)
    return g


def test_feature_dimensions_that_differ_name_the_node():
    g = _graph(
        {
            "a": {"p": np.zeros(3), "f": np.zeros(4), "l": "x"},
            "odd": {"p": np.ones(3), "f": np.zeros(5), "l": "x"},
        }
    )
    with pytest.raises(ValueError, match="'odd'.*feature"):
        mem().add(g, 0)
    m = mem()
    m.add(snap([[0, 0, 0]], ["x"], d=4), 0)
    with pytest.raises(ValueError, match="node 0.*feature.*memory"):
        m.add(snap([[0, 0, 0]], ["x"], d=8), 1)
    with pytest.raises(ValueError, match="same feature dimension"):
        feature_distances(np.zeros((2, 3)), np.zeros((2, 4)))


def test_nan_positions_and_features_name_the_node():
    g = _graph({"cup": {"p": np.array([0.0, np.nan, 1.0]), "f": np.zeros(4), "l": "cup"}})
    with pytest.raises(ValueError, match="'cup'.*position"):
        mem().add(g, 0)
    g = _graph({"cup": {"p": np.zeros(3), "f": np.array([0.0, np.inf]), "l": "cup"}})
    with pytest.raises(ValueError, match="'cup'.*feature"):
        mem().add(g, 0)
    g = _graph({"cup": {"p": np.zeros(2), "f": np.zeros(4), "l": "cup"}})
    with pytest.raises(ValueError, match="'cup'.*shape"):
        mem().add(g, 0)
    g = _graph({"cup": {"p": np.zeros(3), "l": "cup"}})
    with pytest.raises(ValueError, match="'cup'.*'f'"):
        mem().add(g, 0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"K": 0}, "K"),
        ({"K": -3}, "K"),
        ({"K": 2.5}, "K"),
        ({"gamma": 0.0}, "gamma"),
        ({"gamma": 1.0}, "gamma"),
        ({"gamma": 1.5}, "gamma"),
        ({"lam": 0.0}, "lam"),
        ({"tau": 1.2}, "tau"),
        ({"alpha": -0.1}, "alpha"),
        ({"sigma_p": 0.0}, "sigma_p"),
        ({"assignment": "greedy"}, "assignment"),
    ],
)
def test_bad_parameters_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        mem(**kwargs)


def test_bad_calls_raise():
    m = mem()
    m.add(snap([[0, 0, 0]], ["a"]), 5)
    with pytest.raises(ValueError, match="t must increase"):
        m.add(snap([[0, 0, 0]], ["a"]), 5)
    with pytest.raises(ValueError, match="t must be finite"):
        m.add(snap([[0, 0, 0]], ["a"]), float("nan"))
    with pytest.raises(ValueError, match="track 99"):
        m.velocity(99)
    with pytest.raises(ValueError, match="span"):
        m.velocity(0, span=0)
    with pytest.raises(ValueError, match="k must"):
        m.predict(-1)
    with pytest.raises(ValueError, match="node 'zz'"):
        m.track_of(5, "zz")
    with pytest.raises(ValueError, match="t_min"):
        m.retrieve("a", 3, 1)
    with pytest.raises(ValueError, match="empty"):
        mem().predict(1)
    with pytest.raises(ValueError, match="gamma"):
        temporal_edge_weight(np.zeros(2), np.zeros(2), gamma=1.0, lam=1.0)
    with pytest.raises(ValueError, match="sigma_p"):
        similarity(np.zeros(3), "a", np.zeros(3), "a", alpha=0.5, sigma_p=-1.0)
    with pytest.raises(ValueError, match="p_j row 1"):
        similarity(np.zeros((2, 3)), "a", [[0, 0, 0], [0, np.nan, 0]], ["a", "a"], 0.5, 1.0)
    with pytest.raises(ValueError, match="f_i"):
        temporal_edge_weight([0.0, np.inf], [0.0, 0.0], gamma=0.9, lam=1.0)
    with pytest.raises(ValueError, match="l_j"):
        similarity(np.zeros((2, 3)), ["a", "b"], np.zeros((2, 3)), ["a"], alpha=0.5, sigma_p=1.0)
    with pytest.raises(ValueError, match="positions"):
        make_snapshot(np.zeros((2, 2)), np.zeros((2, 4)), ["a", "b"])
    with pytest.raises(ValueError, match="features"):
        make_snapshot(np.zeros((2, 3)), np.zeros((3, 4)), ["a", "b"])
    with pytest.raises(ValueError, match="labels"):
        make_snapshot(np.zeros((2, 3)), np.zeros((2, 4)), ["a"])
    with pytest.raises(ValueError, match="relations"):
        make_snapshot(np.zeros((2, 3)), np.zeros((2, 4)), ["a", "b"], relations=[(0, 5)])
