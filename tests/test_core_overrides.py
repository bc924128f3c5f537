"""Dotted ``--set`` overrides of nested frozen dataclasses, their plain form and YAML dump."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Optional

import pytest

from t2nav.agent.config import AgentConfig
from t2nav.core.overrides import (
    apply_overrides,
    dump_yaml,
    field_paths,
    from_dict,
    parse_assignments,
    parse_value,
    to_dict,
)
from t2nav.evaluation.runs.lines import config_hash
from t2nav.worlds.config import WorldConfig


@dataclass(frozen=True)
class Leaf:
    radius_m: float = 0.5
    steps: int = 3
    on: bool = True
    name: str = "a"
    limit_m: float | None = None
    sizes: tuple[int, ...] = (1, 2)
    pair: tuple[float, float] = (0.0, 1.0)
    legacy: Optional[int] = None  # noqa: UP045 (the typing spelling parses too)

    def __post_init__(self) -> None:
        if self.steps < 0:
            raise ValueError(f"Leaf.steps must be >= 0, got {self.steps}")


@dataclass(frozen=True)
class Middle:
    leaf: Leaf = field(default_factory=Leaf)
    weight: float = 1.0


@dataclass(frozen=True)
class Root:
    middle: Middle = field(default_factory=Middle)
    other: Leaf = field(default_factory=lambda: Leaf(name="b"))
    label: str = "root"


def test_values_parse_by_the_fields_type():
    got = apply_overrides(
        Root(),
        parse_assignments(
            [
                "middle.leaf.radius_m=0.25",
                "middle.leaf.steps=7",
                "middle.leaf.on=false",
                "middle.leaf.name='x y'",
                "middle.leaf.limit_m=inf",
                "middle.leaf.sizes=3,4,5",
                "middle.leaf.pair=(2, 3.5)",
                "middle.leaf.legacy=none",
                "middle.weight=2",
                "other.limit_m=1e-3",
                "label=r2",
            ]
        ),
    )
    leaf = got.middle.leaf
    assert (leaf.radius_m, leaf.steps, leaf.on, leaf.name) == (0.25, 7, False, "x y")
    assert math.isinf(leaf.limit_m) and leaf.sizes == (3, 4, 5) and leaf.pair == (2.0, 3.5)
    assert leaf.legacy is None and got.middle.weight == 2.0 and isinstance(got.middle.weight, float)
    assert got.other.limit_m == 0.001 and got.other.name == "b" and got.label == "r2"
    assert Root().middle.leaf.radius_m == 0.5  # frozen: a copy, the default untouched
    assert apply_overrides(Root(), {}) == Root()


def test_unknown_keys_and_bad_values_name_key_value_and_valid_keys():
    with pytest.raises(
        ValueError, match=r"middle\.leaf\.radius=1.*unknown key.*middle\.leaf\.steps"
    ):
        apply_overrides(Root(), {"middle.leaf.radius": "1"})
    with pytest.raises(ValueError, match=r"nope.*unknown key.*label"):
        apply_overrides(Root(), {"nope": "1"})
    with pytest.raises(ValueError, match=r"label\.x.*unknown key"):
        apply_overrides(Root(), {"label.x": "1"})
    with pytest.raises(ValueError, match=r"middle\.leaf\.steps=1\.5: '1\.5' is not a int"):
        apply_overrides(Root(), {"middle.leaf.steps": "1.5"})
    with pytest.raises(ValueError, match=r"middle\.leaf\.on=maybe"):
        apply_overrides(Root(), {"middle.leaf.on": "maybe"})
    with pytest.raises(ValueError, match=r"middle\.leaf\.pair=1:"):
        apply_overrides(Root(), {"middle.leaf.pair": "1"})
    with pytest.raises(ValueError, match=r"middle=3: middle is a group.*middle\.weight"):
        apply_overrides(Root(), {"middle": "3"})
    with pytest.raises(ValueError, match="Leaf.steps must be >= 0"):  # the config's own check
        apply_overrides(Root(), {"middle.leaf.steps": "-1"})
    with pytest.raises(ValueError, match="expected key.path=value"):
        parse_assignments(["middle.weight"])
    with pytest.raises(ValueError, match="not a float"):
        parse_value("float", "abc")


def test_plain_form_and_yaml_round_trip():
    yaml = pytest.importorskip("yaml")
    root = apply_overrides(Root(), {"middle.leaf.limit_m": "inf", "other.limit_m": "1e-5"})
    plain = to_dict(root)
    assert plain["middle"]["leaf"]["sizes"] == [1, 2]
    assert field_paths(root)[:2] == ["middle.leaf.radius_m", "middle.leaf.steps"]
    text = dump_yaml(plain)
    assert "  leaf:\n    radius_m: 0.5\n" in text and "limit_m: 1.0e-05" in text
    assert yaml.safe_load(text) == plain
    assert from_dict(Root(), yaml.safe_load(text)) == root


def test_agent_config_overrides_and_its_hash_through_the_plain_form():
    cfg = apply_overrides(
        AgentConfig.ablation("full"),
        parse_assignments(
            ["navigator.verify_score=0.7", "tslc.theta_w=3", "detector.weights=w.pt"]
        ),
    )
    assert cfg.navigator.verify_score == 0.7
    assert cfg.tslc.theta_w == 3.0 and cfg.detector.weights == "w.pt"
    assert cfg.use_term and cfg.term == AgentConfig().term
    with pytest.raises(
        ValueError, match=r"--set verify_scor=0\.7: unknown key; valid keys.*verify_score"
    ):
        apply_overrides(cfg, {"verify_scor": "0.7"})
    with pytest.raises(ValueError, match="DetectorConfig.name must be one of"):
        apply_overrides(cfg, {"detector.name": "sonar"})
    assert apply_overrides(cfg, {"navigator.verify_score": "none"}).navigator.verify_score is None
    yaml = pytest.importorskip("yaml")
    back = from_dict(AgentConfig(), yaml.safe_load(dump_yaml(to_dict(cfg))))
    assert back == cfg and config_hash(back, WorldConfig()) == config_hash(cfg, WorldConfig())


@dataclass(frozen=True)
class Flat:
    a_m: float = 1.0
    b: int = 2


@dataclass(frozen=True)
class Regrouped:
    """The same values as :class:`Flat`, nested, hashing as the flat form did."""

    inner: Flat = field(default_factory=Flat)

    def canonical_view(self, rule: int = 2) -> dict:  # the view of each hash rule (one here)
        return {"a_m": self.inner.a_m, "b": self.inner.b}


def test_canonical_view_replaces_the_fields_in_the_hash():
    renamed = dataclasses.make_dataclass("Regrouped", [("a_m", float, 1.0), ("b", int, 2)])
    assert config_hash(Regrouped()) == config_hash(renamed())  # class name + the view's values
    assert config_hash(Regrouped()) != config_hash(renamed(b=3))
    plain = dataclasses.make_dataclass("Regrouped", [("inner", Flat, field(default_factory=Flat))])
    assert config_hash(plain()) != config_hash(Regrouped())  # without the view: nested fields
