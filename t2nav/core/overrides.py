"""Dotted overrides of frozen dataclass configs, their plain-dict form and a YAML dump.

``t2nav evaluate``, ``reproduce`` and ``calibrate`` take ``--set key.path=value``
(repeatable): :func:`parse_assignments` splits the texts, :func:`apply_overrides` returns a
copy of the configuration with each named field replaced (``dataclasses.replace``, nested
dataclasses rebuilt level by level, so every ``__post_init__`` check runs again). A value is
parsed by its field's annotation: ``bool`` (``true`` / ``false``), ``int``, ``float``
(``inf`` too), ``str``, ``None`` (``none`` / ``null``, where the annotation allows it) and
tuples (``a,b,c``, optionally in brackets). An unknown key or a value its field cannot take
raises ValueError naming the key and the value and listing the valid keys.

Why plain dataclasses and this small parser rather than OmegaConf structured configs (as
habitat-lab uses): the kit's configs already are frozen, typed dataclasses that every box
imports; the core installs on Python 3.9 with no new dependency (OmegaConf would be one, with
its YAML library); only dotted assignment, typed parsing and a readable dump are needed, not
interpolation, YAML merging or a second, mutable ``DictConfig`` copy of every config.

:func:`to_dict` gives the nested plain form; :func:`dump_yaml` writes it as block YAML (a
subset every YAML 1.1 / 1.2 reader parses back to the same values); :func:`from_dict` rebuilds
the dataclass from that form.

Introduced in notebook 06.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

_TRUE = ("true", "yes", "on")
_FALSE = ("false", "no", "off")
_NONE = ("none", "null", "~")
#: Plain words a YAML 1.1 reader takes for booleans or null: quoted when they are keys.
_YAML_WORDS = ("y", "n", "yes", "no", "on", "off", "true", "false", "null")


def _split_top(text: str, sep: str) -> list[str]:
    """Split ``text`` on ``sep`` outside brackets."""
    parts, depth, cur = [], 0, ""
    for ch in text:
        if ch in "[(":
            depth += 1
        elif ch in "])":
            depth -= 1
        if ch == sep and depth == 0:
            parts.append(cur.strip())
            cur = ""
        else:
            cur += ch
    parts.append(cur.strip())
    return parts


def _annotation(tp: Any) -> str:
    """A field's annotation as text (``from __future__ import annotations`` keeps it so)."""
    if isinstance(tp, str):
        return tp
    return getattr(tp, "__name__", None) or str(tp).replace("typing.", "")


def _members(text: str) -> list[str]:
    """The union members of an annotation text (``Optional[X]`` is ``X | None``)."""
    out = []
    for part in _split_top(text, "|"):
        if part.startswith("Optional[") and part.endswith("]"):
            out += _members(part[len("Optional[") : -1]) + ["None"]
        elif part.startswith("Union[") and part.endswith("]"):
            for sub in _split_top(part[len("Union[") : -1], ","):
                out += _members(sub)
        else:
            out.append(part)
    return out


def _tuple_items(member: str) -> tuple[list[str], bool] | None:
    """``(element annotations, variadic)`` of a tuple annotation, or None."""
    for head in ("tuple[", "Tuple["):
        if member.startswith(head) and member.endswith("]"):
            items = _split_top(member[len(head) : -1], ",")
            if len(items) == 2 and items[1] == "...":
                return [items[0]], True
            return items, False
    if member in ("tuple", "Tuple"):
        return ["Any"], True
    return None


def _parse_scalar(member: str, text: str) -> Any:
    """``text`` as one annotation member; raises ValueError when it does not fit."""
    low = text.strip().lower()
    if member == "bool":
        if low in _TRUE or low in _FALSE:
            return low in _TRUE
    elif member == "int":
        return int(text)
    elif member == "float":
        return float(text)
    elif member == "str":
        t = text.strip()
        return t[1:-1] if len(t) >= 2 and t[0] == t[-1] and t[0] in "'\"" else t
    elif member == "None":
        if low in _NONE:
            return None
    else:  # Any or a type this parser does not know: a literal, else the text
        for guess in ("None", "bool", "int", "float"):
            try:
                return _parse_scalar(guess, text)
            except ValueError:
                continue
        return _parse_scalar("str", text)
    raise ValueError(text)


def parse_value(annotation: Any, text: str) -> Any:
    """``text`` parsed as a value of ``annotation`` (a type or its text).

    Raises
    ------
    ValueError
        When no member of the annotation takes ``text``.

    Introduced in notebook 06.
    """
    members = _members(_annotation(annotation))
    if "None" in members and text.strip().lower() in _NONE:
        return None
    for member in members:
        tup = _tuple_items(member)
        try:
            if tup is None:
                return _parse_scalar(member, text)
            body = text.strip()
            if body[:1] in "([" and body[-1:] in ")]":
                body = body[1:-1]
            items = [t for t in _split_top(body, ",") if t] if body.strip() else []
            kinds, variadic = tup
            if variadic:
                kinds = kinds * len(items)
            elif len(items) != len(kinds):
                raise ValueError(text)
            return tuple(parse_value(k, t) for k, t in zip(kinds, items))
        except ValueError:
            continue
    raise ValueError(f"{text!r} is not a {_annotation(annotation)}")


def _fits(members: list[str], value: Any) -> Any:
    """``value`` (already typed) checked against the members; lists become tuples."""
    for member in members:
        if member == "None" and value is None:
            return None
        if member == "bool" and isinstance(value, bool):
            return value
        if member == "int" and isinstance(value, int) and not isinstance(value, bool):
            return value
        if member == "float" and isinstance(value, (int, float)) and not isinstance(value, bool):
            return value
        if member == "str" and isinstance(value, str):
            return value
        if _tuple_items(member) is not None and isinstance(value, (list, tuple)):
            return tuple(value)
        if member not in ("None", "bool", "int", "float", "str") and _tuple_items(member) is None:
            return tuple(value) if isinstance(value, list) else value
    raise ValueError(f"{value!r} is not a {' | '.join(members)}")


def field_paths(obj: Any, prefix: str = "") -> list[str]:
    """Every dotted leaf key of a dataclass tree, in field order.

    Introduced in notebook 06.
    """
    out = []
    for f in dataclasses.fields(obj):
        if not f.init:
            continue
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            out += field_paths(value, f"{prefix}{f.name}.")
        else:
            out.append(prefix + f.name)
    return out


def parse_assignments(items: Sequence[str] | None) -> dict[str, str]:
    """``["a.b=1", "c=x"]`` -> ``{"a.b": "1", "c": "x"}`` (a repeated key keeps the last).

    Raises
    ------
    ValueError
        For an item without ``=`` or with an empty key.

    Introduced in notebook 06.
    """
    out: dict[str, str] = {}
    for item in items or ():
        key, sep, value = str(item).partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set {item!r}: expected key.path=value")
        out[key.strip()] = value
    return out


def apply_overrides(obj: Any, overrides: Mapping[str, Any], _prefix: str = "") -> Any:
    """A copy of the dataclass ``obj`` with each dotted key of ``overrides`` replaced.

    A ``str`` value is parsed by the field's annotation (:func:`parse_value`); any other value
    is checked against it (lists become tuples); a ``dict`` for a nested dataclass applies to
    its fields.

    Raises
    ------
    ValueError
        Unknown key, a value the field cannot take, or a key that names a whole nested config;
        the message names the key and value and lists the valid keys.

    Introduced in notebook 06.
    """
    fields = {f.name: f for f in dataclasses.fields(obj) if f.init}
    nested: dict[str, dict[str, Any]] = {}
    changes: dict[str, Any] = {}
    for key, value in overrides.items():
        head, _, rest = str(key).partition(".")
        full = _prefix + str(key)
        shown = value if isinstance(value, str) else repr(value)
        current = getattr(obj, head, None) if head in fields else None
        is_node = dataclasses.is_dataclass(current) and not isinstance(current, type)
        if head not in fields or (rest and not is_node):
            valid = ", ".join(field_paths(obj, _prefix))
            raise ValueError(f"--set {full}={shown}: unknown key; valid keys: {valid}")
        if is_node and (rest or isinstance(value, Mapping)):
            sub = {rest: value} if rest else dict(value)
            nested.setdefault(head, {}).update(sub)
            continue
        if is_node and not isinstance(value, type(current)):
            valid = ", ".join(field_paths(current, f"{_prefix}{head}."))
            raise ValueError(f"--set {full}={shown}: {full} is a group; set one of: {valid}")
        members = _members(_annotation(fields[head].type))
        try:
            if isinstance(value, str):
                changes[head] = parse_value(fields[head].type, value)
            else:
                changes[head] = _fits(members, value)
        except ValueError as exc:
            raise ValueError(f"--set {full}={shown}: {exc}") from None
    for head, sub in nested.items():
        changes[head] = apply_overrides(getattr(obj, head), sub, f"{_prefix}{head}.")
    return dataclasses.replace(obj, **changes) if changes else obj


def to_dict(obj: Any) -> Any:
    """The nested plain form of a dataclass tree: dicts, lists and scalars.

    Introduced in notebook 06.
    """
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.init}
    if isinstance(obj, Mapping):
        return {str(k): to_dict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item):  # numpy scalar
        return obj.item()
    return obj


def from_dict(default: Any, values: Mapping[str, Any]) -> Any:
    """The dataclass ``default`` with every value of the nested ``values`` (:func:`to_dict`'s
    form) set; the inverse of :func:`to_dict` for a tree built from ``default``'s classes.

    Introduced in notebook 06.
    """
    return apply_overrides(default, dict(values))


def _scalar(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return ".nan"
        if math.isinf(v):
            return ".inf" if v > 0 else "-.inf"
        text = repr(v)
        mantissa, e, exp = text.partition("e")
        if e and "." not in mantissa:  # YAML 1.1 floats need the dot: 1e-05 -> 1.0e-05
            text = f"{mantissa}.0e{exp}"
        return text
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_scalar(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{json.dumps(str(k))}: {_scalar(x)}" for k, x in v.items()) + "}"
    return json.dumps(str(v), ensure_ascii=False)


def dump_yaml(data: Mapping[str, Any], indent: int = 0) -> str:
    """Block YAML of a nested mapping of plain values (:func:`to_dict`), keys in order.

    Strings are double-quoted (JSON escapes), floats keep every digit (``repr``), infinities
    are ``.inf``; sequences are written inline.

    Introduced in notebook 06.
    """
    pad = " " * indent
    out = []
    for key, value in data.items():
        plain = str(key).isidentifier() and str(key).lower() not in _YAML_WORDS
        name = key if plain else json.dumps(str(key))
        if isinstance(value, Mapping) and value:
            out.append(f"{pad}{name}:\n" + dump_yaml(value, indent + 2))
        else:
            out.append(f"{pad}{name}: {_scalar(value)}\n")
    return "".join(out)
