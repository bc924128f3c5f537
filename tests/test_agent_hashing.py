"""config_hash covers what runs: every leaf of the resolved configuration, every resolution
table, and nothing that only restates a resolved default (t2nav.agent.hashing, rule 2)."""

from __future__ import annotations

import math

import pytest

from t2nav.agent import config as agent_config
from t2nav.agent.canonical import ACTS_ONLY_WITH, EXECUTION_FIELDS
from t2nav.agent.config import RESOLUTION_TABLES, VERIFY_SCORES, AgentConfig
from t2nav.agent.hashing import HASH_RULE, view_of, weights_identity
from t2nav.agent.rule2_leaves import RULE2_LEAVES
from t2nav.core import registry
from t2nav.core.overrides import apply_overrides, field_paths
from t2nav.evaluation.runs.job import config_value
from t2nav.evaluation.runs.lines import config_hash
from t2nav.perception.components import PERCEPTIONS
from t2nav.perception.config import DetectorConfig
from t2nav.worlds.config import WorldConfig

#: Words tried for a string leaf, beside every registered component name.
WORDS = (
    "off",
    "on",
    "none",
    "learned",
    "oracle",
    "window",
    "cumulative",
    "epsnet",
    "torch",
    "onnxruntime",
    "spin",
    "sample_goal",
    "per_event",
    "per_run",
)

#: Leaves no other value can be given today (one registered choice): they cannot change an
#: action, so nothing is asserted of them; a new leaf must not land here silently.
SINGLE_CHOICE: set[str] = set()

#: Leaves that act only under a switch (canonical.ACTS_ONLY_WITH): dotted key -> (switch, on).
ACTS = {(f"{s}." if s else "") + n: sw for (s, n), sw in ACTS_ONLY_WITH.items()}

EXECUTION = {f"{section}.{name}" for section, name in EXECUTION_FIELDS}


def _strings() -> list[str]:
    names = {e.name for e in registry.entries()}
    return list(WORDS) + sorted(names)


def _alternatives(value, key: str, tmp_path):
    """Candidate other values of the leaf ``key`` (first that its config accepts wins)."""
    if key == "detector.weights":
        other = tmp_path / "other_weights.pt"
        other.write_bytes(b"not the shipped weights")
        return [str(other)]
    if key == "navigator.verify_score":
        return [0.7]
    if key == "loops":
        return ["oracle"]
    if isinstance(value, bool):
        return [not value]
    if isinstance(value, int):
        return [value + 1, value + 2, max(1, value - 1)]
    if isinstance(value, float):
        if math.isinf(value):
            return [1.0]
        return [value * 1.5 + 0.1, value * 0.5, value + 0.01]
    if isinstance(value, str):
        return [s for s in _strings() if s != value]
    raise AssertionError(f"{key}: no way to perturb a {type(value).__name__} leaf")


def _perturbed(obj, key, tmp_path):
    value = config_value(obj, key)
    for alt in _alternatives(value, key, tmp_path):
        try:
            return apply_overrides(obj, {key: alt})
        except ValueError:
            continue
    return None


def _hash(agent, world=None, rule=HASH_RULE):
    return config_hash(agent, world if world is not None else WorldConfig(), rule=rule)


@pytest.mark.parametrize("perception", PERCEPTIONS)
def test_every_agent_leaf_changes_the_hash(perception, tmp_path):
    base = AgentConfig.ablation("full", detector=DetectorConfig(perception))
    unchanged, no_choice = [], []
    for key in field_paths(base):
        start = base  # a leaf that acts only under a switch is perturbed with it on
        if key in ACTS:
            start = apply_overrides(base, {ACTS[key][0]: ACTS[key][1]})
        other = _perturbed(start, key, tmp_path)
        if other is None:
            no_choice.append(key)
            continue
        changed = _hash(other) != _hash(start)
        if key in EXECUTION:
            assert not changed, f"{key}: an execution choice entered the hash"
        elif not changed:
            unchanged.append(key)
    assert unchanged == [], f"leaves that do not change config_hash: {unchanged}"
    assert set(no_choice) <= SINGLE_CHOICE, f"leaves with no other value: {no_choice}"


def test_every_world_leaf_changes_the_hash(tmp_path):
    agent, world = AgentConfig(), WorldConfig()
    h0 = _hash(agent, world)
    for key in field_paths(world):
        other = _perturbed(world, key, tmp_path)
        assert other is not None, key
        assert _hash(agent, other) != h0, key


@pytest.mark.parametrize("perception", PERCEPTIONS)
def test_an_override_equal_to_the_resolved_default_keeps_the_hash(perception):
    base = AgentConfig.ablation("full", detector=DetectorConfig(perception))
    same = base.with_values(
        {
            "navigator.verify_score": VERIFY_SCORES[perception],
            "loops": base.loop_mode(),
            "detector.backend": "onnxruntime",
            "encoder.backend": "torch",
        }
    )
    assert _hash(same) == _hash(base)
    assert _hash(base.resolved()) == _hash(base)


def test_explicit_shipped_weights_hash_as_the_default():
    pytest.importorskip("torch")
    default = DetectorConfig("learned")
    explicit = DetectorConfig("learned", weights=str(default.learned_weights()))
    assert weights_identity(explicit) == weights_identity(default) is not None
    assert _hash(AgentConfig(detector=explicit)) == _hash(AgentConfig(detector=default))


@pytest.mark.parametrize("key", sorted(RESOLUTION_TABLES), ids=lambda k: ".".join(k))
@pytest.mark.parametrize("rule", [HASH_RULE, 1])
def test_every_entry_of_a_resolution_table_is_hashed(key, rule, monkeypatch):
    """Rule 2 covers each per-perception value; rule 1 (benchmark v3's shipped lines) did not:
    this test fails for it, which is the hole issue 25 names."""
    table, (section, name) = RESOLUTION_TABLES[key]
    for entry in sorted(table):
        agent = AgentConfig().with_values({f"{section}.{name}": entry})
        before = _hash(agent, rule=rule)
        monkeypatch.setitem(table, entry, table[entry] + 0.1)
        after = _hash(agent, rule=rule)
        monkeypatch.undo()
        if rule == 1:
            assert before == after  # the hole: rule 1 hashed verify_score = None
        else:
            assert before != after, (key, entry)


def test_the_resolution_tables_are_the_agents():
    assert RESOLUTION_TABLES[("navigator", "verify_score")][0] is agent_config.VERIFY_SCORES
    assert AgentConfig().resolved().navigator.verify_score == VERIFY_SCORES["oracle"]


def test_unknown_rule_is_refused():
    with pytest.raises(ValueError, match="config_hash_rule is 7"):
        view_of(AgentConfig(), 7)


def test_a_leaf_added_after_rule_2_enters_only_where_it_differs(monkeypatch):
    """Simulate a field added later by leaving one out of the rule's leaves: at its default
    (the behaviour before it) the hash is the one the configuration had without it."""
    from t2nav.agent import hashing

    key = "navigator.blacklist_steps"
    view = hashing.resolved_view(AgentConfig())
    monkeypatch.setattr(hashing, "RULE2_LEAVES", tuple(k for k in RULE2_LEAVES if k != key))
    later = hashing.resolved_view(AgentConfig())
    assert key in view and key not in later
    assert later == {k: v for k, v in view.items() if k != key}
    other = AgentConfig().with_values({key: 7})
    assert hashing.resolved_view(other)[key] == 7


def test_rule_2_leaves_are_todays_leaves_or_registered_later():
    """Every leaf of rule 2 still exists (none renamed away silently)."""
    leaves = set(field_paths(AgentConfig()))
    assert set(RULE2_LEAVES) <= leaves, set(RULE2_LEAVES) - leaves


@pytest.mark.parametrize("key", sorted(ACTS))
def test_a_switched_leaf_leaves_the_hash_while_its_switch_is_off(key, tmp_path):
    """``loops_oracle_fires`` changes nothing without the loops oracle: neither value enters
    the hash of ``full`` or ``baseline``; with the oracle on, only the value before it
    (``per_run``, benchmark v3's) leaves the hash unchanged (issue 27)."""
    from t2nav.agent.canonical import BEFORE

    section, _, name = key.rpartition(".")
    before = BEFORE[(section or None, name)]
    for ablation in ("full", "baseline"):
        base = AgentConfig.ablation(ablation)
        other = _perturbed(base, key, tmp_path)
        assert other is not None and _hash(other) == _hash(base), (ablation, key)
        assert key not in view_of(base) and key not in view_of(other)
        on = AgentConfig.ablation(ablation + "+loops_oracle")
        assert view_of(on)[key] != before
        old = on.with_values({key: before})
        assert key not in view_of(old) and key not in view_of(old, 1)
