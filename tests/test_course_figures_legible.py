"""Every plot function of the course draws legible text (>= 8 pt at the notebook's width).

Each function is called with ``ax=None`` under the course's one style (``notebook_setup``) at
its default size, and must return the axes it drew on. Labels that would collide are spread
apart (``place_labels``).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

from types import SimpleNamespace  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import t2nav  # noqa: E402
from t2nav._setup import MIN_FONT_PT, smallest_text_pt  # noqa: E402
from t2nav.agent import plot as P  # noqa: E402
from t2nav.agent.labels import place_labels  # noqa: E402
from t2nav.core.paths import REPO_ROOT  # noqa: E402
from t2nav.topology import plotting as TP  # noqa: E402


@pytest.fixture(autouse=True)
def _style():
    t2nav.notebook_setup(seed=0)
    yield
    plt.close("all")


def _legible(ax):
    assert hasattr(ax, "figure"), f"expected the axes back, got {type(ax).__name__}"
    pt = smallest_text_pt(ax.figure)
    assert pt >= MIN_FONT_PT, f"smallest text {pt:.2f} pt < {MIN_FONT_PT} pt"
    return ax


class _Occ:
    n, cell_m = 100, 0.05

    def __init__(self):
        self.free = np.zeros((100, 100), bool)
        self.free[30:70, 30:70] = True
        self.obstacle = np.zeros((100, 100), bool)
        self.obstacle[29, 29:71] = True

    def bbox(self, pad):
        return slice(20, 80), slice(20, 80)


class _Det:
    def __init__(self, label, r0, c0):
        self.label = label
        self.mask = np.zeros((120, 160), bool)
        self.mask[r0 : r0 + 20, c0 : c0 + 20] = True
        self._box = (r0, c0, r0 + 20, c0 + 20)

    def bbox(self):
        return self._box


def _node(i, label, xy):
    return SimpleNamespace(node_id=i, label=label, position=np.array([*xy, 0.5]))


def test_agent_figures_are_legible():
    rgb = np.full((120, 160, 3), 200, np.uint8)
    _legible(P.plot_detections(rgb, [_Det("table", 40, 30), _Det("plant", 42, 60)]))
    blacklist = SimpleNamespace(regions=[((0.5, 0.5), 0.4, 60)])
    poses = [(0.0, 0.0, 0.0), (0.5, 0.2, 0.0), (1.0, 0.4, 0.0)]
    ax = _legible(P.plot_map(_Occ(), [np.array([[0.9, 0.9], [0.95, 0.9]])], poses,
                             blacklist=blacklist, goal_xy=(1.2, -0.5)))  # fmt: skip
    labels = ax.get_legend().get_texts()
    names = " ".join(t.get_text() for t in labels)
    for name in ("start", "goal object", "TSLC blacklist", "frontier cells", "path"):
        assert name in names, names
    # five nodes within a few centimetres: their labels must not overlap
    nodes = {i: _node(i, lab, (1.0 + 0.03 * i, 1.0)) for i, lab in enumerate("abcde")}
    ax = _legible(P.plot_scene_graph(SimpleNamespace(nodes=nodes), _Occ(), highlight=[1]))
    anns = [t for t in ax.texts if "#" in t.get_text()]
    boxes = [t.get_window_extent() for t in anns]
    assert len(boxes) == 5
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            assert not a.overlaps(b), "scene-graph labels overlap"
    cen = SimpleNamespace(label="plant", centroid_uv=(80.0, 60.0))
    ctx = [SimpleNamespace(label="table", centroid_uv=(40.0, 70.0), relations=["left_of"])]
    _legible(P.plot_goal_graph(SimpleNamespace(central=cen, context=ctx), rgb))
    ax = _legible(P.plot_goal_graph(SimpleNamespace(central=cen, context=[]), rgb))
    assert any("no context" in t.get_text() for t in ax.texts)
    steps = [SimpleNamespace(pose=p) for p in poses]
    loop = SimpleNamespace(t=2, matched_xy=(0.0, 0.1))
    log = SimpleNamespace(steps=steps, loop_detections=[loop])
    ax = _legible(P.plot_trajectory(log, label="full"))
    ax.legend()
    names = [t.get_text() for t in ax.get_legend().get_texts()]
    assert names == ["full", "full: start", "full: stop", "full: loop detected",
                     "full: matched place"]  # fmt: skip


def test_place_labels_is_deterministic_and_separates():
    fig, ax = plt.subplots()
    ax.set(xlim=(0, 1), ylim=(0, 1))
    xy = np.full((6, 2), 0.5)
    first = [a.get_position() for a in place_labels(ax, xy, [f"label {i}" for i in range(6)])]
    fig2, ax2 = plt.subplots()
    ax2.set(xlim=(0, 1), ylim=(0, 1))
    again = [a.get_position() for a in place_labels(ax2, xy, [f"label {i}" for i in range(6)])]
    assert first == again
    boxes = [t.get_window_extent() for t in ax.texts if t.get_text()]
    assert all(not a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1 :])


def test_topology_figures_are_legible():
    dgm = np.array([[0.5, 2.0], [1.0, 1.4]])
    _legible(TP.plot_diagram(dgm, 3.0, label="A"))
    ax = _legible(TP.plot_barcode(dgm[:1]))
    assert list(ax.get_yticks()) == []  # no meaningless ticks on a one-bar barcode
    _legible(TP.plot_landscape(np.ones((2, 11)), 0.0, 5.0))
    _legible(TP.plot_rips_complex(np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]), 1.2))
    poses = np.c_[np.cos(np.linspace(0, 6, 40)), np.sin(np.linspace(0, 6, 40)), np.zeros(40)]
    res = SimpleNamespace(detected=True, match={"position": (1.0, 0.0)})
    history = [(39, poses[-1, :2], res)]
    sigs = [SimpleNamespace(position=(1.0, 0.0))]
    _legible(TP.plot_trajectory_detections(poses, history, sigs))


def test_memory_and_tour_figures_are_legible():
    from t2nav import memory as tm
    from t2nav import tour
    from t2nav.memory import plot as tmplot

    S = np.array([[0.9, 0.1], [0.2, 0.7]])
    _legible(tmplot.plot_similarity(S, ["chair:1", "ball:5"], ["chair:1", "ball:5"], tau=0.6))
    memory = tm.TemporalGraphMemory()
    for t in range(3):
        pos = [[0.1 * t, 0.0, 0.0], [2.0, 1.0, 0.0]]
        memory.add(tm.make_snapshot(pos, np.eye(2), ["ball", "chair"]), t)
    _legible(tmplot.plot_temporal_edges(memory, 2))
    _legible(tmplot.plot_tracks(memory, k_predict=2))
    _legible(tour.plot_pipeline())


def _small_run(tmp_path):
    """A real two-configuration run (oracle, 2 ci episodes, 60 steps) with trajectory logs.

    ``t2nav evaluate`` runs in a subprocess: the agent imports torch, which must not load
    after a GL context of this test process exists.
    """
    import importlib.util
    import os
    import subprocess
    import sys

    from t2nav.evaluation.runs import datasets

    for module in ("torch", "miniworld"):  # the agent's encoder and the embedded world
        if importlib.util.find_spec(module) is None:  # not imported here: see above
            pytest.skip(f"the small ci run needs {module}, absent here (core suite)")

    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT)}
    for cfg in ("baseline", "full"):
        args = [sys.executable, "-m", "t2nav.cli", "evaluate", "--split", "ci", "--config", cfg,
                "--perception", "oracle", "--limit", "2", "--max-steps", "60", "--no-progress",
                "--out", str(tmp_path / f"{cfg}.jsonl"),
                "--log-dir", str(tmp_path / "logs" / cfg)]  # fmt: skip
        done = subprocess.run(args, env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr[-2000:]
    return tmp_path, datasets.load_dataset("embedded", "ci")


def test_evaluation_figures_are_legible(tmp_path):
    from t2nav.evaluation.reporting.figures import comparison_figures, plot_summary
    from t2nav.evaluation.runs.folders import load_perceptions
    from t2nav.worlds.episodes import load_split, scene_basename
    from t2nav.worlds.scene import SceneSpec
    from t2nav.worlds.topdown import plot_topdown

    shipped = t2nav.DATA_DIR / "results" / "embedded_val"
    try:  # the shipped run when it is of the current result schema, else a small fresh one
        per = load_perceptions(shipped)
    except ValueError:
        per = {}
    if per:
        perception = next(iter(per))
        results, runs = shipped / perception, per[perception]
        dataset = load_split(None, "val")
    else:
        results, dataset = _small_run(tmp_path)
        runs = load_perceptions(results)["oracle"]
    _legible(plot_summary(runs, n_resamples=200))

    def spec_of(scene_id):
        return SceneSpec.load(t2nav.DATA_DIR / "scenes" / f"{scene_basename(scene_id)}.json")

    fig6, fig7 = comparison_figures(results, dataset, spec_of, n=min(3, len(runs["full"])))
    for fig in (fig6, fig7):
        _legible(fig.axes[0])
    ep = dataset.episodes[0]
    ax = _legible(plot_topdown(spec_of(ep.scene_id), ep, dataset.goal_of(ep), labels=False))
    names = {t for t in ax.get_legend_handles_labels()[1]}
    assert {"start", "goal object"} <= names, names
