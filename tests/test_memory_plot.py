"""Tests of the TeRM figures (t2nav.memory.plot): they draw what they are given."""

from __future__ import annotations

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from t2nav.memory import TemporalGraphMemory, make_snapshot  # noqa: E402
from t2nav.memory.plot import plot_similarity, plot_temporal_edges, plot_tracks  # noqa: E402


@pytest.fixture
def memory():
    m = TemporalGraphMemory(K=10)
    for t in range(4):
        p = [[0.2 * t, 0, 0], [3, 0, 0]]
        m.add(make_snapshot(p, np.ones((2, 4)), ["ball", "lamp"]), t)
    yield m
    plt.close("all")


def test_plot_similarity_marks_cells_above_tau():
    s = np.array([[0.9, 0.1], [0.2, 0.7]])
    fig, ax = plt.subplots()
    assert plot_similarity(s, ["a", "b"], ["c", "d"], tau=0.6, ax=ax) is ax
    assert len(ax.patches) == 2  # the two cells with sim > 0.6
    assert [t.get_text() for t in ax.texts] == ["0.90", "0.10", "0.20", "0.70"]
    plt.close(fig)


def test_plot_temporal_edges_draws_one_line_per_edge(memory):
    ax = plot_temporal_edges(memory, 3)
    assert len(ax.lines) == len(memory.temporal_edges(3)["pairs"]) == 2
    with pytest.raises(ValueError, match="t=0"):
        plot_temporal_edges(memory, 0)


def test_plot_tracks_with_prediction(memory):
    fig, ax = plt.subplots()
    assert plot_tracks(memory, k_predict=2, ax=ax) is ax
    assert len(ax.lines) == len(memory.tracks) == 2
    np.testing.assert_allclose(ax.collections[-1].get_offsets()[0], [0.6 + 2 * 0.2, 0.0])
