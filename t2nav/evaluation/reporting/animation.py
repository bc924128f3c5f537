"""An episode animation: the agent's RGB view beside the goal image, as a GIF.

:class:`RecordingWorld` wraps any World and keeps the frames; :func:`episode_gif` runs one
episode through it and :func:`write_gif` writes them (imageio, imported on use).

Introduced in notebook 08.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from t2nav.agent.episode import run_episode


class RecordingWorld:
    """Wraps a World and keeps every observation's RGB (and the goal image) for an animation.

    Introduced in notebook 08.
    """

    def __init__(self, world):
        self.world = world
        self.frames: list[np.ndarray] = []
        self.goal_rgb: np.ndarray | None = None

    def reset(self, episode):
        obs = self.world.reset(episode)
        self.frames = [np.asarray(obs.rgb).copy()]
        self.goal_rgb = np.asarray(obs.goal.rgb).copy()
        return obs

    def step(self, action):
        obs = self.world.step(action)
        self.frames.append(np.asarray(obs.rgb).copy())
        return obs

    def __getattr__(self, name):
        return getattr(self.world, name)

    @property
    def episode_over(self) -> bool:
        return self.world.episode_over


def _side_by_side(frame: np.ndarray, goal: np.ndarray | None, scale: int) -> np.ndarray:
    f = np.repeat(np.repeat(frame, scale, axis=0), scale, axis=1)
    if goal is None:
        return f
    g = np.repeat(np.repeat(goal, scale, axis=0), scale, axis=1)
    h = max(f.shape[0], g.shape[0])
    pad = lambda a: np.pad(a, ((0, h - a.shape[0]), (0, 4), (0, 0)))  # noqa: E731
    return np.concatenate([pad(f), pad(g)], axis=1)[:, :-4]


def write_gif(
    frames: Sequence[np.ndarray],
    path: str | Path,
    goal_rgb=None,
    fps: int = 8,
    scale: int = 1,
    every: int = 1,
) -> Path:
    """Write RGB frames (T, H, W, 3) uint8 as a looping GIF, the goal image on the right.

    ``scale`` repeats pixels, ``every`` keeps every n-th frame; the goal image (H', W', 3)
    stands 4 px to the right of each frame. Returns ``path``.

    Introduced in notebook 08.
    """
    import imageio.v3 as iio

    if len(frames) == 0:
        raise ValueError("frames is empty")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    seq = [_side_by_side(np.asarray(f, np.uint8), goal_rgb, scale) for f in frames[::every]]
    iio.imwrite(path, np.stack(seq), duration=int(1000 / fps), loop=0)
    return path


def episode_gif(world, episode, agent, path, episode_fn=run_episode, seed: int = 0, **kw) -> Path:
    """Run ``episode`` once with ``agent`` and write its animation to ``path`` (GIF).

    Introduced in notebook 08.
    """
    rec = RecordingWorld(world)
    episode_fn(rec, episode, agent, seed=seed)
    return write_gif(rec.frames, path, goal_rgb=rec.goal_rgb, **kw)
