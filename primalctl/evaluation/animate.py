"""``--animate K``: an animated GIF of the first K episodes (matplotlib + Pillow).

2D: obstacles in black, agents as coloured squares, goals as hollow squares of the same colour. 3D: two panels,
the agents coloured by team index on one scale (a colour bar names it): a perspective view (the obstacles'
outer voxels as faint grey points, agents filled with a trail of their last steps, goals hollow) and a top view
(obstacle height in grey, agents as dots that grow with their altitude, goals hollow). Long episodes are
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

from primalctl.core.render import palette  # noqa: E402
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
    return palette(n).astype(float) / 255.0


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

    def title(self, text: str) -> None:
        self.ax.set_title(text, fontsize=9)

    def show(self, positions: np.ndarray, t: int = 0) -> None:
        self.agents.set_offsets(positions[:, ::-1].astype(float))


class _View3D:
    TRAIL = 4  # steps of trail behind each agent in the perspective view

    def __init__(self, fig, rec: EpisodeRecord) -> None:
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize
        from mpl_toolkits.mplot3d.art3d import Line3DCollection

        world = rec.world
        n, shape = world.num_agents, world.shape
        self.rec = rec
        self.ax = fig.add_subplot(1, 2, 1, projection="3d")
        self.top = fig.add_subplot(1, 2, 2)
        blocked = np.pad(world.obstacles, 1)  # outside the map counts as free: the map's faces are outer voxels
        inner = world.obstacles.copy()  # voxels with all six neighbours blocked are hidden: not drawn
        for axis in range(3):
            for shift in (-1, 1):
                inner &= np.roll(blocked, shift, axis)[1:-1, 1:-1, 1:-1]
        outer = np.argwhere(world.obstacles & ~inner)
        self.ax.scatter(outer[:, 0], outer[:, 1], outer[:, 2], s=2, c="0.55", alpha=0.2, depthshade=False)
        self.cmap, self.norm = plt.get_cmap("turbo"), Normalize(0, max(n - 1, 1))
        self.colours = self.cmap(self.norm(np.arange(n)))
        g = world.goals
        self.ax.scatter(g[:, 0], g[:, 1], g[:, 2], s=22, marker="s", facecolors="none", edgecolors=self.colours)
        for axis, setter in enumerate((self.ax.set_xlim, self.ax.set_ylim, self.ax.set_zlim)):
            setter(-0.5, shape[axis] - 0.5)
        self.ax.set_xlabel("x", fontsize=7)
        self.ax.set_ylabel("y", fontsize=7)
        self.ax.set_zlabel("z (up)", fontsize=7)
        self.ax.tick_params(labelsize=6)
        self.agents = None
        start = rec.paths[0].astype(float)
        self.trails = Line3DCollection([np.stack([c, c]) for c in start], colors=self.colours, linewidths=1.2,
                                       alpha=0.8)
        self.ax.add_collection3d(self.trails, autolim=False)

        column = world.obstacles.any(axis=2)
        height = np.where(column, shape[2] - np.argmax(world.obstacles[:, :, ::-1], axis=2), 0)
        self.top.imshow(height.T, origin="lower", cmap="Greys", vmin=0, vmax=1.25 * shape[2], interpolation="nearest")
        self.top.scatter(g[:, 0], g[:, 1], s=18, marker="s", facecolors="none", edgecolors=self.colours,
                         linewidths=0.8)
        self.dots = self.top.scatter(g[:, 0], g[:, 1], s=0, c=self.colours, edgecolors="black", linewidths=0.3)
        self.top.set_xlim(-0.5, shape[0] - 0.5)
        self.top.set_ylim(-0.5, shape[1] - 0.5)
        self.top.set_title("top view: grey = obstacle height, dots grow with altitude", fontsize=7)
        self.top.tick_params(labelsize=6)
        bar = fig.colorbar(ScalarMappable(self.norm, self.cmap), ax=self.top, fraction=0.046, pad=0.03)
        bar.set_label("agent (team index)", fontsize=7)
        bar.ax.tick_params(labelsize=6)
        self.max_z = max(shape[2] - 1, 1)
        self.title_text = fig.suptitle("", fontsize=9)

    def title(self, text: str) -> None:
        self.title_text.set_text(text)

    def show(self, positions: np.ndarray, t: int = 0) -> None:
        if self.agents is not None:
            self.agents.remove()
        p = positions
        self.agents = self.ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=26, marker="o", c=self.colours,
                                      depthshade=False, edgecolors="black", linewidths=0.3)
        trail = self.rec.paths[max(0, t - self.TRAIL): t + 1].astype(float)  # (k, N, 3)
        if len(trail) == 1:
            trail = np.concatenate([trail, trail])
        self.trails.set_segments([trail[:, i] for i in range(p.shape[0])])
        self.dots.set_offsets(p[:, :2].astype(float))
        self.dots.set_sizes(8 + 40 * p[:, 2] / self.max_z)


def write_animation(records: Sequence[EpisodeRecord], path: Path, max_frames: int = MAX_FRAMES,
                    fps: int = FPS) -> Path:
    """One GIF showing ``records`` (which must carry their trajectories) one after the other."""
    if not records or any(r.paths is None for r in records):
        raise EvaluationError("nothing to animate: no episode trajectories were kept")
    fig = plt.figure(figsize=(10, 5) if records[0].world.dim == 3 else (5, 5))
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(path), dpi=80):
        for k, (rec, steps) in enumerate(zip(records, frame_steps([r.steps for r in records], max_frames),
                                             strict=True)):
            fig.clf()
            view = (_View3D if rec.world.dim == 3 else _View2D)(fig, rec)
            for t in steps:
                view.show(rec.paths[t], t)
                outcome = "" if t < rec.steps else (" - success" if rec.success else " - step limit")
                view.title(f"episode {k}, step {t}/{rec.steps}{outcome}")
                writer.grab_frame()
    plt.close(fig)
    return path
