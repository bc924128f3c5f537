"""The result files of a study: ``<root>/<perception>/<explorer>/<name>.jsonl``, each read
with the resolved configuration beside it.

What a file tests is read from its ``<name>.config.yaml`` (:mod:`t2nav.evaluation.runs.resolved`),
never from its name: ``agent.use_term``, ``agent.use_tslc`` and ``agent.loops`` give the module,
``agent.term.reading`` the TeRM reading, ``agent.navigator.loop_response`` the loop response,
``agent.tslc.mode`` the detection mode and ``agent.navigator.explorer`` the explorer. A file
written before one of these fields existed does not name it and takes its value before the field
(:func:`~t2nav.evaluation.runs.resolved.agent_of`): benchmark v3's files read as explorer
``kit``, reading ``frame_mean``, response ``blacklist``.

The train selection (which reading of each module was chosen) is a JSON record whose
``"chosen"`` maps dotted agent fields to values, e.g. ``{"term.reading": "view_evidence",
"navigator.loop_response": "visited_cost", "tslc.mode": "segments"}`` (:func:`load_selection`).

Introduced in notebook 08.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from t2nav.agent.config import AgentConfig
from t2nav.core.registry import names
from t2nav.evaluation.runs.files import read_results
from t2nav.evaluation.runs.resolved import agent_of, config_path, read_resolved
from t2nav.perception.components import PERCEPTIONS

__all__ = ["EXPLORER_ORDER", "TODAY", "StudyFile", "load_selection", "load_study"]

#: Order of the explorers' blocks: UniGoal's (the paper's comparison, the headline) first.
EXPLORER_ORDER = ("unigoal", "kit")

#: Module of a file from (use_term, loops on): the baseline has neither.
MODULES = {
    (False, False): "baseline",
    (True, False): "TeRM",
    (False, True): "TSLC",
    (True, True): "both",
}

#: The kit explorer's anti-loop rules (``navigator.<rule>``), each a switch of its own row.
KIT_RULES = ("kit_skip_reached", "kit_hysteresis", "kit_gain_evidence")

#: The dotted fields that say which reading of each module a file runs.
MODULE_FIELDS = {"TeRM": ("term.",), "TSLC": ("tslc.", "navigator.loop_response")}

#: Benchmark v3's readings ("today's"), kept as rows beside the chosen ones.
TODAY = {
    "term.reading": "frame_mean",
    "navigator.loop_response": "blacklist",
    "tslc.mode": "cumulative",
}


def field_module(key: str) -> str | None:
    """The module (``"TeRM"`` / ``"TSLC"``) a dotted field belongs to, or None.

    Introduced in notebook 08.
    """
    for module, prefixes in MODULE_FIELDS.items():
        if any(key == p or (p.endswith(".") and key.startswith(p)) for p in prefixes):
            return module
    return None


def value_at(agent: Any, key: str) -> Any:
    """The value of dotted field ``key`` (``"term.reading"``) of an agent configuration.

    Introduced in notebook 08.
    """
    holder = agent
    for part in key.split("."):
        holder = getattr(holder, part)
    return holder


@dataclass(frozen=True, eq=False)
class StudyFile:
    """One result file of a study with its resolved configuration.

    Attributes
    ----------
    path : Path of the ``.jsonl``
    perception, explorer, name : str (``name``: the file's stem, for display only)
    lines : list of result lines
    agent : the :class:`~t2nav.agent.config.AgentConfig` its YAML records

    Two objects are equal only when they are the same object (one per file).

    Introduced in notebook 08.
    """

    path: Path
    perception: str
    explorer: str
    name: str
    lines: list
    agent: Any

    @property
    def module(self) -> str:
        """``"baseline"``, ``"TeRM"``, ``"TSLC"`` or ``"both"``, from the YAML; ``"kit rule"``
        for a file without either module whose ``kit`` explorer has one of its anti-loop rules
        switched off (:data:`KIT_RULES`)."""
        module = MODULES[(bool(self.agent.use_term), self.agent.loop_mode() != "off")]
        if module == "baseline" and self.rules_off:
            return "kit rule"
        return module

    @property
    def rules_off(self) -> tuple[str, ...]:
        """The kit explorer's anti-loop rules this file switches off (none under unigoal)."""
        nav = self.agent.navigator
        if nav.explorer != "kit":
            return ()
        return tuple(r for r in KIT_RULES if getattr(nav, r) is False)

    @property
    def reading(self) -> str:
        """The TeRM reading and / or loop response the file runs (``"–"`` for a baseline)."""
        parts = []
        if self.module in ("TeRM", "both"):
            parts.append(str(self.agent.term.reading))
        if self.module in ("TSLC", "both"):
            parts.append(str(self.agent.navigator.loop_response))
        if self.module == "kit rule":
            parts += [f"{r[4:]} off" for r in self.rules_off]
        return " + ".join(parts) or "–"

    @property
    def detection(self) -> str:
        """How loops are detected: TSLC's ``tslc.mode``, ``"loops oracle"`` or ``"–"``."""
        mode = self.agent.loop_mode()
        if mode == "oracle":
            return "loops oracle"
        return str(self.agent.tslc.mode) if mode == "tslc" else "–"

    def matches(self, wanted: Mapping[str, Any]) -> bool:
        """Whether the file runs every value of ``wanted`` that concerns its modules (a
        TeRM-only file ignores TSLC's fields); False when none concerns them."""
        mine = {"TeRM": ("TeRM",), "TSLC": ("TSLC",), "both": ("TeRM", "TSLC")}
        relevant = {k: v for k, v in wanted.items() if field_module(k) in mine.get(self.module, ())}
        if self.module == "both" and {field_module(k) for k in relevant} != {"TeRM", "TSLC"}:
            return False
        return bool(relevant) and all(value_at(self.agent, k) == v for k, v in relevant.items())


def _explorer_dirs(folder: Path) -> list[Path]:
    known = names("explorer")
    dirs = [d for d in folder.iterdir() if d.is_dir() and d.name in known]
    rank = {e: i for i, e in enumerate(EXPLORER_ORDER)}
    return sorted(dirs, key=lambda d: (rank.get(d.name, len(rank)), d.name))


def read_study_file(path: Path, perception: str, explorer: str) -> StudyFile:
    """One file of a study, checked against its folder and its YAML.

    Raises
    ------
    ValueError
        No YAML beside it, no lines, lines of several hashes or of another perception, a hash
        other than the YAML's, or a YAML whose perception / explorer is not the folder's.

    Introduced in notebook 08.
    """
    yaml_path = config_path(path)
    if not yaml_path.is_file():
        raise ValueError(f"{path}: no resolved configuration {yaml_path.name} beside it")
    doc = read_resolved(yaml_path)
    agent = agent_of(doc)
    lines = read_results(path)
    if not lines:
        raise ValueError(f"{path}: holds no result line")
    for field, want in (("perception", perception), ("config_hash", doc.get("config_hash"))):
        said = sorted({str(ln[field]) for ln in lines})
        if said != [str(want)]:
            raise ValueError(f"{path}: lines say {field} {said}, expected {want!r} ({yaml_path})")
    if doc.get("perception") != perception:
        raise ValueError(f"{yaml_path}: perception {doc.get('perception')!r}, folder {perception}")
    if agent.navigator.explorer != explorer:
        raise ValueError(
            f"{yaml_path}: agent.navigator.explorer is {agent.navigator.explorer!r}"
            f" (kit when absent), but the file lies in the folder {explorer!r}"
        )
    if agent.recognition != "detector":
        raise ValueError(
            f"{yaml_path}: agent.recognition is {agent.recognition!r}; a study compares"
            " readings under the detector's recognition (component oracles: the headroom table)"
        )
    return StudyFile(path, perception, explorer, path.name[: -len(".jsonl")], lines, agent)


def load_study(root: str | Path) -> list[StudyFile]:
    """Every ``<root>/<perception>/<explorer>/<name>.jsonl`` of a study, in table order
    (explorer: :data:`EXPLORER_ORDER`; perception: learned, oracle; then by name).

    Folders that are not a perception or a registered explorer (``logs``, ``tables``) are
    skipped.

    Raises
    ------
    ValueError
        ``root`` holds no result file, or a file fails :func:`read_study_file`.

    Introduced in notebook 08.
    """
    root = Path(root)
    out = []
    for perception in PERCEPTIONS:
        folder = root / perception
        if not folder.is_dir():
            continue
        for e_dir in _explorer_dirs(folder):
            for path in sorted(e_dir.glob("*.jsonl")):
                out.append(read_study_file(path, perception, e_dir.name))
    if not out:
        raise ValueError(f"study root {str(root)!r} holds no <perception>/<explorer>/<name>.jsonl")
    rank = {e: i for i, e in enumerate(EXPLORER_ORDER)}
    order = {p: i for i, p in enumerate(("learned", "oracle"))}
    out.sort(key=lambda f: (rank.get(f.explorer, 9), f.explorer, order.get(f.perception, 9)))
    return out


def baseline_of(files: Sequence[StudyFile], explorer: str, perception: str) -> StudyFile:
    """The one baseline file of ``explorer`` under ``perception``.

    Raises
    ------
    ValueError
        None or more than one (the message names the folder or the files).

    Introduced in notebook 08.
    """
    found = [
        f
        for f in files
        if f.explorer == explorer and f.perception == perception and f.module == "baseline"
    ]
    if len(found) != 1:
        listed = ", ".join(str(f.path) for f in found) or "none"
        raise ValueError(
            f"{perception}/{explorer}: needs exactly one baseline file (use_term and use_tslc"
            f" false in its YAML), found {listed}"
        )
    return found[0]


def load_selection(path: str | Path) -> dict[str, Any]:
    """The chosen values of a train selection record: its ``"chosen"`` mapping (or the whole
    JSON when it has no ``"chosen"``), dotted agent field -> value. A stage-1 record of
    ``t2nav study stage1`` (``chosen``: module -> winner with its ``overrides``) gives the
    union of its winners' overrides.

    Fields of neither module (a threshold tuned in stage 2) are kept but mark nothing
    (:meth:`StudyFile.matches`).

    Raises
    ------
    ValueError
        Not a mapping, or a field no agent configuration has or a value it cannot take (the
        message names the file and field).

    Introduced in notebook 08.
    """
    if not Path(path).is_file():
        raise ValueError(f"selection record {str(path)!r}: no such file")
    doc = json.loads(Path(path).read_text(encoding="utf-8"))
    chosen = doc.get("chosen", doc) if isinstance(doc, dict) else doc
    if isinstance(chosen, dict) and all(
        isinstance(v, dict) and "overrides" in v for v in chosen.values()
    ):  # a stage-1 record (t2nav study stage1): each module's winner with its overrides
        chosen = {k: v for w in chosen.values() for k, v in w["overrides"].items()}
    if not isinstance(chosen, dict) or not chosen:
        raise ValueError(f"{path}: 'chosen' must map dotted agent fields to values")
    out = {}
    for key, value in chosen.items():
        try:
            out[str(key)] = value_at(AgentConfig().with_values({key: value}), str(key))
        except (ValueError, AttributeError, TypeError) as exc:
            raise ValueError(f"{path}: chosen {key} = {value!r}: {exc}") from exc
    return out
