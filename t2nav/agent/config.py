"""Agent configuration: the boxes' own configs composed, and the ablation switches.

Each box owns a frozen config next to its code (:class:`~t2nav.perception.config.DetectorConfig`,
:class:`~t2nav.perception.config.EncoderConfig`, :class:`~t2nav.mapping.config.MapConfig`,
:class:`~t2nav.graphs.config.MatchingConfig`, :class:`~t2nav.navigation.config.NavigatorConfig`,
:class:`~t2nav.memory.config.TeRMConfig`, :class:`~t2nav.topology.config.TSLCConfig`);
:class:`AgentConfig` composes them, as habitat-lab composes its structured configs. The
canonical form of the shipped configurations (what ``config_hash`` hashes) is kept by
:meth:`AgentConfig.canonical_view` (:mod:`t2nav.agent.canonical`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from t2nav.agent.hashing import HASH_RULE, view_of
from t2nav.agent.oracles import ORACLE_FIRES
from t2nav.core.overrides import apply_overrides
from t2nav.graphs.config import MatchingConfig
from t2nav.mapping.config import MapConfig
from t2nav.memory.config import TeRMConfig
from t2nav.navigation.config import NavigatorConfig
from t2nav.perception.config import DetectorConfig, EncoderConfig
from t2nav.topology.config import TSLCConfig

#: The four configurations of the paper's Table II, by name.
ABLATIONS = ("baseline", "term", "tslc", "full")

#: Configurations of Table II's appendix: name -> (ablation, AgentConfig overrides).
APPENDIX = {"full-noguess": ("full", {"final_guess": "off"})}

#: Values of :attr:`AgentConfig.final_guess`.
FINAL_GUESS = ("on", "off")

#: Who tells the matcher and the verifier which detection is the goal (``recognition``): the
#: kit's scores, or the evaluation's goal-instance mask (a component oracle, issue 18).
RECOGNITION_MODES = ("detector", "oracle")

#: What drives TSLC's response (``loops``): the detector, the ground-truth revisits of the
#: evaluation (exploring mode only), or nothing.
LOOP_MODES = ("tslc", "oracle", "off")

#: Configuration-name suffixes of the oracle axes, ``<ablation>[+rec_oracle][+loops_oracle]``
#: (``full+rec_oracle+loops_oracle``): suffix -> (field, value).
ORACLE_SUFFIXES = {"rec_oracle": ("recognition", "oracle"), "loops_oracle": ("loops", "oracle")}

#: The ``t2nav calibrate`` runs that set the verify thresholds, ``navigator.approach_score``,
#: ``navigator.final_guess_frac`` and the agent's TSLC guards (train split, stratified by
#: category x look-alike; never val). Their JSON is ``data/calibration/<perception>_grid.json``
#: (every threshold's row with its runs' commit) and ``<perception>.json`` (the chosen pair
#: re-analysed, with its TSLC sweep). SR / SPL at 1.0 m, replayed exactly from the runs at
#: ``verify_score = inf`` (baseline / term, 32 episodes each).
CALIBRATION_RUNS = {
    "oracle": (
        "t2nav calibrate --split train --perception oracle --episodes 32 --approach-grid "
        "0.2,0.3,0.45 --guess-grid 0.6,0.8 --workers 1 (commit 761a4ec, clean, 2026-12-20, 384 "
        "runs, 1624 s): best mean SPL at approach 0.2, guess start 0.6, verify_score 0.475 "
        "(SR 0.688 / 0.594, SPL 0.350 / 0.339; verified precision 0.75, verified recall 0.91, "
        "no successful final guess); SR-optimal at the same pair: verify 0.675 (SR 0.750 / 0.750, "
        "SPL 0.298 / 0.264, verified precision 0.95). TSLC on the strict exploring-mode truth: "
        "(2.0, 3, 0) F1 0.337 (P 0.250, R 0.516); paper (2.0, 0, 0) F1 0.163"
    ),
    "learned": (
        "t2nav calibrate --split train --perception learned --episodes 32 --approach-grid 0.2,0.3 "
        "--guess-grid 0.6,0.8 --workers 1 (commit 761a4ec, clean, 2026-12-20, 256 runs, 1519 s): "
        "at the pair both perceptions share (approach 0.2, guess start 0.6: the best mean of the "
        "two perceptions' best SPL, 0.2881 against 0.2879 at guess start 0.8), verify_score 0.525 "
        "(SR 0.500 / 0.531, SPL 0.227 / 0.236; verified precision 0.61, verified recall 0.82); "
        "its own best pair was (0.2, 0.8). SR-optimal: approach 0.3, guess 0.6, verify 0.725 "
        "(SR 0.625 / 0.688, SPL 0.201 / 0.194). TSLC on the strict truth: (2.0, 3, 0) F1 0.375 "
        "(P 0.270, R 0.612) at (0.2, 0.6); the lenient truth chooses the same"
    ),
}

#: The train-calibrated verify threshold of each perception (:data:`CALIBRATION_RUNS`: best
#: mean SPL, not SR; thresholds that keep the verified precision >= 0.9 on train would be
#: oracle 0.65 and learned 0.775, at which learned's final guesses make 55% of its successes).
VERIFY_SCORES = {"oracle": 0.475, "learned": 0.525}

#: Values chosen when the agent is built, by another field's value: (section, field) -> (the
#: table, the (section, field) that keys it). :meth:`AgentConfig.resolved` fills each in, so
#: ``config_hash`` (rule 2, :mod:`t2nav.agent.hashing`) covers the value that runs.
RESOLUTION_TABLES = {("navigator", "verify_score"): (VERIFY_SCORES, ("detector", "name"))}

#: The agent's TSLC settings: the paper's, the eps-net reduction (design) and the guards set
#: on train against the strict, exploring-mode loop truth (:data:`CALIBRATION_RUNS`: both
#: perceptions choose (2.0, 3, 0); benchmark v2's lenient truth had chosen (2.0, 1, 6)).
AGENT_TSLC = TSLCConfig(reduction="epsnet", min_features=3, exclude_recent_signatures=0)

#: The composed configs of :class:`AgentConfig`: field name -> its config class.
SECTIONS = {
    "detector": DetectorConfig,
    "encoder": EncoderConfig,
    "map": MapConfig,
    "matching": MatchingConfig,
    "navigator": NavigatorConfig,
    "term": TeRMConfig,
    "tslc": TSLCConfig,
}


@dataclass(frozen=True)
class AgentConfig:
    """Settings of the T²-Nav agent: the boxes' configs and the ablation switches.

    ``use_term`` and ``use_tslc`` are the ablation switches: both off is the UniGoal-like
    baseline, both on is full T²-Nav. Every other field is shared by all four
    configurations so that they differ only by the modules under test. ``final_guess``
    (``"on"`` / ``"off"``) switches the final-guess phase; off, it is Table II's appendix
    row ``full-noguess`` (:data:`APPENDIX`).

    Where each value comes from (the tag after each field of every box's config): **design**
    (a choice of the kit, reasoned in the module that uses it, never fitted), **paper**
    (stated by the paper), **ci** (set once by looking at the ``ci`` split's episodes, see
    :mod:`t2nav.graphs.config`) or **train** (set by ``t2nav calibrate`` on the ``train``
    split). Nothing is ever set on ``val``.

    ``navigator.verify_score`` and the TSLC guards (``tslc.min_features``,
    ``tslc.exclude_recent_signatures``) are set on train by
    :mod:`t2nav.evaluation.cli.calibrate`, one run per perception (:data:`CALIBRATION_RUNS`
    names the runs and their numbers);
    ``navigator.verify_score = None`` takes the value calibrated for ``detector.name``
    (:meth:`verify_threshold`). ``tslc`` uses the eps-net reduction of the cumulative
    trajectory (about 96% of exact decisions, a few ms per signature instead of up to 200 ms
    at 500 poses).

    Introduced in notebook 05.
    """

    use_term: bool = True  # design: ablation switch
    use_tslc: bool = True  # design: ablation switch
    # design: ablation switch, "on" | "off"; off: the agent never enters the final-guess phase
    # (no return to the best candidate seen; the episode ends when the budget does)
    final_guess: str = "on"
    # perception (design): detector.name is the perception ("oracle" or "learned")
    detector: DetectorConfig = field(default_factory=DetectorConfig)
    encoder: EncoderConfig = field(default_factory=EncoderConfig)
    # design: detect + update the scene graph every this many steps while exploring (UniGoal
    # updates its scene graph every 2 steps); every step while a candidate is targeted
    perception_interval_steps: int = 2
    map: MapConfig = field(default_factory=MapConfig)  # design
    matching: MatchingConfig = field(default_factory=MatchingConfig)  # ci + design
    navigator: NavigatorConfig = field(default_factory=NavigatorConfig)  # design + ci + train
    term: TeRMConfig = field(default_factory=TeRMConfig)  # paper + design (memory.config)
    tslc: TSLCConfig = AGENT_TSLC  # paper + design + train (guards, CALIBRATION_RUNS)
    # component oracles (design, issue 18; only the headroom runs set them, by name suffix)
    recognition: str = "detector"  # design: RECOGNITION_MODES; "oracle" reads the goal mask
    loops: str | None = None  # design: LOOP_MODES; None = "tslc" with use_tslc, else "off"
    recognition_iou: float = 0.5  # design: a detection is the goal at IoU >= this with its mask
    # design (issue 27): when the loops oracle triggers the loop response, ORACLE_FIRES;
    # "per_run" was benchmark v3's (canonical.BEFORE); acts only with loops = "oracle"
    loops_oracle_fires: str = "per_event"

    def __post_init__(self) -> None:
        if self.final_guess not in FINAL_GUESS:
            raise ValueError(
                f"AgentConfig.final_guess must be one of {FINAL_GUESS}, got {self.final_guess!r}"
            )
        if self.recognition not in RECOGNITION_MODES:
            raise ValueError(
                f"AgentConfig.recognition must be one of {RECOGNITION_MODES}, "
                f"got {self.recognition!r}"
            )
        if self.loops is not None and self.loops not in LOOP_MODES:
            raise ValueError(f"AgentConfig.loops must be one of {LOOP_MODES}, got {self.loops!r}")
        if self.loops in ("tslc", "off") and self.loops != self.loop_mode():
            raise ValueError(
                f"AgentConfig.loops={self.loops!r} contradicts use_tslc={self.use_tslc} "
                "(leave loops None, or set 'oracle')"
            )
        if self.loops_oracle_fires not in ORACLE_FIRES:
            raise ValueError(
                f"AgentConfig.loops_oracle_fires must be one of {ORACLE_FIRES}, "
                f"got {self.loops_oracle_fires!r}"
            )
        if not 0.0 < float(self.recognition_iou) <= 1.0:
            raise ValueError(
                f"AgentConfig.recognition_iou must be in (0, 1], got {self.recognition_iou!r}"
            )
        if int(self.perception_interval_steps) < 1:
            raise ValueError(
                "AgentConfig.perception_interval_steps must be >= 1, got "
                f"{self.perception_interval_steps!r}"
            )
        for name, want in SECTIONS.items():
            if not isinstance(getattr(self, name), want):
                raise ValueError(
                    f"AgentConfig.{name} must be a {want.__name__}, got {getattr(self, name)!r}"
                )

    def loop_mode(self) -> str:
        """``loops`` resolved: ``"oracle"`` when set, else ``"tslc"`` with ``use_tslc`` and
        ``"off"`` without (the four Table II configurations keep their behaviour).

        Introduced in notebook 06.
        """
        if self.loops == "oracle":
            return "oracle"
        return "tslc" if self.use_tslc else "off"

    def verify_threshold(self) -> float:
        """``navigator.verify_score``, or the train-calibrated value of the perception when it
        is None (:data:`VERIFY_SCORES`).

        Introduced in notebook 05.
        """
        if self.navigator.verify_score is not None:
            return self.navigator.verify_score
        if self.detector.name not in VERIFY_SCORES:
            raise ValueError(
                f"AgentConfig.navigator.verify_score is None and perception "
                f"{self.detector.name!r} has no calibrated value (VERIFY_SCORES: "
                f"{sorted(VERIFY_SCORES)}); set navigator.verify_score"
            )
        return VERIFY_SCORES[self.detector.name]

    def navigator_config(self) -> NavigatorConfig:
        """:attr:`navigator` with ``verify_score`` resolved (:meth:`verify_threshold`).

        Introduced in notebook 05.
        """
        return replace(self.navigator, verify_score=self.verify_threshold())

    def resolved(self) -> AgentConfig:
        """A copy with every value chosen at build time filled in: ``navigator.verify_score``
        from :data:`VERIFY_SCORES` when None (:data:`RESOLUTION_TABLES`), ``loops`` as
        :meth:`loop_mode`. The agent behaves the same with either; the resolved YAML beside a
        result file and ``config_hash`` (rule 2) show these values.

        Introduced in notebook 06.
        """
        return replace(self, navigator=self.navigator_config(), loops=self.loop_mode())

    def with_values(self, values: Mapping[str, Any]) -> AgentConfig:
        """A copy with ``values`` set: top-level names (``use_term``) or dotted
        ``section.field`` names (``navigator.verify_score``, ``detector.name``).

        The one override rule of the kit (:func:`t2nav.core.overrides.apply_overrides`, which
        ``--set`` uses too): strings are parsed by the field's type.

        Raises
        ------
        ValueError
            An unknown key or a value its field cannot take (the message names both).

        Introduced in notebook 05.
        """
        return apply_overrides(self, values)

    def canonical_view(self, rule: int = HASH_RULE) -> dict[str, Any]:
        """The dict ``config_hash`` hashes under ``rule`` (:func:`t2nav.agent.hashing.view_of`):
        rule 2, the resolved configuration; rule 1, the flat view of benchmarks v1-v3
        (:func:`t2nav.agent.canonical.canonical_view`).

        Introduced in notebook 06.
        """
        return view_of(self, rule)

    @classmethod
    def ablation(cls, name: str, **overrides) -> AgentConfig:
        """Return the configuration ``name``: an ablation of :data:`ABLATIONS` (baseline, term,
        tslc, full) or of :data:`APPENDIX` (``full-noguess``: full T²-Nav with
        ``final_guess = "off"``), optionally with oracle suffixes (:data:`ORACLE_SUFFIXES`:
        ``full+rec_oracle``, ``baseline+rec_oracle+loops_oracle``).

        ``overrides`` are :class:`AgentConfig` fields (``detector=DetectorConfig("learned")``).
        """
        ablation, axes = parse_config_name(name)
        if ablation in APPENDIX:
            base_name, values = APPENDIX[ablation]
            return replace(cls.ablation(base_name, **overrides), **values, **axes)
        base = cls(**{**overrides, **axes})
        return replace(
            base, use_term=ablation in ("term", "full"), use_tslc=ablation in ("tslc", "full")
        )


def parse_config_name(name: str) -> tuple[str, dict[str, str]]:
    """``(ablation, {field: value})`` of a configuration name (:meth:`AgentConfig.ablation`).

    Raises
    ------
    ValueError
        An unknown ablation or suffix, or a suffix given twice.

    Introduced in notebook 06.
    """
    ablation, *suffixes = str(name).split("+")
    if ablation not in ABLATIONS and ablation not in APPENDIX:
        known = ABLATIONS + tuple(APPENDIX)
        raise ValueError(f"unknown ablation {ablation!r} in {name!r}; expected one of {known}")
    axes: dict[str, str] = {}
    for sfx in suffixes:
        if sfx not in ORACLE_SUFFIXES or ORACLE_SUFFIXES[sfx][0] in axes:
            raise ValueError(
                f"configuration {name!r}: suffix {sfx!r} unknown or repeated; expected "
                f"+{' / +'.join(ORACLE_SUFFIXES)}, each at most once"
            )
        key, value = ORACLE_SUFFIXES[sfx]
        axes[key] = value
    return ablation, axes


def config_name(ablation: str, recognition: str = "detector", loops: str | None = None) -> str:
    """The labelled name of an ablation with its oracle axes (inverse of
    :func:`parse_config_name`): ``config_name("full", "oracle", "oracle")`` is
    ``"full+rec_oracle+loops_oracle"``.

    Introduced in notebook 06.
    """
    name = str(ablation)
    if recognition == "oracle":
        name += "+rec_oracle"
    if loops == "oracle":
        name += "+loops_oracle"
    parse_config_name(name)
    return name
