"""Run one configuration over a split: parallel, resumable, deterministic result lines.

:func:`evaluate` drives episodes through ``episode_fn(world, episode, agent, seed)``
(default :func:`t2nav.agent.episode.run_episode`) and appends one result line per episode
(:mod:`t2nav.evaluation.runs.lines`, :mod:`t2nav.evaluation.runs.files`). Design choices:

- **Unit of work = one episode.** Each episode gets a fresh agent from ``agent_factory``; the
  world (and its renderer) is built once per worker process (or Dask worker thread) and reused,
  so no agent state can leak from one episode into the next and the result of an episode does
  not depend on which worker ran it or what it ran before.
- **Seeds.** Every episode runs with the job's ``seed`` (the same seed ``t2nav run`` would
  use on that episode alone), recorded in the line.
- **One episode, one line**: :func:`t2nav.evaluation.runs.episode.run_one` (metrics from the
  world, optional logs); the job is an :class:`~t2nav.evaluation.runs.job.EvalJob`, its default
  factories are in :mod:`t2nav.evaluation.runs.worlds`.
- **Resolved configuration**: ``<out>.config.yaml`` beside the result file
  (:mod:`t2nav.evaluation.runs.resolved`), whose values hash to the lines' ``config_hash``.
- **Provenance**: the kit's git commit and whether its tree was clean are read once, when
  :func:`evaluate` starts (:func:`t2nav.evaluation.runs.gitinfo.run_provenance`, the result
  file's folder excluded), and written into every line of the run.
- **Local parallelism** uses ``multiprocessing`` with the ``spawn`` start method (portable,
  and no renderer or torch state is inherited by a fork); results arrive unordered and are
  written as they arrive, so a crash loses only episodes in flight; :func:`finalize` sorts the
  file into split order at the end.
- **Distributed** (``backend="dask"``): the same per-episode function mapped on a
  ``dask.distributed`` client (an address, a ``Client``, or a new ``LocalCluster``); each
  Dask worker thread keeps its own world.

Introduced in notebook 06.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from t2nav.core.jsonio import to_jsonable
from t2nav.evaluation.runs import lines as R
from t2nav.evaluation.runs.datasets import episode_key
from t2nav.evaluation.runs.files import ResultWriter, finalize, read_results
from t2nav.evaluation.runs.gitinfo import run_provenance
from t2nav.evaluation.runs.job import EvalJob
from t2nav.evaluation.runs.resolved import write_resolved

# --------------------------------------------------------------------------- worker state

_STATE = threading.local()


def _world_for(job: EvalJob):
    """The calling thread's world for ``job`` (built once per thread and world setup)."""
    key = (
        job.world_factory,
        json.dumps(to_jsonable(job.world_kwargs), sort_keys=True),
        job.render_ids,
        R.config_hash(job.world_config),
    )
    if getattr(_STATE, "key", None) != key:
        old = getattr(_STATE, "world", None)
        if old is not None:
            old.close()
        _STATE.world = job.make_world()
        _STATE.key = key
    return _STATE.world


def _close_world() -> None:
    old = getattr(_STATE, "world", None)
    if old is not None:
        old.close()
    _STATE.world = None
    _STATE.key = None


def _task(job: EvalJob, task: tuple) -> dict[str, Any]:
    _, episode, distractors, data_hash, provenance = task
    return job.line_fn(job, _world_for(job), episode, distractors, data_hash, provenance)


_POOL_JOB: EvalJob | None = None


def _pool_init(job: EvalJob) -> None:
    global _POOL_JOB
    _POOL_JOB = job


def _pool_task(task: tuple) -> dict[str, Any]:
    assert _POOL_JOB is not None
    return _task(_POOL_JOB, task)


def _run_local(job, tasks, workers):
    if workers == 1:
        try:
            for t in tasks:
                yield _task(job, t)
        finally:
            _close_world()
        return
    ctx = mp.get_context("spawn")
    with ctx.Pool(workers, initializer=_pool_init, initargs=(job,), maxtasksperchild=None) as pool:
        yield from pool.imap_unordered(_pool_task, tasks, chunksize=1)


def _run_dask(job, tasks, client, n_local: int = 1):
    try:
        from dask.distributed import Client, as_completed
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ValueError(
            "backend='dask' needs dask.distributed: pip install 't2nav[distributed]'"
        ) from exc
    own = None
    if client is None or isinstance(client, str):
        # a new local cluster uses processes: simulators and their GL contexts are not
        # guaranteed thread-safe, so each world gets its own process
        if isinstance(client, str):
            own = Client(client)
        else:
            own = Client(
                n_workers=n_local, threads_per_worker=1, processes=True, dashboard_address=None
            )
        client = own
    try:
        futures = client.map(_task, [job] * len(tasks), tasks, pure=False)
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        if own is not None:
            own.close()


# --------------------------------------------------------------------------- the run


def evaluate(
    job: EvalJob,
    episodes: Sequence[Any],
    out_path: str | os.PathLike,
    workers: int = 1,
    backend: str = "local",
    client: Any = None,
    distractors: dict[str, int] | None = None,
    data_hashes: dict[str, str] | None = None,
    progress: bool = True,
    provenance: Any = None,
) -> list[dict[str, Any]]:
    """Run ``episodes`` not yet in ``out_path`` and return all its lines in episode order.

    Parameters
    ----------
    job : EvalJob
    episodes : sequence of Episode (ids must be unique)
    out_path : JSON-lines result file; created, or resumed when it exists
    workers : int, local processes (``backend="local"``)
    backend : "local" or "dask"
    client : for ``"dask"``: a ``dask.distributed.Client``, a scheduler address, or None for
        a new local cluster of ``workers`` single-threaded worker processes
    distractors : {episode key: number of other same-category objects in the scene}
    data_hashes : {episode key: hash of the episode's data}
        (:func:`t2nav.evaluation.runs.datasets.data_hashes`); a finished
        line whose hash differs is refused
    progress : bool, show a tqdm bar with ETA on stderr
    provenance : :class:`t2nav.evaluation.runs.gitinfo.RunProvenance` recorded in the new lines
        (default: read now, changes under ``out_path``'s folder not counted as dirt)

    Raises
    ------
    ValueError
        If ``out_path`` holds lines of another configuration hash or perception, or of
        another result schema, ids repeat, or ``workers`` / ``backend`` are invalid.

    Introduced in notebook 06.
    """
    if int(workers) < 1:
        raise ValueError(f"workers must be >= 1, got {workers!r}")
    if backend not in ("local", "dask"):
        raise ValueError(f"backend must be 'local' or 'dask', got {backend!r}")
    ids = [episode_key(ep) for ep in episodes]
    if len(set(ids)) != len(ids):
        raise ValueError("episodes: (scene, episode id) pairs are not unique")
    out_path = Path(out_path)
    done = read_results(out_path)
    older = sorted({ln["schema"] for ln in done} - {R.SCHEMA_VERSION})
    if older:
        raise ValueError(
            f"{out_path}: holds lines of result schema {older}, not {R.SCHEMA_VERSION}; a"
            " resumed file keeps one schema: use another --out or delete the file"
        )
    bad = sorted({ln["config_hash"] for ln in done} - {job.config_hash})
    if bad:
        raise ValueError(
            f"{out_path}: holds results of configuration hash {bad}, not {job.config_hash};"
            " use another --out or delete the file"
        )
    other = sorted({str(ln.get("perception")) for ln in done} - {job.perception})
    if other:
        raise ValueError(
            f"{out_path}: holds results of perception {other}, not "
            f"{job.perception!r}; use another --out"
        )
    data_hashes = data_hashes or {}
    stale = [
        R.line_key(ln)
        for ln in done
        if ln.get("data_hash", "") != data_hashes.get(R.line_key(ln), "")
    ]
    if stale:
        raise ValueError(
            f"{out_path}: {len(stale)} finished episodes (e.g. {stale[0]}) were run on other "
            "episode or house data than the split now holds; delete the file to rerun"
        )
    write_resolved(out_path, job)
    finished = {R.line_key(ln) for ln in done}
    distractors = distractors or {}
    prov = provenance if provenance is not None else run_provenance([out_path.parent])
    prov_d = {"git_commit": prov.git_commit, "tree_clean": prov.tree_clean}
    tasks = [
        (i, ep, int(distractors.get(key, 0)), str(data_hashes.get(key, "")), prov_d)
        for i, (key, ep) in enumerate(zip(ids, episodes))
        if key not in finished
    ]
    if tasks:
        bar = tqdm(
            total=len(ids),
            initial=len(ids) - len(tasks),
            unit="ep",
            disable=not progress,
            desc=f"{job.config} ({backend}, {workers if backend == 'local' else 'dask'})",
        )
        stream = (
            _run_local(job, tasks, int(workers))
            if backend == "local"
            else _run_dask(job, tasks, client, int(workers))
        )
        try:
            with ResultWriter(out_path) as writer:
                for line in stream:
                    writer.write(line)
                    bar.update(1)
        finally:
            bar.close()
    return finalize(out_path, ids) if out_path.exists() else []
