"""Perception: the oracle detector returns masks and labels, never world ids."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

try:  # torch before any GL context (triton vs llvmpipe), when it is installed
    import torch  # noqa: F401
except ImportError:  # pragma: no cover - the core suite runs without torch
    torch = None

from t2nav.perception.config import DetectorConfig
from t2nav.perception.detectors import OracleDetector, make_detector
from t2nav.perception.types import Detection, Detector


def id_image():
    ids = np.zeros((60, 80), np.int32)
    ids[5:25, 10:30] = 7  # chair
    ids[30:50, 40:70] = 12  # table
    ids[40:55, 5:20] = 3  # chair
    ids[0:2, 0:2] = 9  # 4 px: too small
    ids[55:60, 60:80] = 99  # not an object (wall id missing from the table)
    return ids


CATS = {7: "chair", 12: "table", 3: "chair", 9: "cup"}


def test_masks_and_labels():
    det = OracleDetector(CATS)
    out = det.detect(None, None, id_image())
    assert isinstance(det, Detector)
    assert [d.label for d in out] == ["chair", "table", "chair"]  # raster order of first pixel
    assert [d.area for d in out] == [400, 600, 225]
    assert out[1].bbox() == (30, 40, 50, 70)
    for d in out:
        assert isinstance(d, Detection)
        assert d.mask.dtype == bool
        assert set(vars(d)) == {"mask", "label", "score"}  # no id field anywhere


def test_permuted_ids_give_identical_detections():
    ids = id_image()
    perm = {7: 501, 12: 2, 3: 88, 9: 40, 99: 7}
    ids2 = np.vectorize(lambda v: perm.get(int(v), 0))(ids).astype(np.int32)
    cats2 = {perm[k]: v for k, v in CATS.items()}
    a = OracleDetector(CATS).detect(None, None, ids)
    b = OracleDetector(cats2).detect(None, None, ids2)
    assert [d.label for d in a] == [d.label for d in b]
    for da, db in zip(a, b):
        np.testing.assert_array_equal(da.mask, db.mask)


def test_min_pixels_and_errors():
    out = OracleDetector(CATS, min_pixels=1).detect(None, None, id_image())
    assert "cup" in [d.label for d in out]
    with pytest.raises(ValueError, match="instance_ids"):
        OracleDetector(CATS).detect(None, None, None)
    with pytest.raises(ValueError, match="instance_ids"):
        OracleDetector(CATS).detect(None, None, np.zeros(5))
    with pytest.raises(ValueError, match="DetectorConfig.name.*'groundingdino'"):
        make_detector(DetectorConfig("groundingdino"))
    assert isinstance(make_detector(DetectorConfig("oracle")), OracleDetector)
    assert isinstance(make_detector(), OracleDetector) and OracleDetector.reads_ids


def test_learned_detector_without_weights_names_the_file(tmp_path):
    pytest.importorskip("torch")
    with pytest.raises(ValueError, match=r"nowhere\.pt.*not found.*perception train"):
        make_detector(DetectorConfig("learned", weights=str(tmp_path / "nowhere.pt")))


@pytest.mark.skipif(
    torch is None or importlib.util.find_spec("miniworld") is None,
    reason="needs torch and MiniWorld",
)
def test_episode_with_learned_perception_and_no_id_pass():
    from t2nav.agent import AgentConfig, T2NavAgent, run_episode
    from t2nav.worlds.config import WorldConfig
    from t2nav.worlds.episodes import load_split
    from t2nav.worlds.minihouse import MiniHouseWorld

    seen = []

    class Spy:
        """The shipped learned detector, recording what it is given."""

        reads_ids = False

        def __init__(self):
            self.inner = make_detector(DetectorConfig("learned", threads=1))

        def detect(self, rgb, depth, instance_ids):
            seen.append(instance_ids)
            return self.inner.detect(rgb, depth, instance_ids)

    wc = WorldConfig(max_steps=12)
    episode = load_split(None, "ci").episodes[0]
    world = MiniHouseWorld(wc, render_ids=False)
    try:
        cfg = AgentConfig.ablation("baseline", perception_interval_steps=1)  # every frame
        agent = T2NavAgent(cfg, wc, detector=Spy())
        rec = run_episode(world, episode, agent, seed=0)
    finally:
        world.close()
    assert len(rec.actions) >= 1 and len(seen) >= len(rec.actions) + 1  # goal image + steps
    assert all(ids is None for ids in seen)
