"""Algorithm 1: the TSLC loop detector (paper section 4.3, Algorithm 1).

Usage: ``det = LoopDetector.from_config(cfg)`` then, every agent step,
``detected, match, confidence = det.update(pose, step)``.

Choices
-------
- ``update`` is incremental: a (3,) pose is appended; an (m, 3) array is read as the WHOLE
  trajectory so far, and only its rows beyond those already seen are appended (earlier rows
  are not re-read, an array shorter than the stored trajectory raises ValueError). Calls at
  other steps cost a few microseconds. A signature is computed when ``step % interval == 0``
  and at least ``min_poses`` poses are stored; ``step`` defaults to the index of the newest
  pose. Everything is deterministic: no randomness, stable sorts, ties go to the lowest index.
- Modes (errata 7). ``cumulative``: the signature reads the whole trajectory, as Algorithm 1
  is written; a stored signature is the diagram of the trajectory up to that time.
  ``window``: it reads the last ``window_poses`` poses, as the authors' code does (30), so it
  compares recent segments with earlier segments and only sees loops closed inside a window.
- ``reduction="epsnet"`` (cumulative mode only) replaces the poses by a greedy eps-net in the
  embedded space, built incrementally (radius ``epsnet_radius_m``; when the net would exceed
  ``epsnet_cap`` points the radius is multiplied by ``epsnet_growth`` and the net rebuilt).
  It changes the diagrams by at most 2 eps in bottleneck distance; its agreement with the
  exact mode is measured in ``bench/tslc_bench.py``.
- Two rules the paper leaves out, without which the literal algorithm fires on every straight
  corridor (two empty diagrams are at distance 0 and the previous signature, 10 steps =
  2.5 m back, is always within R_search): a detection needs at least ``min_features`` points
  in the current PD1, and the last ``exclude_recent_signatures`` stored signatures (3, i.e.
  30 steps, which also makes consecutive windows disjoint) are never candidates.
  ``min_features=0, exclude_recent_signatures=0`` is the literal algorithm (tested to fire on
  a straight corridor).
- R_search (not given by the paper) is 3 m, distances are measured between the (x, y) of the
  current pose and the pose at which a signature was stored.
- d = 0.7 W2 + 0.3 L with L the exact function-norm landscape distance over [0, eps_max]
  with 3 layers (see :mod:`t2nav.topology.matching`). detected iff d_min < theta_W.
  ``confidence`` is exp(-d_min / theta_W) for a detection and 0.0 otherwise (Algorithm 1 also
  returns the sub-threshold value; it carries no decision and computing it would forbid the
  pruning below).
- Pruning: the exact landscape distances L_j to all candidates are computed in one
  vectorised pass; then, with N the W2 norm of a diagram, W2 >= max(|N_a - N_b|,
  sup_t |Lambda_a - Lambda_b|) (triangle inequality; landscape stability, since W2 is at
  least the bottleneck distance), so d_j >= 0.7 max(...) + 0.3 L_j. Candidates are visited in
  increasing lower bound and the search stops once the bound reaches theta_W or the best
  (d, index) so far (a 1e-9 relative slack guards against rounding). The result
  (detected, index, confidence) is bit-identical to the full scan (``prune_with_bounds=False``).
- The eps-net defaults (0.3 m, at most 150 points, radius x1.25 when full) were picked with
  ``bench/tslc_bench.py``: 150 rather than 200 points keeps a call at n = 2000 at 6-11 ms
  on the shared 2-core machine (median 10.7 ms in the review run of 2026-12-12, with other
  jobs running; the landscape distances to ~70 candidates take 2-6 ms of it); it left every
  detected/not-detected decision unchanged on the benchmark's trajectories, while the matched
  index (often one of several near-identical cumulative signatures) agreed in about 82-86% of
  calls (85.4% in that run).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from t2nav.topology.config import TSLCConfig
from t2nav.topology.embedding import check_poses
from t2nav.topology.matching import (
    PLLandscape,
    _w2,
    diagram_norm,
    landscape,
    pl_difference_many,
    pl_landscape,
)
from t2nav.topology.persistence import pd1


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

    Introduced in notebook 03.
    """

    diagram: np.ndarray
    landscape: PLLandscape
    position: np.ndarray
    step: int
    w2_norm: float
    landscape_norm: float


class LoopDetector:
    """Topological loop-closure detector (Algorithm 1), incremental and deterministic.

    Introduced in notebook 03.

    Parameters
    ----------
    config : TSLCConfig, optional
    **overrides
        Fields of ``config`` to replace, e.g. ``mode="window"``.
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
        self._poses = np.empty((64, 3))
        self._z = np.empty((64, 3))
        self._n = 0
        self._net: list[int] = []
        self._netz = np.empty((self.config.epsnet_cap + 1, 3))
        self._net_eps = self.config.epsnet_radius_m
        self.signatures: list[Signature] = []
        self._pos = np.empty((0, 2))
        self._nw = np.empty(0)
        self._nl = np.empty(0)
        self._size = np.empty(0, dtype=int)
        self._one = np.empty((0, 2))
        self.stats = {"signatures": 0, "candidates": 0, "exact_w2": 0, "epsnet_rebuilds": 0}
        self.history: list[tuple[int, np.ndarray, LoopResult]] = []  # (step, xy, result)

    # ------------------------------------------------------------------ trajectory
    @property
    def poses(self) -> np.ndarray:
        """(n, 3) float array of the poses seen so far."""
        return self._poses[: self._n]

    def _append(self, new: np.ndarray) -> None:
        need = self._n + new.shape[0]
        if need > self._poses.shape[0]:
            cap = max(need, 2 * self._poses.shape[0])
            self._poses = np.vstack([self._poses[: self._n], np.empty((cap - self._n, 3))])
            self._z = np.vstack([self._z[: self._n], np.empty((cap - self._n, 3))])
        z = np.column_stack([new[:, 0], new[:, 1], self.config.r * np.sin(new[:, 2])])
        self._poses[self._n : need] = new
        self._z[self._n : need] = z
        start = self._n
        self._n = need
        if self.config.reduction == "epsnet" and self.config.mode == "cumulative":
            for i in range(start, need):
                self._net_add(i)

    def _append_one(self, pose: np.ndarray) -> None:
        i = self._n
        self._poses[i] = pose
        self._z[i, 0] = pose[0]
        self._z[i, 1] = pose[1]
        self._z[i, 2] = self.config.r * math.sin(pose[2])
        self._n = i + 1
        if self.config.reduction == "epsnet" and self.config.mode == "cumulative":
            self._net_add(i)

    def _net_add(self, i: int) -> None:
        cfg = self.config
        m = len(self._net)
        if m and np.min(np.sum((self._netz[:m] - self._z[i]) ** 2, axis=1)) <= self._net_eps**2:
            return
        self._netz[m] = self._z[i]
        self._net.append(i)
        while len(self._net) > cfg.epsnet_cap:  # grow the radius and rebuild in order
            self._net_eps *= cfg.epsnet_growth
            self.stats["epsnet_rebuilds"] += 1
            eps2 = self._net_eps**2
            self._net = [0]
            self._netz[0] = self._z[0]
            for j in range(1, i + 1):
                q = self._z[j]
                k = len(self._net)
                if np.min(np.sum((self._netz[:k] - q) ** 2, axis=1)) > eps2:
                    self._netz[k] = q
                    self._net.append(j)
                    if k + 1 > cfg.epsnet_cap:
                        break

    def signature_points(self) -> np.ndarray:
        """(m, 3) embedded points the next signature reads (mode and reduction applied)."""
        cfg = self.config
        if cfg.mode == "window":
            return self._z[max(0, self._n - cfg.window_poses) : self._n]
        if cfg.reduction == "epsnet":
            return self._z[self._net]
        return self._z[: self._n]

    # ------------------------------------------------------------------ signatures
    def diagram(self, points: np.ndarray) -> np.ndarray:
        """Filtered PD1 of (m, 3) embedded points with this detector's settings."""
        return pd1(points, max_edge=self.config.eps_max_m, tau_p=self.config.tau_p)

    def make_signature(self, diagram, position, step: int = -1) -> Signature:
        """Wrap a filtered PD1 as a :class:`Signature` (exact landscape and both norms)."""
        cfg = self.config
        dgm = np.asarray(diagram, dtype=float).reshape(-1, 2)
        lam = pl_landscape(dgm, cfg.landscape_layers, cfg.landscape_t_min_m, cfg.eps_max_m)
        pos = np.asarray(position, dtype=float).reshape(2)
        return Signature(dgm, lam, pos, int(step), diagram_norm(dgm), lam.norm)

    def add_signature(self, signature: Signature) -> None:
        """Store a signature (``update`` does this itself; useful to seed a memory)."""
        self.signatures.append(signature)
        self._pos = np.vstack([self._pos, signature.position[None, :]])
        self._nw = np.append(self._nw, signature.w2_norm)
        self._nl = np.append(self._nl, signature.landscape_norm)
        size = signature.diagram.shape[0]
        self._size = np.append(self._size, size)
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

    def distance(self, a: Signature, b: Signature) -> float:
        """Combined distance 0.7 W2 + 0.3 L between two signatures."""
        l2, _ = self.landscape_terms(a, [b])
        return self.config.w2_weight * self.w2_pair(a, b) + self.config.landscape_weight * l2[0]

    def landscape_terms(self, cur: Signature, others) -> tuple[np.ndarray, np.ndarray]:
        """Exact landscape (L2, sup) distances from ``cur`` to each signature of ``others``."""
        return pl_difference_many(cur.landscape, [o.landscape for o in others])

    def w2_pair(self, a: Signature, b: Signature) -> float:
        """W2 between the diagrams of two signatures."""
        return _w2(a.diagram, b.diagram)

    def match(self, cur: Signature) -> tuple[float, int]:
        """Best stored candidate for ``cur``: (d_min, index), or (inf, -1) if none qualifies.

        All landscape distances to the candidates are computed at once (exactly); W2 is then
        solved in increasing order of the lower bound 0.7 max(|N_a - N_b|, sup|dLambda|) + 0.3 L
        until the bound reaches theta_W or the best (d, index) so far. With pruning on, d_min
        is exact whenever d_min < theta_W (otherwise it may be inf).
        """
        cfg = self.config
        n_old = len(self.signatures) - cfg.exclude_recent_signatures
        if n_old <= 0 or cur.diagram.shape[0] < cfg.min_features:
            return np.inf, -1
        d2 = np.sum((self._pos[:n_old] - cur.position) ** 2, axis=1)
        cand = np.flatnonzero(d2 <= cfg.r_search_m**2)
        self.stats["candidates"] += int(cand.size)
        if cand.size == 0:
            return np.inf, -1
        l2, sup = self.landscape_terms(cur, [self.signatures[j] for j in cand])
        land = cfg.landscape_weight * l2
        known = self.small_w2(cur, cand)
        best_d, best_j = np.inf, -1
        if not cfg.prune_with_bounds:
            for pos, j in enumerate(cand):
                d = cfg.w2_weight * self._w2_at(cur, int(j), known[pos]) + land[pos]
                if d < best_d:
                    best_d, best_j = d, int(j)
            return best_d, best_j
        lb_w2 = np.where(
            np.isnan(known), np.maximum(np.abs(self._nw[cand] - cur.w2_norm), sup), known
        )
        lb = cfg.w2_weight * lb_w2 + land
        lb = np.maximum(lb - 1e-9 * (1.0 + lb), 0.0)  # guard against rounding
        for pos in np.lexsort((cand, lb)):
            j = int(cand[pos])
            if lb[pos] >= cfg.theta_w or (lb[pos], j) > (best_d, best_j):
                break
            d = cfg.w2_weight * self._w2_at(cur, j, known[pos]) + land[pos]
            if (d, j) < (best_d, best_j):
                best_d, best_j = d, j
        return best_d, best_j

    def small_w2(self, cur: Signature, cand: np.ndarray) -> np.ndarray:
        """W2 from ``cur`` to candidates with at most one diagram point, in one vectorised
        pass (NaN for the others); the same plan and sums as :func:`~matching.w2`."""
        out = np.full(cand.size, np.nan)
        sizes = self._size[cand]
        out[sizes == 0] = cur.w2_norm
        one = np.flatnonzero(sizes == 1)
        a = cur.diagram
        if one.size and a.shape[0]:
            b = self._one[cand[one]]
            da = (a[:, 1] - a[:, 0]) ** 2 / 2.0
            db = (b[:, 1] - b[:, 0]) ** 2 / 2.0
            diff0 = b[:, None, 0] - a[None, :, 0]  # (candidates, points of cur)
            diff1 = b[:, None, 1] - a[None, :, 1]
            sq = diff0 * diff0 + diff1 * diff1
            reduced = np.minimum(sq - da[None, :] - db[:, None], 0.0)
            best = np.argmin(reduced, axis=1)  # first minimum, as w2
            rows = np.arange(one.size)
            matched = reduced[rows, best] < 0.0
            free_a = np.ones(reduced.shape, dtype=bool)
            free_a[rows[matched], best[matched]] = False
            total = np.where(matched, sq[rows, best], 0.0)
            total = total + np.where(free_a, da[None, :], 0.0).sum(axis=1)
            total = total + np.where(matched, 0.0, db)
            out[one] = np.sqrt(total)
        return out

    def _w2_at(self, cur: Signature, j: int, known: float) -> float:
        if not np.isnan(known):
            return float(known)
        self.stats["exact_w2"] += 1
        return self.w2_pair(cur, self.signatures[j])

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
        arr = np.asarray(poses, dtype=float)
        if arr.shape == (3,) and self._n < self._poses.shape[0] and math.isfinite(arr.sum()):
            self._append_one(arr)  # the every-step fast path
            new = arr[:0].reshape(0, 3)
        elif arr.ndim == 1:
            new = check_poses(arr.reshape(1, -1), "poses")
        else:
            full = check_poses(arr, "poses")
            if full.shape[0] < self._n:
                raise ValueError(
                    f"poses has {full.shape[0]} rows but {self._n} poses were already seen; "
                    "pass the whole trajectory or a single (3,) pose"
                )
            new = full[self._n :]
        if new.shape[0]:
            self._append(new)
        if step is None:
            step = self._n - 1
        cfg = self.config
        if int(step) % cfg.interval_steps != 0 or self._n < max(cfg.min_poses, 1):
            return NO_LOOP
        return self._signature_step(int(step))

    def _signature_step(self, step: int) -> LoopResult:
        cfg = self.config
        dgm = self.diagram(self.signature_points())
        cur = self.make_signature(dgm, self._poses[self._n - 1, :2], step)
        self.stats["signatures"] += 1
        d_min, j = self.match(cur)
        self.add_signature(cur)
        if j < 0 or not d_min < cfg.theta_w:
            result = NO_LOOP
        else:
            other = self.signatures[j]
            info = {"index": j, "position": other.position.copy(), "step": other.step}
            info["distance"] = float(d_min)
            result = LoopResult(True, info, float(np.exp(-d_min / cfg.theta_w)))
        self.history.append((step, cur.position, result))
        return result
