"""PNG plots of an evaluation: success and episode length against team size (log2 axis), one panel per
world (size and density), with the policy, the baseline and PRIMAL's published success as lines."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from primalctl.evaluation.pipeline import CellResult, EvalResult  # noqa: E402

SERIES = (  # (label, style, value of a cell)
    ("policy", "o-", lambda c, key: c.summary.get(key)),
    ("ODrM*", "s--", lambda c, key: (c.baseline_summary or {}).get(key)),
    ("PRIMAL (published)", "^:", lambda c, key: c.published if key == "success_rate" else None),
)


def panels(result: EvalResult) -> dict[str, list[CellResult]]:
    """Cells grouped by world (everything but the team size), in order of appearance."""
    groups: dict[str, list[CellResult]] = {}
    for c in result.cells:
        groups.setdefault(c.cell.label().rsplit(" n=", 1)[0], []).append(c)
    return groups


def _draw_panel(ax, title: str, cells: list[CellResult], key: str, policy_name: str) -> None:
    cells = sorted(cells, key=lambda c: c.cell.agents)
    for label, style, value in SERIES:
        points = [(c.cell.agents, value(c, key)) for c in cells]
        points = [(x, y) for x, y in points if y is not None]
        if points:
            xs, ys = zip(*points, strict=True)
            ys = [100 * y for y in ys] if key == "success_rate" else ys
            ax.plot(xs, ys, style, label=policy_name if label == "policy" else label, markersize=4)
    ax.set_xscale("log", base=2)
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    if key == "success_rate":
        ax.set_ylim(-3, 103)


def plot_metric(result: EvalResult, key: str, ylabel: str, path: Path, policy_name: str) -> Path:
    groups = panels(result)
    cols = min(4, len(groups))
    rows = math.ceil(len(groups) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 2.8 * rows), squeeze=False)
    for ax, (title, cells) in zip(axes.flat, groups.items(), strict=False):
        _draw_panel(ax, title, cells, key, policy_name)
    for ax in list(axes.flat)[len(groups):]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel(ylabel)
    for ax in axes[-1, :]:
        ax.set_xlabel("agents")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=len(labels), fontsize=8)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.3 / fig.get_figheight()))
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def write_plots(result: EvalResult, out: Path, policy_name: str) -> list[Path]:
    return [plot_metric(result, "success_rate", "success %", out / "success.png", policy_name),
            plot_metric(result, "mean_episode_length", "episode length", out / "episode_length.png", policy_name)]
