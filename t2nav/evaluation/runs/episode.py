"""One episode -> one result line: a fresh agent, the record, metrics from the world.

- **Metrics** come from the world, not from the agent's log
  (:func:`t2nav.evaluation.metrics.episode.record_metrics`): d0 is the world's geodesic
  distance from the first recorded position, the final distance from the last one, path
  length sums the recorded world positions, success needs STOP as the last action.
- The episode function returns a typed :class:`~t2nav.core.record.EpisodeRecord`; every
  field of the line is read from it by name (loop detections: ``agent.loop_detections``).
- Floats are rounded to 6 decimals (micrometres); an unreachable distance (inf) is written
  as ``null`` so that lines stay JSON.
- **Schema 2 fields**: ``perception`` is the job's (and must be what the agent's log says),
  ``stop_kind`` the log's (an agent that stopped but left it at ``"none"`` gets it from its
  last accepted verification), ``lookalike`` the episode's ``info["lookalike"]`` (False when
  absent), the loop ground truth from the world positions (:mod:`t2nav.evaluation.metrics.loops`),
  and ``git_commit`` / ``tree_clean`` as recorded when the run started.
- **Schema 3 fields**: ``failure``, ``goal_frames_seen`` and ``goal_reached``
  (:mod:`t2nav.evaluation.metrics.failures`) from world truth: the goal-pixel counts of a
  world wrapped in :class:`~t2nav.evaluation.runs.visibility.GoalVisibility` (what
  :meth:`EvalJob.make_world` builds) and the scene's objects; ``success_0p2m`` /
  ``spl_0p2m`` with the other metrics.
- **Schema 5 fields** (issue 27): redundant exploration and the area the agent's own map
  knows (:mod:`t2nav.evaluation.metrics.redundancy`), the map read by a
  :class:`~t2nav.evaluation.metrics.redundancy.CoverageProbe` that :func:`play` passes to the
  episode function as its ``callback`` (it reads the map after every 10th ``act``; the actions
  are those of a run without it).
- **Oracle axes**: ``recognition`` and ``loops`` are the job's, resolved (never left to a
  default); the loop truth includes its strict, exploring-mode figures
  (:func:`t2nav.evaluation.metrics.loops.record_loop_truth`).
- **Logs** (optional, ``EvalJob.log_dir``): the slimmed record (:mod:`t2nav.evaluation.runs.logs`).

Introduced in notebook 06.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from t2nav.core.record import EpisodeRecord
from t2nav.evaluation.metrics.episode import metric_key, record_metrics
from t2nav.evaluation.metrics.failures import FailureConfig, failure_class
from t2nav.evaluation.metrics.goal_truth import episode_facts
from t2nav.evaluation.metrics.loops import detection_fields, record_loop_truth
from t2nav.evaluation.metrics.redundancy import Coverage, CoverageProbe, redundancy_fields
from t2nav.evaluation.runs.datasets import episode_key
from t2nav.evaluation.runs.lines import inference_backends, make_line, package_versions
from t2nav.evaluation.runs.logs import write_log


def _round(v: Any) -> Any:
    """Floats to 6 decimals (micrometres); inf/NaN (unreachable) to None so lines stay JSON."""
    if isinstance(v, float):
        return round(v, 6) if np.isfinite(v) else None
    return v


def stop_kind(record: EpisodeRecord) -> str:
    """``verified``, ``final_guess`` or ``none``: how the episode ended.

    The agent's ``AgentLog.stop_kind``; when an agent stopped but left it at ``"none"``, the
    kind of its last accepted :class:`~t2nav.core.record.Verification` (a STOP without one
    counts as ``final_guess``: no threshold was passed).

    Raises
    ------
    ValueError
        If the log says the agent stopped but the episode did not end with STOP.

    Introduced in notebook 06.
    """
    kind = record.agent.stop_kind
    if not record.stopped:
        if kind != "none":
            raise ValueError(f"episode {record.episode_id}: stop_kind {kind!r} without STOP")
        return "none"
    if kind != "none":
        return kind
    accepted = [v for v in record.agent.verifications if v.accepted]
    return "verified" if accepted and not accepted[-1].final_guess else "final_guess"


def failure_fields(world, episode, record: EpisodeRecord, kind: str, metrics) -> dict[str, Any]:
    """``failure``, ``goal_frames_seen`` and ``goal_reached`` of a finished episode.

    ``world`` must be wrapped in :class:`~t2nav.evaluation.runs.visibility.GoalVisibility`
    (its ``goal_pixels``, one count per recorded position); ``kind`` is :func:`stop_kind`'s,
    ``metrics`` the episode's :func:`~t2nav.evaluation.metrics.episode.record_metrics`.

    Raises
    ------
    ValueError
        If the world has no goal-pixel counts, or not one per recorded position.

    Introduced in notebook 06.
    """
    pixels = getattr(world, "goal_pixels", None)
    if pixels is None:
        raise ValueError(
            f"episode {record.episode_id}: the world has no goal_pixels; wrap it in "
            "t2nav.evaluation.runs.visibility.GoalVisibility (EvalJob.make_world does)"
        )
    if len(pixels) != len(record.positions):
        raise ValueError(
            f"episode {record.episode_id}: {len(pixels)} goal-pixel counts for "
            f"{len(record.positions)} positions (was the world reset through its wrapper?)"
        )
    cfg = FailureConfig()
    ok = bool(metrics[metric_key("success", cfg.success_distance_m)])
    dist = float(metrics["distance_to_goal_m"])
    facts = episode_facts(world, episode, record, pixels, world.frame_pixels, kind, ok, dist, cfg)
    return {
        "failure": failure_class(facts, cfg),
        "goal_frames_seen": facts.goal_frames_seen,
        "goal_reached": facts.goal_reached,
    }


def play(job, world, episode, coverage: list | None = None):
    """Run ``episode`` with a fresh agent of ``job`` in ``world``.

    With ``coverage`` (a list), the episode function gets a
    :class:`~t2nav.evaluation.metrics.redundancy.CoverageProbe` of the agent as its
    ``callback`` (it reads the agent's map, never writes it), and the episode's
    :class:`~t2nav.evaluation.metrics.redundancy.Coverage` (None for an agent without a map)
    is appended to the list, for :func:`result_line`.

    Returns
    -------
    (agent, record, wall_s): the agent after the episode, its
    :class:`~t2nav.core.record.EpisodeRecord` and the episode's wall time in seconds.

    Raises
    ------
    TypeError
        If ``job.episode_fn`` does not return an :class:`~t2nav.core.record.EpisodeRecord`.
    ValueError
        If the agent's log names another perception than the job's.

    Introduced in notebook 06.
    """
    agent = job.agent_factory(job.agent_config, job.world_config)
    probe = CoverageProbe(agent) if coverage is not None else None
    kw = {} if probe is None else {"callback": probe}
    t0 = time.perf_counter()
    record = job.episode_fn(world, episode, agent, seed=job.seed, **kw)
    wall = time.perf_counter() - t0
    if not isinstance(record, EpisodeRecord):
        raise TypeError(
            f"episode_fn {getattr(job.episode_fn, '__name__', job.episode_fn)!r} returned "
            f"{type(record).__name__}; it must return a t2nav.core.record.EpisodeRecord"
        )
    if record.agent.perception != job.perception:
        raise ValueError(
            f"the job runs perception {job.perception!r} but the agent's log says "
            f"{record.agent.perception!r}: its agent factory ignores the perception axis"
        )
    if probe is not None:
        coverage.append(probe.finish(len(record.actions)))
    return agent, record, wall


def result_line(
    job,
    world,
    episode,
    record: EpisodeRecord,
    wall_s: float,
    distractors: int = 0,
    data_hash: str = "",
    provenance: dict[str, Any] | None = None,
    coverage: Coverage | None = None,
) -> dict[str, Any]:
    """The result line of ``episode``'s ``record`` (metrics from ``world``).

    Parameters
    ----------
    job : EvalJob
    world : World the episode ran in (still on that episode)
    episode : the episode
    record : its EpisodeRecord; wall_s : its wall time, seconds
    distractors : int, other same-category objects in the goal's house
    data_hash : str, hash of the episode's data
        (:func:`~t2nav.evaluation.runs.datasets.data_hashes`)
    provenance : dict with ``git_commit`` and ``tree_clean`` (None: both None)
    coverage : the agent map's :class:`~t2nav.evaluation.metrics.redundancy.Coverage`
        (:func:`play`'s); None leaves the area fields None

    Introduced in notebook 06.
    """
    key = episode_key(episode)
    m = record_metrics(world, record)
    kind = stop_kind(record)
    loops = record_loop_truth(record)
    provenance = provenance or {}
    info = getattr(episode, "info", None) or {}
    return make_line(
        episode_id=str(episode.episode_id),
        scene_id=key.rsplit("/", 1)[0],
        object_category=str(getattr(episode, "object_category", "")),
        split=job.split,
        config=job.config,
        config_hash=job.config_hash,
        seed=int(job.seed),
        perception=job.perception,
        recognition=job.recognition,
        loops=job.loops,
        stop_kind=kind,
        **failure_fields(world, episode, record, kind, m),
        loop_detections=loops.detections,
        loop_detections_true=loops.detections_true,
        loop_true_events=len(loops.events),
        loop_events_detected=loops.events_detected,
        loop_true_events_exploring=loops.events_exploring,
        loop_events_detected_exploring=loops.events_detected_exploring,
        loop_detections_true_strict=loops.detections_true_strict,
        loop_true_events_by_mode=loops.events_by_mode,
        **redundancy_fields(record, coverage),
        **detection_fields(record, job.agent_config.tslc.interval_steps),
        distractors=int(distractors),
        lookalike=bool(info.get("lookalike", False)),
        data_hash=str(data_hash),
        git_commit=provenance.get("git_commit"),
        tree_clean=provenance.get("tree_clean"),
        wall_time_s=round(wall_s, 3),
        versions={**package_versions(), **inference_backends(job.agent_config)},
        **{k: _round(v) for k, v in m.items()},
    )


def run_one(
    job,
    world,
    episode,
    distractors: int = 0,
    data_hash: str = "",
    provenance: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Run ``episode`` with a fresh agent in ``world``; return its result line.

    :func:`play` (the agent's map coverage measured), then :func:`result_line`; with
    ``job.log_dir`` the slimmed record is written too
    (:func:`t2nav.evaluation.runs.logs.write_log`). The job is an
    :class:`~t2nav.evaluation.runs.job.EvalJob`, the world built by its ``make_world``.

    Introduced in notebook 06.
    """
    cov: list = []
    _, record, wall = play(job, world, episode, coverage=cov)
    line = result_line(
        job, world, episode, record, wall, distractors, data_hash, provenance, cov[0]
    )
    if job.log_dir:
        write_log(job.log_dir, episode_key(episode), record)
    return line
