"""One registry of the kit's swappable components, looked up by name.

A component is a detector, a crop encoder, a world (simulator backend), a loop response, an
explorer (the frontier choice) or a TeRM reading (how TeRM turns views into beliefs,
:mod:`t2nav.memory.readings`).
Each package registers its own components in one module (``t2nav/<package>/components.py``)
with :func:`register`, naming the component's factory as a ``"module:attribute"`` string.
The factory is imported only when :func:`lookup` asks for it, so registering a torch- or
habitat-sim-backed component costs nothing until it is used.

The registering package must be imported before its components are looked up (the agent
imports :mod:`t2nav.perception`, the evaluation imports :mod:`t2nav.worlds`);
:func:`lookup` says which names exist when one is missing.
``tests/test_architecture.py`` checks that every registered target obeys the layer contracts
of the package that registered it, which ``lint-imports`` cannot see through ``importlib``.

Kit plumbing, taught in no notebook: ``DEVELOPING.md`` shows a registration.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any, Callable

#: The kinds of component, and what a factory of each kind takes.
KINDS = {
    "detector": "(DetectorConfig) -> Detector",
    "encoder": "(EncoderConfig) -> Encoder",
    "world": "a World class (its arguments per backend: runs/worlds.py WORLD_FACTORIES)",
    "loop_response": "(NavigatorConfig) -> LoopResponse",
    "explorer": "(NavigatorConfig, Planner) -> Explorer",
    "term_reading": "(TeRMConfig) -> TeRMReading",
}


@dataclass(frozen=True)
class Entry:
    """One registered component.

    Attributes
    ----------
    kind : one of :data:`KINDS`
    name : str, the name configs and command lines use (``"learned"``, ``"minihouse"``)
    target : str, ``"package.module:attribute"`` of the factory
    owner : str, the module that registered it (its layer bounds the target's)

    Kit plumbing, taught in no notebook (see ``DEVELOPING.md``).
    """

    kind: str
    name: str
    target: str
    owner: str

    @property
    def module(self) -> str:
        """The dotted module path of :attr:`target`.

        Kit plumbing, taught in no notebook (see ``DEVELOPING.md``).
        """
        return self.target.split(":", 1)[0]


_ENTRIES: dict[str, dict[str, Entry]] = {kind: {} for kind in KINDS}


def register(kind: str, name: str, target: str, *, owner: str) -> Entry:
    """Register the factory ``target`` as component ``name`` of ``kind``.

    Parameters
    ----------
    kind : one of :data:`KINDS`
    name : str, unique within ``kind``
    target : ``"package.module:attribute"``
    owner : the registering module's ``__name__``

    Raises
    ------
    ValueError
        Unknown kind, malformed target, or ``name`` already registered to another target.

    Kit plumbing, taught in no notebook (see ``DEVELOPING.md``).
    """
    if kind not in _ENTRIES:
        raise ValueError(f"registry kind {kind!r} is unknown: expected one of {tuple(KINDS)}")
    mod, sep, attr = target.partition(":")
    if not sep or not mod or not attr:
        raise ValueError(f"registry target {target!r} of {kind} {name!r}: expected 'module:attr'")
    entry = Entry(kind=kind, name=name, target=target, owner=owner)
    old = _ENTRIES[kind].get(name)
    if old is not None and old != entry:
        raise ValueError(f"{kind} {name!r} is registered twice: {old.target} and {target}")
    _ENTRIES[kind][name] = entry
    return entry


def names(kind: str) -> tuple[str, ...]:
    """The registered names of ``kind``, sorted.

    Kit plumbing, taught in no notebook (see ``DEVELOPING.md``).
    """
    if kind not in _ENTRIES:
        raise ValueError(f"registry kind {kind!r} is unknown: expected one of {tuple(KINDS)}")
    return tuple(sorted(_ENTRIES[kind]))


def entries() -> list[Entry]:
    """Every registered component, by kind and name.

    Kit plumbing, taught in no notebook (see ``DEVELOPING.md``).
    """
    return [_ENTRIES[k][n] for k in KINDS for n in sorted(_ENTRIES[k])]


def lookup(kind: str, name: str) -> Callable[..., Any]:
    """The factory registered as ``name`` of ``kind``, imported on first use.

    Raises
    ------
    ValueError
        When ``name`` is not registered (the message lists the registered names), or its
        module cannot be imported here (a missing optional dependency, named).

    Kit plumbing, taught in no notebook (see ``DEVELOPING.md``).
    """
    entry = _ENTRIES.get(kind, {}).get(name)
    if entry is None:
        raise ValueError(f"{kind} {name!r} is not registered: expected one of {names(kind)}")
    mod, _, attr = entry.target.partition(":")
    try:
        module = importlib.import_module(mod)
    except ImportError as exc:
        raise ValueError(
            f"{kind} {name!r} ({entry.target}) cannot be loaded here: {exc}; "
            "'t2nav doctor' says how to install what it needs"
        ) from exc
    return getattr(module, attr)
