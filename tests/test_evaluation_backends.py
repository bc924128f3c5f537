"""The inference backend: outside config_hash, recorded per line, pinned by provenance reruns."""

from __future__ import annotations

import pytest

from t2nav.agent import AgentConfig
from t2nav.evaluation.runs.lines import config_hash, inference_backends
from t2nav.evaluation.runs.provenance import recorded_backends
from t2nav.perception.backends import resolve_backend
from t2nav.worlds.config import WorldConfig


def test_the_backend_does_not_enter_config_hash_but_other_fields_do():
    wc = WorldConfig()
    base = AgentConfig.ablation("full")
    torch = base.with_values({"detector.backend": "torch", "encoder.backend": "torch"})
    assert config_hash(torch, wc) == config_hash(base, wc)
    moved = base.with_values({"navigator.verify_score": 0.5})
    assert config_hash(moved, wc) != config_hash(base, wc)


def test_lines_record_the_resolved_backends():
    cfg = AgentConfig().with_values({"detector.name": "learned", "detector.backend": "torch"})
    got = inference_backends(cfg)
    assert got == {"detector_backend": "torch", "encoder_backend": resolve_backend("auto")}
    oracle = inference_backends(AgentConfig().with_values({"encoder.name": "histogram"}))
    assert oracle == {"detector_backend": "none", "encoder_backend": "none"}
    clip = AgentConfig().with_values({"encoder.name": "openclip:ViT-B-32:x.pt"})
    assert inference_backends(clip)["encoder_backend"] == "torch"  # always torch


def test_reruns_use_the_recorded_backend_and_torch_for_older_lines():
    old = [{"versions": {"torch": "2"}}, {"versions": {}}]
    assert recorded_backends(old) == {"detector.backend": "torch", "encoder.backend": "torch"}
    new = [{"versions": {"detector_backend": "onnxruntime", "encoder_backend": "onnxruntime"}}]
    assert recorded_backends(new) == {
        "detector.backend": "onnxruntime",
        "encoder.backend": "onnxruntime",
    }
    none = [{"versions": {"detector_backend": "none", "encoder_backend": "onnxruntime"}}]
    assert recorded_backends(none) == {"encoder.backend": "onnxruntime"}
    with pytest.raises(ValueError, match="several detector backends"):
        recorded_backends(old + new)


def test_an_unknown_backend_is_refused_by_name():
    with pytest.raises(ValueError, match="DetectorConfig.backend must be one of"):
        AgentConfig().with_values({"detector.backend": "cuda"})
