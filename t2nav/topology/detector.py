"""Algorithm 1: the TSLC loop detector (paper section 4.3, Algorithm 1).

Usage: ``det = LoopDetector.from_config(cfg)`` then, every agent step,
``detected, match, confidence = det.update(pose, step)``.

The detector feeds its :class:`~t2nav.topology.trajectory.TrajectoryBuffer` (poses, embedding,
eps-net, schedule; the choices about modes and reductions are listed there), and when a
signature is due it computes PD1 and the exact landscape, finds the best stored candidate
(:func:`t2nav.topology.matching.best_match`), stores the new signature and decides.

Choices
-------
- Everything is deterministic: no randomness, stable sorts, ties go to the lowest index.
  Calls at steps without a signature cost tens of microseconds (embedding, checks).
- Two rules the paper leaves out, without which the literal algorithm fires on every straight
  corridor (two empty diagrams are at distance 0 and the previous signature, 10 steps =
  2.5 m back, is always within R_search): a detection needs at least ``min_features`` points
  in the current PD1 **and** in the stored candidate's PD1, and the last
  ``exclude_recent_signatures`` stored signatures (30 steps at 3, which also makes
  consecutive windows disjoint) are never candidates. Both diagrams must carry features: a
  nearly empty current diagram is close in W2 to an empty stored one (its distance is the
  current diagram's own small norm), which is how an agent that had only turned on the spot
  at step 10 was "recognised" 2.7 m away at t = 80, 90, 100 (notebook 05's old run, d = 0.194,
  confidence 0.9075). ``min_features=0, exclude_recent_signatures=0`` is the literal
  algorithm (tested to fire on a straight corridor).
- ``mode = "segments"`` (issue 27) adds the non-overlap rule: the current stretch (the last
  ``segment_poses`` poses) is compared only with stored stretches that end before it begins,
  the paper's "current trajectory segments" against "historical segments". Cumulative mode
  stays (the shipped lines ran it); its detections mostly mean "the diagram has not changed
  since the previous signature" (:mod:`t2nav.topology.diagnostics` measures that).
- R_search (not given by the paper) is 3 m, distances are measured between the (x, y) of the
  current pose and the pose at which a signature was stored.
- ``confidence`` is exp(-d_min / theta_W) for a detection and 0.0 otherwise (Algorithm 1 also
  returns the sub-threshold value; it carries no decision and computing it would forbid the
  pruning of :mod:`t2nav.topology.matching`). The result (detected, index, confidence) is
  bit-identical to the full scan (``prune_with_bounds=False``).
- W2 to stored diagrams with at most one point is computed for all of them at once
  (:func:`t2nav.topology.w2_to_points`, equal to :func:`t2nav.topology.w2` to the last bit).
- The eps-net defaults (0.3 m, at most 150 points, radius x1.25 when full) were picked with
  ``bench/tslc_bench.py``: 150 rather than 200 points keeps a call at n = 2000 at 6-11 ms
  on the shared 2-core machine (median 10.7 ms in the review run of 2026-12-12, with other
  jobs running; the landscape distances to ~70 candidates take 2-6 ms of it); it left every
  detected/not-detected decision unchanged on the benchmark's trajectories, while the matched
  index (often one of several near-identical cumulative signatures) agreed in about 82-86% of
  calls (85.4% in that run).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from t2nav.topology.config import TSLCConfig
from t2nav.topology.landscapes import PLLandscape, landscape, pl_difference_many, pl_landscape
from t2nav.topology.matching import best_match, combined_distance, w2_lower_bound
from t2nav.topology.persistence import pd1
from t2nav.topology.trajectory import TrajectoryBuffer
from t2nav.topology.wasserstein import diagram_norm, w2, w2_to_points


class LoopResult(NamedTuple):
    """What :meth:`LoopDetector.update` returns; unpacks as (detected, match, confidence).

    Introduced in notebook 03.
    """

    detected: bool
    match: dict | None
    confidence: float


NO_LOOP = LoopResult(False, None, 0.0)


@dataclass(frozen=True)
class Signature:
    """A stored topological signature T = (PD1^f, Lambda) with its position.

    Attributes
    ----------
    diagram : (k, 2) float array of (birth, death), metres
    landscape : PLLandscape, exact layers
    position : (2,) float array, metres
    step : int
    w2_norm, landscape_norm : float
        Distances to the empty diagram / zero landscape, metres and metres^(3/2).
    first, last : int
        Pose indices of the stretch the diagram was computed from (-1: not recorded).

    Introduced in notebook 03.
    """

    diagram: np.ndarray
    landscape: PLLandscape
    position: np.ndarray
    step: int
    w2_norm: float
    landscape_norm: float
    first: int = -1
    last: int = -1


class LoopDetector:
    """Topological loop-closure detector (Algorithm 1), incremental and deterministic.

    Introduced in notebook 03.

    Parameters
    ----------
    config : TSLCConfig, optional
    **overrides
        Fields of ``config`` to replace, e.g. ``mode="window"``.

    Attributes
    ----------
    trajectory : TrajectoryBuffer
    signatures : list of Signature, oldest first
    history : list of (step, (2,) position, LoopResult), one per signature step
    """

    def __init__(self, config: TSLCConfig | None = None, **overrides) -> None:
        cfg = config if config is not None else TSLCConfig()
        self.config = replace(cfg, **overrides) if overrides else cfg
        self.reset()

    @classmethod
    def from_config(cls, config: TSLCConfig) -> LoopDetector:
        """Build a detector from a :class:`TSLCConfig`."""
        return cls(config)

    def reset(self) -> None:
        """Forget the trajectory and every stored signature."""
        self.trajectory = TrajectoryBuffer(self.config)
        self.signatures: list[Signature] = []
        self._pos = np.empty((0, 2))
        self._nw = np.empty(0)
        self._size = np.empty(0, dtype=int)
        self._one = np.empty((0, 2))
        self._last = np.empty(0, dtype=int)
        self._counts = {"signatures": 0, "candidates": 0, "exact_w2": 0}
        self.history: list[tuple[int, np.ndarray, LoopResult]] = []

    @property
    def stats(self) -> dict[str, int]:
        """Counts: ``signatures``, ``candidates``, ``exact_w2`` solves, ``epsnet_rebuilds``."""
        return {**self._counts, "epsnet_rebuilds": self.trajectory.epsnet_rebuilds}

    @property
    def poses(self) -> np.ndarray:
        """(n, 3) float array of the poses seen so far."""
        return self.trajectory.poses

    def signature_points(self) -> np.ndarray:
        """(m, 3) embedded points the next signature reads (mode and reduction applied)."""
        return self.trajectory.points()

    # ------------------------------------------------------------------ signatures
    def diagram(self, points: np.ndarray) -> np.ndarray:
        """Filtered PD1 of (m, 3) embedded points with this detector's settings."""
        return pd1(points, max_edge=self.config.eps_max_m, tau_p=self.config.tau_p)

    def make_signature(self, diagram, position, step: int = -1, span=(-1, -1)) -> Signature:
        """Wrap a filtered PD1 as a :class:`Signature` (exact landscape and both norms);
        ``span`` is the (first, last) pose indices it was computed from."""
        cfg = self.config
        dgm = np.asarray(diagram, dtype=float).reshape(-1, 2)
        lam = pl_landscape(dgm, cfg.landscape_layers, cfg.landscape_t_min_m, cfg.eps_max_m)
        pos = np.asarray(position, dtype=float).reshape(2)
        first, last = (int(v) for v in span)
        return Signature(dgm, lam, pos, int(step), diagram_norm(dgm), lam.norm, first, last)

    def add_signature(self, signature: Signature) -> None:
        """Store a signature (``update`` does this itself; useful to seed a memory)."""
        self.signatures.append(signature)
        self._pos = np.vstack([self._pos, signature.position[None, :]])
        self._nw = np.append(self._nw, signature.w2_norm)
        size = signature.diagram.shape[0]
        self._size = np.append(self._size, size)
        self._last = np.append(self._last, signature.last)
        one = signature.diagram[0] if size == 1 else np.full(2, np.nan)
        self._one = np.vstack([self._one, one[None, :]])

    def stored_landscape(self, index: int) -> np.ndarray:
        """(k, resolution) grid landscape of stored signature ``index`` (for plots)."""
        cfg = self.config
        return landscape(
            self.signatures[index].diagram,
            cfg.landscape_layers,
            cfg.landscape_t_min_m,
            cfg.eps_max_m,
            cfg.landscape_resolution,
        )

    # ------------------------------------------------------------------ distances
    def distance(self, a: Signature, b: Signature) -> float:
        """Combined distance 0.7 W2 + 0.3 L between two signatures."""
        l2, _ = self.landscape_terms(a, [b])
        cfg = self.config
        return combined_distance(self.w2_pair(a, b), l2[0], cfg.w2_weight, cfg.landscape_weight)

    def landscape_terms(self, cur: Signature, others) -> tuple[np.ndarray, np.ndarray]:
        """Exact landscape (L2, sup) distances from ``cur`` to each signature of ``others``."""
        return pl_difference_many(cur.landscape, [o.landscape for o in others])

    def w2_pair(self, a: Signature, b: Signature) -> float:
        """W2 between the diagrams of two signatures."""
        return w2(a.diagram, b.diagram)

    def small_w2(self, cur: Signature, cand: np.ndarray) -> np.ndarray:
        """(c,) W2 from ``cur`` to the candidates with at most one diagram point, in one
        vectorised pass (NaN for the others)."""
        out = np.full(cand.size, np.nan)
        sizes = self._size[cand]
        out[sizes == 0] = cur.w2_norm
        one = np.flatnonzero(sizes == 1)
        if one.size and cur.diagram.shape[0]:
            out[one] = w2_to_points(cur.diagram, self._one[cand[one]])
        return out

    def match(self, cur: Signature) -> tuple[float, int]:
        """Best stored candidate for ``cur``: (d_min, index), or (inf, -1) if none qualifies.

        Candidates are the stored signatures, but the last ``exclude_recent_signatures``,
        within ``r_search_m`` of ``cur`` and with at least ``min_features`` points (as
        ``cur`` itself must have); in ``segments`` mode also only those whose stretch ended
        before ``cur``'s began (``last < cur.first``). All their landscape distances are
        computed at once (exactly); W2 is solved only where
        :func:`~t2nav.topology.matching.best_match` needs it.
        """
        cfg = self.config
        n_old = len(self.signatures) - cfg.exclude_recent_signatures
        if n_old <= 0 or cur.diagram.shape[0] < cfg.min_features:
            return np.inf, -1
        d2 = np.sum((self._pos[:n_old] - cur.position) ** 2, axis=1)
        ok = (d2 <= cfg.r_search_m**2) & (self._size[:n_old] >= cfg.min_features)
        if cfg.mode == "segments":  # only stretches that end before this one begins
            ok &= self._last[:n_old] < cur.first
        cand = np.flatnonzero(ok)
        self._counts["candidates"] += int(cand.size)
        if cand.size == 0:
            return np.inf, -1
        l2, sup = self.landscape_terms(cur, [self.signatures[j] for j in cand])
        known = self.small_w2(cur, cand)
        unknown = np.isnan(known)
        bound = np.where(unknown, w2_lower_bound(self._nw[cand], cur.w2_norm, sup), known)

        def w2_at(pos: int) -> float:
            if not unknown[pos]:
                return float(known[pos])
            self._counts["exact_w2"] += 1
            return self.w2_pair(cur, self.signatures[int(cand[pos])])

        return best_match(cand, l2, bound, w2_at, cfg)

    # ------------------------------------------------------------------ the step
    def update(self, poses, step: int | None = None) -> LoopResult:
        """Feed the newest pose (or the whole trajectory so far) and run Algorithm 1 if due.

        Introduced in notebook 03.

        Parameters
        ----------
        poses : (3,) float array of (x, y, theta) to append, or (m, 3) float array, the
            whole trajectory so far (only rows beyond those already seen are appended)
        step : int, optional
            The agent's step counter; a signature is computed when ``step % interval == 0``.
            Defaults to the index of the newest pose.

        Returns
        -------
        LoopResult
            ``(detected, match, confidence)``; ``match`` is None or a dict with ``index``
            (into :attr:`signatures`), ``position`` ((2,) metres), ``step``, ``distance``.
        """
        self.trajectory.add(poses)
        due = self.trajectory.due(step)
        if due is None:
            return NO_LOOP
        cfg = self.config
        dgm = self.diagram(self.trajectory.points())
        cur = self.make_signature(dgm, self.trajectory.position, due, self.trajectory.span())
        self._counts["signatures"] += 1
        d_min, j = self.match(cur)
        self.add_signature(cur)
        if j < 0 or not d_min < cfg.theta_w:
            result = NO_LOOP
        else:
            other = self.signatures[j]
            info = {"index": j, "position": other.position.copy(), "step": other.step}
            info["distance"] = float(d_min)
            result = LoopResult(True, info, float(np.exp(-d_min / cfg.theta_w)))
        self.history.append((due, cur.position, result))
        return result
