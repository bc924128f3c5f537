"""The component registry: registration, lazy lookup and clear errors."""

from __future__ import annotations

import pytest

from t2nav.core import registry


@pytest.fixture
def clean_kind(monkeypatch):
    """An empty ``encoder`` table for the test, restored afterwards."""
    monkeypatch.setitem(registry._ENTRIES, "encoder", {})
    return "encoder"


def test_lookup_imports_the_target_lazily(clean_kind):
    registry.register(clean_kind, "json-dumps", "json:dumps", owner=__name__)
    assert registry.names(clean_kind) == ("json-dumps",)
    import json

    assert registry.lookup(clean_kind, "json-dumps") is json.dumps
    mine = [e for e in registry.entries() if e.kind == clean_kind]
    assert [(e.name, e.module, e.owner) for e in mine] == [("json-dumps", "json", __name__)]


def test_same_registration_twice_is_fine_a_different_target_is_not(clean_kind):
    registry.register(clean_kind, "x", "json:dumps", owner=__name__)
    registry.register(clean_kind, "x", "json:dumps", owner=__name__)
    with pytest.raises(ValueError, match="registered twice"):
        registry.register(clean_kind, "x", "json:loads", owner=__name__)


@pytest.mark.parametrize("target", ["json", "json:", ":dumps", "json.dumps"])
def test_malformed_targets_are_refused(clean_kind, target):
    with pytest.raises(ValueError, match="expected 'module:attr'"):
        registry.register(clean_kind, "bad", target, owner=__name__)


def test_unknown_names_and_kinds_list_what_exists(clean_kind):
    registry.register(clean_kind, "a", "json:dumps", owner=__name__)
    with pytest.raises(ValueError, match=r"expected one of \('a',\)"):
        registry.lookup(clean_kind, "b")
    with pytest.raises(ValueError, match="registry kind 'nope' is unknown"):
        registry.register("nope", "a", "json:dumps", owner=__name__)


def test_a_target_whose_dependency_is_missing_names_it(clean_kind):
    registry.register(clean_kind, "ghost", "t2nav_no_such_module:build", owner=__name__)
    with pytest.raises(ValueError, match="encoder 'ghost'.*cannot be loaded here.*t2nav_no_such"):
        registry.lookup(clean_kind, "ghost")
