"""Each box's config: one home per default, the composed AgentConfig, the shipped hashes."""

from __future__ import annotations

import dataclasses
import hashlib
import inspect
import json
import math
from pathlib import Path

import pytest

from t2nav.agent.canonical import EXECUTION_FIELDS, FLAT_FIELDS
from t2nav.agent.config import ABLATIONS, SECTIONS, VERIFY_SCORES, AgentConfig
from t2nav.core import registry
from t2nav.graphs import matching, scores
from t2nav.graphs.config import MatchingConfig
from t2nav.mapping.config import MapConfig
from t2nav.mapping.occupancy import OccupancyMap
from t2nav.memory.config import TeRMConfig
from t2nav.navigation.config import NavigatorConfig
from t2nav.navigation.planner import Planner
from t2nav.perception.components import PERCEPTIONS
from t2nav.perception.config import DetectorConfig, EncoderConfig
from t2nav.perception.detectors import OracleDetector, make_detector
from t2nav.topology import revisits
from t2nav.topology.config import TSLCConfig

SHIPPED = Path(__file__).parent / "data" / "shipped_agent_configs.json"

CONFIGS = (
    DetectorConfig,
    EncoderConfig,
    MapConfig,
    MatchingConfig,
    NavigatorConfig,
    TeRMConfig,
    TSLCConfig,
)

#: (function, parameter) -> (config class, field): every default a function keeps for a
#: value a config owns.
DEFAULTS = {
    (scores.feature_score, "cos_lo"): (MatchingConfig, "cos_lo"),
    (scores.feature_score, "cos_hi"): (MatchingConfig, "cos_hi"),
    (scores.feature_score, "w_colour"): (MatchingConfig, "w_colour"),
    (scores.feature_score, "colour_lo"): (MatchingConfig, "colour_lo"),
    (scores.feature_score, "colour_hi"): (MatchingConfig, "colour_hi"),
    (scores.context_agreement, "radius_m"): (MatchingConfig, "context_radius_m"),
    (Planner, "cell_m"): (MapConfig, "cell_m"),
    (Planner, "plan_factor"): (NavigatorConfig, "plan_factor"),
    (Planner, "inflate_m"): (NavigatorConfig, "inflate_m"),
    (OccupancyMap, "cell_m"): (MapConfig, "cell_m"),
    (OccupancyMap, "size_m"): (MapConfig, "size_m"),
    (revisits.decision_labels, "window"): (TSLCConfig, "interval_steps"),
}


def _default(cls, name):
    return {f.name: f.default for f in dataclasses.fields(cls)}[name]


def _signature_default(fn, name):
    return inspect.signature(fn).parameters[name].default


@pytest.mark.parametrize("key", list(DEFAULTS), ids=lambda k: f"{k[0].__name__}.{k[1]}")
def test_function_defaults_are_the_configs(key):
    fn, param = key
    cls, name = DEFAULTS[key]
    assert _signature_default(fn, param) == _default(cls, name), (fn, param, cls, name)


def test_no_function_keeps_its_own_copy_of_a_config_default():
    """Every parameter named like a config field, with a default, has the config's default."""
    owned: dict[str, set] = {}
    for cls in CONFIGS:
        for f in dataclasses.fields(cls):
            if f.default is not dataclasses.MISSING and f.default is not None:
                owned.setdefault(f.name, set()).add(f.default)
    modules = [scores, matching]
    import t2nav.mapping.frontiers as frontiers
    import t2nav.navigation.driving as driving
    import t2nav.navigation.exploration as exploration
    import t2nav.navigation.navigator as navigator
    import t2nav.navigation.planner as planner
    import t2nav.navigation.verification as verification

    modules += [frontiers, driving, exploration, navigator, planner, verification]
    bad = []
    for mod in modules:
        for _, obj in inspect.getmembers(
            mod, lambda o: inspect.isfunction(o) or inspect.isclass(o)
        ):
            if getattr(obj, "__module__", None) != mod.__name__:
                continue
            for p in inspect.signature(obj).parameters.values():
                if p.name in owned and p.default is not inspect.Parameter.empty:
                    if p.default not in owned[p.name]:
                        bad.append(f"{mod.__name__}.{obj.__name__}({p.name}={p.default!r})")
    assert not bad, f"defaults that disagree with the configs: {bad}"


def test_match_and_scores_take_the_matching_config():
    for fn in (matching.match, scores.candidate_scores):
        params = inspect.signature(fn).parameters
        assert "config" in params and "full_score" not in params and "w_feature" not in params


def test_the_old_decision_window_constant_is_gone():
    assert not hasattr(revisits, "DECISION_WINDOW_STEPS")
    assert AgentConfig().tslc.interval_steps == TSLCConfig.interval_steps


def test_agent_config_composes_the_boxes():
    cfg = AgentConfig()
    for name, cls in SECTIONS.items():
        assert isinstance(getattr(cfg, name), cls)
    with pytest.raises(ValueError, match="navigator"):
        AgentConfig(navigator=MatchingConfig())
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.navigator.approach_score = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("name", ABLATIONS)
def test_ablations_differ_only_by_the_switches(name):
    cfg = AgentConfig.ablation(name)
    assert (cfg.use_term, cfg.use_tslc) == (name in ("term", "full"), name in ("tslc", "full"))
    assert dataclasses.replace(cfg, use_term=True, use_tslc=True) == AgentConfig()


def test_with_values_sets_dotted_fields():
    cfg = AgentConfig().with_values({"navigator.verify_score": 0.7, "detector.name": "learned"})
    assert cfg.navigator.verify_score == 0.7 and cfg.detector.name == "learned"
    assert cfg.verify_threshold() == 0.7
    assert AgentConfig().with_values({"use_term": False}).use_term is False
    with pytest.raises(ValueError, match="navigator.verify"):
        AgentConfig().with_values({"navigator.verify": 0.7})
    with pytest.raises(ValueError, match="nowhere"):
        AgentConfig().with_values({"nowhere.x": 1})
    with pytest.raises(ValueError, match="learned"):
        AgentConfig().with_values({"detector.name": "groundingdino"})


def test_verify_threshold_per_perception():
    assert set(VERIFY_SCORES) == set(PERCEPTIONS)
    for p in PERCEPTIONS:
        cfg = AgentConfig(detector=DetectorConfig(p))
        assert cfg.verify_threshold() == VERIFY_SCORES[p]
        assert cfg.navigator_config().verify_score == VERIFY_SCORES[p]
    inf = AgentConfig(navigator=NavigatorConfig(verify_score=math.inf))
    assert inf.verify_threshold() == math.inf


def test_perceptions_are_the_registered_detectors():
    assert set(PERCEPTIONS) == set(registry.names("detector")) == {"oracle", "learned"}
    assert PERCEPTIONS[0] == "oracle"
    with pytest.raises(ValueError, match="groundingdino"):
        DetectorConfig("groundingdino")
    det = make_detector(DetectorConfig("oracle"))
    assert isinstance(det, OracleDetector) and det.reads_ids is True


def test_registry_lists_the_components():
    assert {"efficientnet-lite0", "openclip", "histogram"} <= set(registry.names("encoder"))
    responses = ("authors", "blacklist", "redirect", "visited_cost")
    assert registry.names("loop_response") == responses
    assert registry.names("explorer") == ("kit", "unigoal")
    assert EncoderConfig("openclip:ViT-B-32:x.pt").kind == "openclip"
    with pytest.raises(ValueError, match="loop_response"):
        NavigatorConfig(loop_response="teleport")
    with pytest.raises(ValueError, match="explorer"):
        NavigatorConfig(explorer="random")


# ---------------------------------------------------------------------------- shipped hashes
def _old_hash(*canonical) -> str:
    """The shipped runs' ``config_hash`` on canonical dicts, computed as
    ``t2nav.evaluation.results.config_hash`` did at 91b2aaf (now ``t2nav.evaluation.runs.lines``).
    """
    text = json.dumps(list(canonical), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _shipped():
    return json.loads(SHIPPED.read_text())


def test_the_fixture_reproduces_the_v2_hashes():
    """The fixture's views hash to the config_hash of benchmark v2's shipped lines (retired
    with benchmark v3; they remain in the history at aa789b4, data/results/embedded_val)."""
    doc = _shipped()
    assert len(doc["agents"]) == 8
    for key, agent in doc["agents"].items():
        assert _old_hash(agent, doc["world"]) == doc["hashes"][key], key


#: The values benchmark v2's shipped runs used where issue 19's calibration moved them (the
#: values came from the train calibration of 2026-12-17, see the git history of
#: t2nav/agent/config.py), re-identification off, and turning in place without a frontier.
V2_BEHAVIOUR = {
    "matching.reid": "off",
    "navigator.no_frontier": "spin",
    "navigator.approach_score": 0.3,
    "navigator.final_guess_frac": 0.8,
    "tslc.min_features": 1,
    "tslc.exclude_recent_signatures": 6,
}


@pytest.mark.parametrize("perception", ["oracle", "learned"])
@pytest.mark.parametrize("name", ABLATIONS)
def test_canonical_view_keeps_the_v2_hash_with_the_v2_behaviour(name, perception):
    """Benchmark v2's runs (the fixture): with v2's values (:data:`V2_BEHAVIOUR`) their views
    and hashes come back exactly; with today's defaults the hash differs. (The view keeps
    ``verify_score = None``: rule 1 did not hash the per-perception thresholds; rule 2 does,
    tests/test_agent_hashing.py.)"""
    doc = _shipped()
    key = f"{perception}/{name}"
    det = DetectorConfig(perception)
    new = AgentConfig.ablation(name, detector=det)
    assert _old_hash(new.canonical_view(rule=1), doc["world"]) != doc["hashes"][key]
    cfg = AgentConfig.ablation(name, detector=det).with_values(V2_BEHAVIOUR)
    view = cfg.canonical_view(rule=1)
    assert view == doc["agents"][key]
    assert _old_hash(view, doc["world"]) == doc["hashes"][key]


#: NavigatorConfig fields of issue 27 (explorers, the kit's switches, the loop responses).
ISSUE_27 = tuple(
    f.name
    for f in dataclasses.fields(NavigatorConfig)
    if f.name == "explorer"
    or f.name.startswith(("kit_", "unigoal_", "visited_", "redirect_", "authors_"))
)


def test_canonical_view_covers_every_field_once():
    covered = set(FLAT_FIELDS.values())
    assert len(covered) == len(FLAT_FIELDS)
    for f in dataclasses.fields(AgentConfig):
        value = getattr(AgentConfig(), f.name)
        if f.name in ("term", "tslc"):
            continue
        if dataclasses.is_dataclass(value):
            for g in dataclasses.fields(value):
                new = (f.name, g.name) not in covered | set(EXECUTION_FIELDS)
                later = (
                    "loop_response",
                    "reid",
                    "w_reid",
                    "reid_lo",
                    "reid_hi",
                    "no_frontier",
                ) + ISSUE_27
                assert not new or g.name in later, (f.name, g.name)
        else:  # switches and oracle axes added later enter the view only when set
            assert (
                (None, f.name) in covered or f.name in ADDED_SWITCHES or f.name in ORACLE_FIELDS
            ), f.name


#: Top-level AgentConfig fields added after the shipped runs, with a non-default value: they
#: enter the canonical view only when they differ from their default.
ADDED_SWITCHES = {"final_guess": "off"}


@pytest.mark.parametrize("name", sorted(ADDED_SWITCHES))
def test_an_added_switch_enters_the_view_only_when_set(name):
    assert name not in AgentConfig().canonical_view(rule=1)
    view = AgentConfig().with_values({name: ADDED_SWITCHES[name]}).canonical_view(rule=1)
    assert view[name] == ADDED_SWITCHES[name]


ORACLE_FIELDS = ("recognition", "loops", "recognition_iou", "loops_oracle_fires")


def test_the_oracle_axes_enter_the_view_only_when_set():
    base = AgentConfig.ablation("full")
    assert not set(ORACLE_FIELDS) & set(base.canonical_view(rule=1))
    view = AgentConfig.ablation("full+rec_oracle+loops_oracle").canonical_view(rule=1)
    assert (view["recognition"], view["loops"]) == ("oracle", "oracle")
    assert AgentConfig(recognition_iou=0.7).canonical_view(rule=1)["recognition_iou"] == 0.7


def test_a_new_field_enters_the_view_only_when_it_differs():
    base = AgentConfig().canonical_view(rule=1)
    assert "navigator.loop_response" not in base
    assert (
        AgentConfig(navigator=NavigatorConfig(inflate_m=0.18)).canonical_view(rule=1)["inflate_m"]
        == 0.18
    )
    other = dataclasses.replace(AgentConfig(), navigator=NavigatorConfig(loop_response="blacklist"))
    assert other.canonical_view(rule=1) == base


def test_registered_targets_live_in_their_owners_package_and_resolve():
    import importlib.util

    for entry in registry.entries():
        if entry.kind not in ("detector", "encoder", "loop_response", "explorer"):
            continue
        owner_pkg = entry.owner.rsplit(".", 1)[0]
        assert entry.module.startswith(owner_pkg + "."), entry
        if entry.name == "learned" and importlib.util.find_spec("torch") is None:
            continue
        assert callable(registry.lookup(entry.kind, entry.name)), entry


def test_navigator_needs_a_resolved_verify_score():
    from t2nav.navigation.navigator import Navigator

    with pytest.raises(ValueError, match="verify_score is None"):
        Navigator(NavigatorConfig(), MatchingConfig(), Planner(), None, None, None, None, 10)
    assert AgentConfig().navigator_config().verify_score == VERIFY_SCORES["oracle"]
