"""``--animate K``: an animated GIF of the first K episodes (matplotlib + Pillow).

2D: obstacles in black, agents as coloured squares, goals as hollow squares of the same colour. 3D: a 3D
scatter per frame (obstacles as small grey points, agents filled, goals hollow). Long episodes are
subsampled so that the whole GIF has at most ``max_frames`` frames.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import PillowWriter  # noqa: E402

from primalctl.core.render import _palette  # noqa: E402
from primalctl.evaluation.errors import EvaluationError  # noqa: E402
from primalctl.evaluation.runner import EpisodeRecord  # noqa: E402

MAX_FRAMES = 240
FPS = 8


def frame_steps(lengths: Sequence[int], max_frames: int = MAX_FRAMES) -> list[np.ndarray]:
    """Per episode, the timesteps shown: every ``stride``-th one plus the last, within ``max_frames`` in all."""
    total = sum(n + 1 for n in lengths)
    stride = max(1, -(-total // max_frames))
    return [np.unique(np.append(np.arange(0, n + 1, stride), n)) for n in lengths]


def _colours(n: int) -> np.ndarray:
    return _palette(n).astype(float) / 255.0


class _View2D:
    def __init__(self, fig, rec: EpisodeRecord) -> None:
        world = rec.world
        self.ax = fig.add_subplot(111)
        h, w = world.shape
        self.ax.imshow(world.obstacles, cmap="Greys", vmin=0, vmax=1.3, origin="upper", interpolation="nearest")
        size = (0.8 * 72 * fig.get_figheight() / max(h, w)) ** 2  # a square about one cell wide
        colours = _colours(world.num_agents)
        g = world.goals
        self.ax.scatter(g[:, 1], g[:, 0], s=size, marker="s", facecolors="none", edgecolors=colours, linewidths=1)
        p = rec.paths[0]
        self.agents = self.ax.scatter(p[:, 1], p[:, 0], s=size, marker="s", c=colours)
        self.ax.set_xlim(-0.5, w - 0.5)
        self.ax.set_ylim(h - 0.5, -0.5)
        self.ax.set_xticks([])
        self.ax.set_yticks([])

    def show(self, positions: np.ndarray) -> None:
        self.agents.set_offsets(positions[:, ::-1].astype(float))


class _View3D:
    def __init__(self, fig, rec: EpisodeRecord) -> None:
        world = rec.world
        self.ax = fig.add_subplot(111, projection="3d")
        obs = np.argwhere(world.obstacles)
        self.ax.scatter(obs[:, 0], obs[:, 1], obs[:, 2], s=6, c="0.5", alpha=0.35, depthshade=False)
        self.colours = _colours(world.num_agents)
        g = world.goals
        self.ax.scatter(g[:, 0], g[:, 1], g[:, 2], s=30, marker="s", facecolors="none", edgecolors=self.colours)
        self.agents = None
        for axis, setter in enumerate((self.ax.set_xlim, self.ax.set_ylim, self.ax.set_zlim)):
            setter(-0.5, world.shape[axis] - 0.5)

    def show(self, positions: np.ndarray) -> None:
        if self.agents is not None:
            self.agents.remove()
        p = positions
        self.agents = self.ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=30, marker="s", c=self.colours, depthshade=False)


def write_animation(records: Sequence[EpisodeRecord], path: Path, max_frames: int = MAX_FRAMES,
                    fps: int = FPS) -> Path:
    """One GIF showing ``records`` (which must carry their trajectories) one after the other."""
    if not records or any(r.paths is None for r in records):
        raise EvaluationError("nothing to animate: no episode trajectories were kept")
    fig = plt.figure(figsize=(5, 5))
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(path), dpi=80):
        for k, (rec, steps) in enumerate(zip(records, frame_steps([r.steps for r in records], max_frames),
                                             strict=True)):
            fig.clf()
            view = (_View3D if rec.world.dim == 3 else _View2D)(fig, rec)
            for t in steps:
                view.show(rec.paths[t])
                outcome = "" if t < rec.steps else (" - success" if rec.success else " - step limit")
                view.ax.set_title(f"episode {k}, step {t}/{rec.steps}{outcome}", fontsize=9)
                writer.grab_frame()
    plt.close(fig)
    return path
