"""Episode logs on disk: one slimmed :class:`~t2nav.core.record.EpisodeRecord` per episode.

The runner writes them when ``EvalJob.log_dir`` is set; the figures read them back as typed
records (:func:`read_log`), so trajectories and frontier goals are read by field name.

- **Format**: gzipped JSON of :meth:`EpisodeRecord.to_dict` (sorted keys, gzip ``mtime`` 0),
  one file per episode, ``<log_dir>/<scene>__<episode id>.json.gz`` (:func:`log_path`).
- **Slim** (:func:`slim_record`): world positions rounded to 0.1 mm; per-step beliefs and
  per-step part timings and the final scene-graph snapshot dropped. What the figures and
  notebook 08 use stays: positions, actions, per-step poses, targets and sub-goals (hence the
  frontier goals, :meth:`AgentLog.frontier_goals`), loop detections and verifications.

Introduced in notebook 08.
"""

from __future__ import annotations

import dataclasses
import gzip
import json
import os
from pathlib import Path

import numpy as np

from t2nav.core.record import EpisodeRecord

#: Decimals kept of the world positions in a log (0.1 mm).
POSITION_DECIMALS = 4


def slim_record(record: EpisodeRecord) -> EpisodeRecord:
    """A copy of ``record`` without what the figures never read (a few kB per episode).

    Introduced in notebook 08.
    """
    steps = [dataclasses.replace(s, beliefs={}, ms={}) for s in record.agent.steps]
    agent = dataclasses.replace(record.agent, steps=steps, scene_graph=None)
    positions = np.round(record.positions, POSITION_DECIMALS)
    return dataclasses.replace(record, positions=positions, agent=agent)


def log_path(log_dir: str | Path, key: str) -> Path:
    """File of the episode log with episode key ``key`` under ``log_dir``.

    ``key`` is :func:`t2nav.evaluation.runs.datasets.episode_key`'s ``"<scene>/<episode id>"``.

    Introduced in notebook 08.
    """
    return Path(log_dir) / (key.replace("/", "__") + ".json.gz")


def write_log(log_dir: str | Path, key: str, record: EpisodeRecord) -> Path:
    """Write :func:`slim_record` of ``record`` to :func:`log_path` atomically; return the path.

    Introduced in notebook 08.
    """
    path = log_path(log_dir, key)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(slim_record(record).to_dict(), sort_keys=True)
    tmp = path.with_name(path.name + ".tmp")
    with gzip.GzipFile(tmp, "wb", mtime=0) as fh:
        fh.write(text.encode("utf-8"))
    os.replace(tmp, path)
    return path


def read_log(path: str | Path) -> EpisodeRecord:
    """Read an episode log written by :func:`write_log`.

    Raises
    ------
    ValueError
        If the file holds no episode record of this kit's record schema (names the file).

    Introduced in notebook 08.
    """
    with gzip.open(path, "rt", encoding="utf-8") as fh:
        doc = json.load(fh)
    return EpisodeRecord.from_dict(doc, source=str(path))
