"""Every shipped result file has its resolved configuration beside it, hashing to its lines."""

from __future__ import annotations

import importlib.util
import json

import pytest

from t2nav.core.paths import DATA_DIR
from t2nav.evaluation.runs.resolved import config_path, hash_of, read_resolved
from t2nav.perception.backends import backend_of, exporter_available
from t2nav.perception.components import NETWORK_DETECTORS

pytest.importorskip("yaml")

SHIPPED = sorted((DATA_DIR / "results").glob("*/*/*.jsonl"))


@pytest.mark.skipif(not SHIPPED, reason="no shipped result files in data/results")
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: "/".join(p.parts[-3:]))
def test_shipped_result_file_has_its_resolved_yaml(path):
    doc = read_resolved(config_path(path))
    with path.open(encoding="utf-8") as fh:
        first = json.loads(fh.readline())
    assert doc["config_hash"] == first["config_hash"]
    assert hash_of(doc) == first["config_hash"], f"{config_path(path)} does not hash to its lines"
    recorded = first["versions"].get("detector_backend", "torch")
    det = doc["agent"]["detector"]
    # "auto" in the YAML resolves here as it did for the run (ONNX Runtime where installed;
    # "none" for a detector without a network)
    here = backend_of(det["name"], det["backend"], NETWORK_DETECTORS)
    ort = importlib.util.find_spec("onnxruntime") is not None and exporter_available()
    if det["backend"] == "auto" and recorded == "onnxruntime" and not ort:
        pytest.skip("the run used ONNX Runtime, which 'auto' cannot pick here (not installed)")
    assert here == recorded
