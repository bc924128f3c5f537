"""Perception configurations: which detector and which crop encoder the agent builds.

Both are looked up by name in the registry (:mod:`t2nav.perception.components`). The shipped
learned detector's weights are :data:`LEARNED_WEIGHTS` under ``DATA_DIR``, checked against
their registered checksum (:meth:`DetectorConfig.learned_weights`).

Introduced in notebook 04.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from t2nav.core.paths import DATA_DIR
from t2nav.core.registry import names
from t2nav.data import load_registry, verify
from t2nav.perception.backends import BACKENDS

__all__ = ["LEARNED_ENTRY", "LEARNED_WEIGHTS", "DetectorConfig", "EncoderConfig"]

#: Registry entry (``data/registry.json``) of the shipped learned detector and its reports.
LEARNED_ENTRY = "perception-learned-lite0"
#: The shipped weights, relative to ``DATA_DIR``.
LEARNED_WEIGHTS = "perception/learned_lite0.pt"


@dataclass(frozen=True)
class DetectorConfig:
    """The agent's detector (tags as in :class:`t2nav.agent.config.AgentConfig`).

    ``name`` is the perception: ``"oracle"`` = masks + labels from the world's id image
    (perfect detection), ``"learned"`` = the kit's trained detector on RGB only (no world id is
    read); any name registered as a ``detector`` (:data:`t2nav.perception.components.PERCEPTIONS`).

    Introduced in notebook 04.
    """

    name: str = "oracle"  # design: a registered detector (PERCEPTIONS)
    weights: str | None = None  # design: None = the shipped learned_lite0.pt
    threads: int = 1  # design: threads of the learned detector per call
    # design: inference backend of the learned network (t2nav.perception.backends; "auto" =
    # ONNX Runtime where it imports, else torch). An execution choice like the library
    # versions: not part of config_hash, recorded by the run's provenance
    backend: str = "auto"

    def __post_init__(self) -> None:
        known = names("detector")
        if self.name not in known:
            raise ValueError(f"DetectorConfig.name must be one of {known}, got {self.name!r}")
        _check_backend("DetectorConfig", self.backend)
        if int(self.threads) < 1:
            raise ValueError(f"DetectorConfig.threads must be >= 1, got {self.threads!r}")

    def learned_weights(self) -> Path:
        """The learned detector's weights file: ``weights``, or the shipped, checksummed one.

        Raises
        ------
        ValueError
            The file is missing, or the shipped folder fails its registered checksum (the
            message names the file).
        """
        path = Path(self.weights) if self.weights is not None else Path(DATA_DIR) / LEARNED_WEIGHTS
        if not path.is_file():
            raise ValueError(
                f"learned detector weights {str(path)!r} not found; train them with "
                "'t2nav perception train --preset full' or set DetectorConfig.weights"
            )
        if self.weights is None:
            _check_shipped(path)
        return path


def _check_backend(owner: str, backend: str) -> None:
    """Raise ValueError naming ``owner.backend`` when ``backend`` is not in :data:`BACKENDS`."""
    if backend not in BACKENDS:
        raise ValueError(f"{owner}.backend must be one of {BACKENDS}, got {backend!r}")


def _check_shipped(path: Path) -> None:
    """Raise ValueError naming ``path`` when the registered checksum of the shipped folder fails."""
    try:
        entry = next((e for e in load_registry(DATA_DIR) if e.name == LEARNED_ENTRY), None)
    except ValueError as exc:
        raise ValueError(f"learned detector {path}: cannot read the data registry ({exc})") from exc
    if entry is None:
        return  # a data folder without the entry (e.g. T2NAV_DATA_DIR elsewhere): no checksum
    problems = verify([LEARNED_ENTRY], DATA_DIR)
    if problems:
        raise ValueError(
            f"learned detector weights {path}: checksum mismatch: {problems[0]} "
            "(a corrupt or partial file? 'git checkout data/perception' restores it)"
        )


@dataclass(frozen=True)
class EncoderConfig:
    """The agent's crop encoder (:func:`t2nav.perception.encoders.make_encoder`).

    ``name`` is a registered encoder, with its arguments after a colon where it takes some:
    ``"efficientnet-lite0"``, ``"histogram"`` or ``"openclip:<arch>:<tag or .pt path>"``.

    Introduced in notebook 04.
    """

    name: str = "efficientnet-lite0"  # design
    # design: inference backend of EfficientNet-Lite0 (OpenCLIP always runs on torch); as
    # DetectorConfig.backend, not part of config_hash
    backend: str = "auto"

    def __post_init__(self) -> None:
        _check_backend("EncoderConfig", self.backend)
        known = names("encoder")
        if self.kind not in known:
            raise ValueError(
                f"EncoderConfig.name {self.name!r} is unknown: expected one of {known} (openclip "
                "as 'openclip:<arch>:<pretrained tag or .pt path>')"
            )

    @property
    def kind(self) -> str:
        """The registered encoder name: ``name`` up to its first colon."""
        return self.name.split(":", 1)[0]
