"""``train(config) -> checkpoint``: fit the detector on renders of train houses.

Procedure
---------
1. Render (or read from the per-house cache) the frames of ``config.data``; the vocabulary is
   the sorted set of the houses' categories.
2. AdamW on the neck and heads at ``lr`` and on the unfrozen backbone at
   ``lr * backbone_lr_factor``; linear warm-up over the first 5% of steps, then cosine decay
   to 5% of the rate.
3. Each step takes ``batch_size`` frames of a per-epoch permutation, flips each horizontally
   with probability 1/2 and scales brightness and contrast by factors in [0.8, 1.2]; all of
   it drawn from a generator seeded with ``(seed, step)``, so a resumed run draws the same
   batches as an uninterrupted one.
4. Every ``checkpoint_every`` steps ``last.pt`` (fp32 weights, optimiser, step) is written;
   ``train`` resumes from it when it exists and its config matches. At the end the fp16
   export ``detector.pt`` (:func:`~t2nav.perception.learned.model.export_state`) is written
   and its path returned. Log lines go to ``train_log.jsonl``.
5. With ``holdout_seeds`` (held-out *train* houses), the exported detector is run on their
   frames and the score threshold of best pooled F1 is written into it (``info
   ["calibration"]`` records it); val is never looked at.

Determinism: the frames are rendered deterministically (Mesa llvmpipe), and with the same
``threads`` on the same machine kind the CPU kernels give the same weights run to run
(tested: two runs of the fast preset give bit-identical weights). Across thread counts or CPU
types float sums may be reordered, so weights then differ in the last bits.
``torch.use_deterministic_algorithms`` is *not* switched on: it imports torch's inductor
(and triton), whose LLVM crashes the process once Mesa's EGL context is loaded.

Introduced in notebook 04.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import torch

from t2nav.core.paths import RESULTS_DIR
from t2nav.perception.learned.config import TrainConfig, check_train_seeds, config_to_dict
from t2nav.perception.learned.dataset import FrameSet, render_frames
from t2nav.perception.learned.detector import LearnedDetector
from t2nav.perception.learned.evaluate import THRESHOLD_GRID, best_threshold, evaluate
from t2nav.perception.learned.model import LiteSegNet, export_state, preprocess
from t2nav.perception.learned.targets import STRIDE, build_targets, losses

__all__ = ["AdamW", "default_out_dir", "train", "train_step"]


def default_out_dir(cfg: TrainConfig) -> Path:
    """``cfg.out_dir`` or ``RESULTS_DIR / "perception" / cfg.name``. Introduced in notebook 04."""
    return Path(cfg.out_dir) if cfg.out_dir else Path(RESULTS_DIR) / "perception" / cfg.name


def _lr_factor(step: int, total: int) -> float:
    warm = max(1, int(0.05 * total))
    if step < warm:
        return (step + 1) / warm
    t = (step - warm) / max(1, total - warm)
    return 0.05 + 0.95 * 0.5 * (1 + math.cos(math.pi * t))


def _batch(data: dict, cfg: TrainConfig, step: int) -> tuple:
    n = len(data["rgb"])
    per_epoch = max(1, n // cfg.batch_size)
    epoch, k = divmod(step, per_epoch)
    perm = torch.randperm(n, generator=torch.Generator().manual_seed(cfg.seed * 7919 + epoch))
    idx = perm[k * cfg.batch_size : (k + 1) * cfg.batch_size]
    if len(idx) < cfg.batch_size:  # fewer frames than a batch: repeat them
        idx = perm[torch.arange(cfg.batch_size) % n]
    g = torch.Generator().manual_seed(cfg.seed * 1_000_003 + step)
    rgb = data["rgb"][idx].float()
    sem, inst = data["sem"][idx].long(), data["inst"][idx].long()
    flip = torch.rand(len(idx), generator=g) < 0.5
    rgb[flip], sem[flip], inst[flip] = rgb[flip].flip(2), sem[flip].flip(2), inst[flip].flip(2)
    bright = 0.8 + 0.4 * torch.rand(len(idx), 1, 1, 1, generator=g)
    contrast = 0.8 + 0.4 * torch.rand(len(idx), 1, 1, 1, generator=g)
    mean = rgb.mean(dim=(1, 2, 3), keepdim=True)
    rgb = ((rgb - mean) * contrast + mean * bright).clamp(0, 255)
    return rgb, sem, inst


def train_step(model, opt, data: dict, cfg: TrainConfig, step: int) -> dict:
    """One optimiser step on the batch of ``step``; returns the loss terms (floats).

    Introduced in notebook 04.
    """
    rgb, sem, inst = _batch(data, cfg, step)
    x = preprocess(rgb)
    grid = (x.shape[-2] // STRIDE, x.shape[-1] // STRIDE)
    m = cfg.model
    tgt = build_targets(
        sem, inst, m.centre_sigma_px, m.offset_scale_px, grid, cfg.small_object_weight
    )
    model.train()
    out = model(x)
    loss = losses(out, tgt)
    opt.zero_grad()
    loss["total"].backward()
    opt.step(_lr_factor(step, cfg.steps))
    return {k: float(v.detach()) for k, v in loss.items()}


class AdamW:
    """AdamW (decoupled weight decay) over parameter groups, with a learning-rate factor per step.

    Written out instead of ``torch.optim.AdamW``: building a ``torch.optim`` optimiser imports
    torch's dynamo / triton, whose LLVM crashes the process once Mesa's EGL context (the
    renderer) is loaded, and training renders its frames first.

    Parameters
    ----------
    groups : list of (list of parameters, learning rate)
    weight_decay : float; betas : (b1, b2); eps : float

    Introduced in notebook 04.
    """

    def __init__(self, groups, weight_decay=1e-4, betas=(0.9, 0.999), eps=1e-8) -> None:
        self.groups = [(list(ps), float(lr)) for ps, lr in groups]
        self.wd, self.betas, self.eps, self.t = float(weight_decay), betas, float(eps), 0
        self.m = [[torch.zeros_like(p) for p in ps] for ps, _ in self.groups]
        self.v = [[torch.zeros_like(p) for p in ps] for ps, _ in self.groups]

    def zero_grad(self) -> None:
        """Drop the gradients."""
        for ps, _ in self.groups:
            for p in ps:
                p.grad = None

    @torch.no_grad()
    def step(self, lr_factor: float = 1.0) -> None:
        """One update at ``lr * lr_factor`` for every group."""
        self.t += 1
        b1, b2 = self.betas
        c1, c2 = 1 - b1**self.t, 1 - b2**self.t
        for (ps, lr), ms, vs in zip(self.groups, self.m, self.v):
            a = lr * lr_factor
            for p, m, v in zip(ps, ms, vs):
                if p.grad is None:
                    continue
                p.mul_(1 - a * self.wd)
                m.mul_(b1).add_(p.grad, alpha=1 - b1)
                v.mul_(b2).addcmul_(p.grad, p.grad, value=1 - b2)
                p.addcdiv_(m / c1, (v / c2).sqrt_().add_(self.eps), value=-a)

    def state_dict(self) -> dict:
        """Moments and step count (for resuming)."""
        return {"t": self.t, "m": self.m, "v": self.v}

    def load_state_dict(self, d: dict) -> None:
        """Restore :meth:`state_dict`."""
        self.t = int(d["t"])
        for dst, src in ((self.m, d["m"]), (self.v, d["v"])):
            for a, b in zip(dst, src):
                for x, y in zip(a, b):
                    x.copy_(y)


def _optimizer(model: LiteSegNet, cfg: TrainConfig) -> AdamW:
    groups = [
        (model.head_parameters(), cfg.lr),
        (model.backbone_parameters(), cfg.lr * cfg.backbone_lr_factor),
    ]
    return AdamW(groups, weight_decay=cfg.weight_decay)


def _calibrate(path: Path, cfg: TrainConfig, cache, say) -> None:
    """Set the exported score threshold to the best-F1 one on the held-out train houses."""
    check_train_seeds(cfg.holdout_seeds)
    overlap = sorted(set(cfg.holdout_seeds) & set(cfg.data.seeds))
    if overlap:
        raise ValueError(f"TrainConfig.holdout_seeds overlap the training houses: {overlap}")
    t0 = time.perf_counter()
    det = LearnedDetector(path, threads=int(cfg.threads), score_threshold=THRESHOLD_GRID[0])
    rep = evaluate(det, cfg.holdout_seeds, cfg.holdout_frames_per_house, cache_dir=cache)
    thr = best_threshold(rep)
    ck = torch.load(path, map_location="cpu", weights_only=False)
    ck["config"]["model"]["score_threshold"] = thr
    row = next(r for r in rep["sweep"] if r["threshold"] == thr)
    ck["info"]["calibration"] = {
        "houses": [int(s) for s in cfg.holdout_seeds],
        "frames": rep["frames"],
        "score_threshold": thr,
        "f1": round(row["f1"], 4),
        "ap50": round(rep["overall"]["ap50"], 4),
        "seconds": round(time.perf_counter() - t0, 1),
    }
    torch.save(ck, path)
    say(
        f"score threshold {thr:.2f} (F1 {row['f1']:.3f} on held-out train houses "
        f"{list(cfg.holdout_seeds)}, {rep['frames']} frames)"
    )


def train(
    cfg: TrainConfig,
    frames: FrameSet | None = None,
    cache_dir=None,
    progress=print,
    resume: bool = True,
) -> Path:
    """Train the detector of ``cfg``; returns the path of the exported ``detector.pt``.

    Parameters
    ----------
    cfg : TrainConfig (its ``data.seeds`` and ``holdout_seeds`` must be train houses, seeds
        >= 100000, and disjoint)
    frames : FrameSet or None, pre-rendered frames (default: render ``cfg.data``)
    cache_dir : per-house frame cache; default ``RESULTS_DIR / "perception" / "cache"``
    progress : callable(str) or None, receives the log lines
    resume : continue from ``out_dir / "last.pt"`` when it exists

    Introduced in notebook 04.
    """
    say = progress or (lambda s: None)
    check_train_seeds(cfg.data.seeds)
    out_dir = default_out_dir(cfg)
    out_dir.mkdir(parents=True, exist_ok=True)
    prev_threads = torch.get_num_threads()
    torch.set_num_threads(int(cfg.threads))
    t0 = time.perf_counter()
    try:
        cache = Path(cache_dir) if cache_dir else Path(RESULTS_DIR) / "perception" / "cache"
        if frames is None:
            frames = render_frames(cfg.data, cache_dir=cache, progress=say)
        t_data = time.perf_counter() - t0
        say(f"{len(frames)} frames, vocabulary {list(frames.categories)} ({t_data:.0f} s)")
        data = {k: torch.from_numpy(getattr(frames, k)) for k in ("rgb", "sem", "inst")}
        torch.manual_seed(cfg.seed)
        model = LiteSegNet(len(frames.categories), cfg.model)
        opt = _optimizer(model, cfg)
        conf, start, spent = config_to_dict(cfg), 0, 0.0
        last = out_dir / "last.pt"
        if resume and last.is_file():
            ck = torch.load(last, map_location="cpu", weights_only=False)
            if ck["config"] == conf and ck["categories"] == list(frames.categories):
                model.load_state_dict(ck["model"])
                opt.load_state_dict(ck["optim"])
                start, spent = int(ck["step"]), float(ck["seconds"])
                say(f"resumed from {last} at step {start}")
        log = (out_dir / "train_log.jsonl").open("a")
        t1, loss = time.perf_counter(), {}
        for step in range(start, cfg.steps):
            loss = train_step(model, opt, data, cfg, step)
            done = step + 1
            if done % cfg.log_every == 0 or done == cfg.steps:
                sec = spent + time.perf_counter() - t1
                row = {
                    "step": done,
                    "seconds": round(sec, 1),
                    "lr": cfg.lr * _lr_factor(step, cfg.steps),
                }
                row.update({k: round(v, 4) for k, v in loss.items()})
                log.write(json.dumps(row) + "\n")
                log.flush()
                say(" ".join(f"{k}={v}" for k, v in row.items()))
            if done % cfg.checkpoint_every == 0 or done == cfg.steps:
                ck = {
                    "config": conf,
                    "categories": list(frames.categories),
                    "step": done,
                    "seconds": spent + time.perf_counter() - t1,
                    "model": model.state_dict(),
                    "optim": opt.state_dict(),
                }
                torch.save(ck, out_dir / "last.tmp")
                (out_dir / "last.tmp").replace(last)
        log.close()
        info = {
            "steps": cfg.steps,
            "frames": len(frames),
            "train_seconds": round(spent + time.perf_counter() - t1, 1),
            "data_seconds": round(t_data, 1),
            "final_loss": {k: round(v, 4) for k, v in loss.items()},
            "threads": int(cfg.threads),
            "torch": torch.__version__,
        }
        path = out_dir / "detector.pt"
        torch.save(export_state(model.eval(), frames.categories, conf, info), path)
        if cfg.holdout_seeds:
            _calibrate(path, cfg, cache, say)
        say(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")
        return path
    finally:
        torch.set_num_threads(prev_threads)
