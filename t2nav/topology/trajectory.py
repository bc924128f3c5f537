"""The loop detector's trajectory buffer: poses fed step by step, and the signature schedule.

Choices
-------
- :meth:`TrajectoryBuffer.add` is incremental: a (3,) pose is appended; an (m, 3) array is
  read as the WHOLE trajectory so far, and only its rows beyond those already seen are
  appended (earlier rows are not re-read; an array shorter than the stored trajectory raises
  ValueError). Every pose is embedded once, with :func:`t2nav.topology.embed`, when it arrives.
- Schedule (:meth:`TrajectoryBuffer.due`): a signature is due when ``step % interval_steps
  == 0`` and at least ``min_poses`` poses are stored; ``step`` defaults to the index of the
  newest pose.
- Modes (errata 7). ``cumulative``: the signature reads the whole trajectory, as Algorithm 1
  is written; a stored signature is the diagram of the trajectory up to that time.
  ``window``: it reads the last ``window_poses`` poses, as the authors' code does (30), so it
  compares recent segments with earlier segments and only sees loops closed inside a window.
  ``segments`` (issue 27): it reads the last ``segment_poses`` poses, and the detector compares
  it only with stored segments that END BEFORE it begins (:meth:`TrajectoryBuffer.span`), so a
  detection means that this stretch resembles an earlier, disjoint stretch. A cumulative
  diagram, by contrast, contains its previous one: when the last 10 steps added no cycle the
  two diagrams are equal and match at distance 0 (notebook 03).
- ``reduction="epsnet"`` (cumulative mode only) replaces the poses by a greedy eps-net in the
  embedded space (:class:`t2nav.topology.embedding.EpsNet`), built incrementally (radius
  ``epsnet_radius_m``; when the net would exceed ``epsnet_cap`` points the radius is
  multiplied by ``epsnet_growth`` and the net rebuilt over the whole trajectory). It changes
  the diagrams by at most 2 eps in bottleneck distance; its agreement with the exact mode is
  measured in ``bench/tslc_bench.py``.
"""

from __future__ import annotations

import numpy as np

from t2nav.topology.config import TSLCConfig
from t2nav.topology.embedding import EpsNet, check_poses, embed


class TrajectoryBuffer:
    """The poses seen so far, their embedding, the eps-net and the signature schedule.

    Introduced in notebook 03.

    Parameters
    ----------
    config : TSLCConfig

    Attributes
    ----------
    net : EpsNet or None
        The incremental eps-net (cumulative mode with ``reduction="epsnet"`` only).
    epsnet_rebuilds : int
        How often the net's radius grew.
    """

    def __init__(self, config: TSLCConfig) -> None:
        self.config = config
        self._poses = np.empty((64, 3))
        self._z = np.empty((64, 3))
        self._n = 0
        use_net = config.reduction == "epsnet" and config.mode == "cumulative"
        self.net = EpsNet(config.epsnet_radius_m, 3) if use_net else None
        self.epsnet_rebuilds = 0

    def __len__(self) -> int:
        return self._n

    @property
    def poses(self) -> np.ndarray:
        """(n, 3) float array of the poses seen so far, metres and radians."""
        return self._poses[: self._n]

    @property
    def position(self) -> np.ndarray:
        """(2,) float array, the (x, y) of the newest pose, metres (a copy)."""
        return self._poses[self._n - 1, :2].copy()

    def add(self, poses) -> None:
        """Append a (3,) pose, or the rows of the (m, 3) whole trajectory not yet seen."""
        arr = np.asarray(poses, dtype=float)
        if arr.ndim == 1:
            new = arr.reshape(1, -1)
        else:
            full = check_poses(arr, "poses")
            if full.shape[0] < self._n:
                raise ValueError(
                    f"poses has {full.shape[0]} rows but {self._n} poses were already seen; "
                    "pass the whole trajectory or a single (3,) pose"
                )
            new = full[self._n :]
        if new.shape[0] == 0:
            return
        z = embed(new, self.config.r)
        start, need = self._n, self._n + new.shape[0]
        if need > self._poses.shape[0]:
            cap = max(need, 2 * self._poses.shape[0])
            self._poses = np.vstack([self._poses[:start], np.empty((cap - start, 3))])
            self._z = np.vstack([self._z[:start], np.empty((cap - start, 3))])
        self._poses[start:need] = new
        self._z[start:need] = z
        self._n = need
        if self.net is not None:
            for i in range(start, need):
                self._add_to_net(i)

    def _add_to_net(self, i: int) -> None:
        cfg = self.config
        if not self.net.add(i, self._z[i]):
            return
        while len(self.net) > cfg.epsnet_cap:  # grow the radius and rebuild in order
            eps = self.net.eps * cfg.epsnet_growth
            self.net = EpsNet.greedy(self._z[: i + 1], eps, max_points=cfg.epsnet_cap + 1)
            self.epsnet_rebuilds += 1

    def due(self, step: int | None = None) -> int | None:
        """``step`` if a signature is due at it, else None.

        Parameters
        ----------
        step : int, optional
            The agent's step counter; defaults to the index of the newest pose.
        """
        step = self._n - 1 if step is None else int(step)
        cfg = self.config
        if step % cfg.interval_steps != 0 or self._n < max(cfg.min_poses, 1):
            return None
        return step

    def span(self) -> tuple[int, int]:
        """(first, last) pose indices of the stretch the next signature reads."""
        cfg = self.config
        first = 0
        if cfg.mode == "window":
            first = max(0, self._n - cfg.window_poses)
        elif cfg.mode == "segments":
            first = max(0, self._n - cfg.segment_poses)
        return first, self._n - 1

    def points(self) -> np.ndarray:
        """(m, 3) embedded points the next signature reads (mode and reduction applied)."""
        if self.config.mode in ("window", "segments"):
            first, last = self.span()
            return self._z[first : last + 1]
        if self.net is not None:
            return self._z[self.net.indices]
        return self._z[: self._n]
