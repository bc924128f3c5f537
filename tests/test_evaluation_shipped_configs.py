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


@pytest.mark.skipif(not SHIPPED, reason="no shipped result files in data/results")
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: "/".join(p.parts[-3:]))
def test_shipped_yaml_shows_the_values_that_ran(path):
    """Rule 2: the YAML names the verify threshold that ran (not None), the rule of its
    lines, and the rule-1 hash the lines were re-hashed from."""
    from t2nav.agent.config import VERIFY_SCORES
    from t2nav.agent.hashing import HASH_RULE

    doc = read_resolved(config_path(path))
    with path.open(encoding="utf-8") as fh:
        lines = [json.loads(raw) for raw in fh if raw.strip()]
    assert {ln["config_hash_rule"] for ln in lines} == {doc["config_hash_rule"]} == {HASH_RULE}
    verify = doc["agent"]["navigator"]["verify_score"]
    assert verify == VERIFY_SCORES[doc["perception"]], (path, verify)
    old = dict(doc, config_hash_rule=1)
    for key in ("config_hash_rule", "config_hash"):
        old.pop(key)
    old["agent"] = {**doc["agent"], "navigator": {**doc["agent"]["navigator"]}}
    old["agent"]["navigator"]["verify_score"] = None
    assert hash_of(old, rule=1) == doc["rehashed_from"]["config_hash"]
