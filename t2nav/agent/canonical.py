"""The canonical form of an :class:`~t2nav.agent.config.AgentConfig`: what ``config_hash`` hashes.

The shipped results (``data/results``) carry the hash of the agent configuration as it was
before the boxes' configs were nested: one flat dict of the old field names, with ``term``
and ``tslc`` nested. :func:`canonical_view` rebuilds exactly that dict from the nested
configs (:data:`FLAT_FIELDS` maps each old name to its new home), so every shipped
configuration keeps its hash and the shipped results pass provenance unchanged.

A field added after the shipped runs enters the view, as ``"<section>.<field>"``, only when
its value differs from the behaviour that existed before it: its default, or, for a field
whose default changed the behaviour (:data:`BEFORE`), the value that reproduces the old
behaviour. So adding a field never changes the hash of a configuration that does not use it,
and a new default that changes what the agent does changes the hash. Fields that act only
through a switch (:data:`SWITCHED`) leave the view while the switch is off. ``loops`` enters
only as ``"oracle"``: ``"tslc"`` and ``"off"`` say what ``use_tslc`` already says
(:meth:`~t2nav.agent.config.AgentConfig.loop_mode`).

Introduced in notebook 06.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from t2nav.agent.rule2_leaves import RULE2_LEAVES

__all__ = [
    "ACTS_ONLY_WITH",
    "BEFORE",
    "EXECUTION_FIELDS",
    "FLAT_FIELDS",
    "SWITCHED",
    "before_value",
    "canonical_view",
    "missing_as_before",
    "inert",
]

#: Old flat ``AgentConfig`` field -> (section, field) of the nested configs (section None:
#: a field of AgentConfig itself), in the old field order.
FLAT_FIELDS = {
    "use_term": (None, "use_term"),
    "use_tslc": (None, "use_tslc"),
    "map_cell_m": ("map", "cell_m"),
    "map_size_m": ("map", "size_m"),
    "encoder": ("encoder", "name"),
    "perception": ("detector", "name"),
    "detector_weights": ("detector", "weights"),
    "detector_threads": ("detector", "threads"),
    "perception_interval_steps": (None, "perception_interval_steps"),
    "inflate_m": ("navigator", "inflate_m"),
    "plan_factor": ("navigator", "plan_factor"),
    "init_spin": ("navigator", "init_spin"),
    "replan_interval_steps": ("navigator", "replan_interval_steps"),
    "frontier_interval_steps": ("navigator", "frontier_interval_steps"),
    "frontier_min_cells": ("navigator", "frontier_min_cells"),
    "w_feature": ("matching", "w_feature"),
    "cos_lo": ("matching", "cos_lo"),
    "cos_hi": ("matching", "cos_hi"),
    "w_colour": ("matching", "w_colour"),
    "colour_lo": ("matching", "colour_lo"),
    "colour_hi": ("matching", "colour_hi"),
    "context_radius_m": ("matching", "context_radius_m"),
    "full_score": ("matching", "full_score"),
    "approach_score": ("navigator", "approach_score"),
    "verify_score": ("navigator", "verify_score"),
    "verify_max_turns": ("navigator", "verify_max_turns"),
    "switch_margin": ("navigator", "switch_margin"),
    "stop_distance_m": ("navigator", "stop_distance_m"),
    "approach_budget_steps": ("navigator", "approach_budget_steps"),
    "final_guess_frac": ("navigator", "final_guess_frac"),
    "blacklist_radius_m": ("navigator", "blacklist_radius_m"),
    "blacklist_steps": ("navigator", "blacklist_steps"),
}

#: Execution choices left out of the view: the inference backend changes results only in the
#: last floating-point bits (no action changed on 72 ci and train episodes), like the library
#: versions, and each run's provenance records it instead.
EXECUTION_FIELDS = (("detector", "backend"), ("encoder", "backend"))

#: Later fields whose default is not the behaviour before them: (section, field) -> the value
#: that reproduces that behaviour (the re-identification score of issue 19 is on by default;
#: issue 25's fallback when no frontier is reachable replaced turning in place).
BEFORE = {
    ("matching", "reid"): "off",
    ("matching", "w_reid"): 0.0,
    ("matching", "reid_lo"): 0.0,
    ("matching", "reid_hi"): 1.0,
    ("navigator", "no_frontier"): "spin",
    (None, "loops_oracle_fires"): "per_run",  # issue 27: the loops oracle fires per event
}

#: Later fields that act only while another (dotted, resolved) field has one value:
#: (section, field) -> (dotted switch, the value under which it acts). Under any other value
#: they change nothing, and leave the view of both rules.
ACTS_ONLY_WITH = {(None, "loops_oracle_fires"): ("loops", "oracle")}


def inert(config, section: str | None, name: str) -> bool:
    """Whether the later field ``section.name`` changes nothing in ``config`` (its switch of
    :data:`ACTS_ONLY_WITH` has another value).

    Introduced in notebook 06.
    """
    switch = ACTS_ONLY_WITH.get((section, name))
    if switch is None:
        return False
    holder = config
    for part in switch[0].split("."):
        holder = getattr(holder, part)
    return holder != switch[1]


#: Later fields that act only through a switch: (section, field) -> (switch field, its off
#: value); with the switch off they leave the view (they change nothing then).
SWITCHED = {
    ("matching", "w_reid"): ("reid", "off"),
    ("matching", "reid_lo"): ("reid", "off"),
    ("matching", "reid_hi"): ("reid", "off"),
}

#: Sections kept whole in the view (as the old configuration nested them).
WHOLE = ("term", "tslc")

#: The leaves benchmark v3 ran with (rule 2 was defined on them): a field of a whole section
#: outside them came later and enters as ``"<section>.<field>"`` only where it differs from
#: :func:`before_value`, so every earlier view stays.
V3_LEAVES = frozenset(RULE2_LEAVES)


def _plain(obj: Any) -> Any:
    """A dataclass as ``{"__class__": name, field: value, ...}``, recursively (JSON types)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = {"__class__": type(obj).__name__}
        for f in dataclasses.fields(obj):
            out[f.name] = _plain(getattr(obj, f.name))
        return out
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if hasattr(obj, "item") and callable(obj.item):  # numpy scalar
        return obj.item()
    return obj


def _default(f: dataclasses.Field) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def before_value(section: str | None, f: dataclasses.Field) -> Any:
    """The value of field ``f`` (of ``section``; None: of AgentConfig itself) that reproduces
    the behaviour before it existed: its :data:`BEFORE` entry, else its default.

    Introduced in notebook 06.
    """
    return BEFORE.get((section, f.name), _default(f))


def canonical_view(config) -> dict[str, Any]:
    """The canonical dict of an ``AgentConfig``: the old flat fields, ``term``, ``tslc``, and
    any later field that differs from its default.

    Parameters
    ----------
    config : t2nav.agent.config.AgentConfig

    Returns
    -------
    dict of JSON types: ``{"__class__": "AgentConfig", "use_term": ..., "map_cell_m": ...,
    "term": {"__class__": "TeRMConfig", ...}, "tslc": {...}}``

    Introduced in notebook 06.
    """
    out: dict[str, Any] = {"__class__": type(config).__name__}
    mapped = {v for v in FLAT_FIELDS.values()}
    for old, (section, name) in FLAT_FIELDS.items():
        holder = config if section is None else getattr(config, section)
        out[old] = _plain(getattr(holder, name))
    for section in WHOLE:
        value = getattr(config, section)
        out[section] = _plain(value)
        for g in dataclasses.fields(value):  # fields added since v3 leave the nested dict
            if f"{section}.{g.name}" in V3_LEAVES:
                continue
            del out[section][g.name]
            if getattr(value, g.name) != before_value(section, g):
                out[f"{section}.{g.name}"] = _plain(getattr(value, g.name))
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        if f.name in WHOLE or (None, f.name) in mapped:
            continue
        if dataclasses.is_dataclass(value):
            for g in dataclasses.fields(value):
                if (f.name, g.name) in mapped or (f.name, g.name) in EXECUTION_FIELDS:
                    continue
                before = before_value(f.name, g)
                switch = SWITCHED.get((f.name, g.name))
                if switch is not None and getattr(value, switch[0]) == switch[1]:
                    continue
                if getattr(value, g.name) != before:
                    out[f"{f.name}.{g.name}"] = _plain(getattr(value, g.name))
        elif f.name == "loops":
            if value == "oracle":
                out[f.name] = value
        elif inert(config, None, f.name):
            continue
        elif value != before_value(None, f):
            out[f.name] = _plain(value)
    return out


def missing_as_before(agent: dict[str, Any]) -> dict[str, Any]:
    """A nested agent configuration (``to_dict`` form) with every :data:`BEFORE` field it
    lacks set to its old-behaviour value.

    A resolved ``<name>.config.yaml`` lists every field that existed when it was written; a
    field it lacks came later, so the run behaved as that field's :data:`BEFORE` value (e.g.
    ``navigator.no_frontier = "spin"`` for the v3 runs). A top-level field (section None) is
    filled only in a configuration that names sections (a resolved file, not a few overrides).
    Returns a new dict; ``agent`` is not changed.

    Introduced in notebook 06.
    """
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in agent.items()}
    whole = any(isinstance(v, dict) for v in out.values())
    for (section, name), value in BEFORE.items():
        if section is None:
            if whole and name not in out:
                out[name] = value
        elif isinstance(out.get(section), dict) and name not in out[section]:
            out[section][name] = value
    return out
