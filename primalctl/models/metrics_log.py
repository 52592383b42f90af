"""Training logs in the run folder: metrics.csv (appended across resumes, cut back to the checkpoint on resume),
TensorBoard events, curves.png."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

FIELDS = ["update", "episodes", "samples", "elapsed_s", "samples_per_s", "lr", "rl_reward", "success_rate",
          "episode_length", "loss_total", "loss_value", "loss_policy", "loss_entropy", "loss_valid", "loss_blocking",
          "loss_imitation", "grad_norm", "il_episodes", "rl_episodes", "expert_cut_episodes"]


class MetricsLog:
    def __init__(self, run_dir: Path, enabled: bool = True) -> None:
        self.path = run_dir / "metrics.csv"
        self.enabled = enabled
        self._fields: list[str] | None = None  # the file's columns, read once (a resumed older run keeps its own)
        self._tb = None
        if enabled:
            try:
                from torch.utils.tensorboard import SummaryWriter

                self._tb = SummaryWriter(str(run_dir / "tensorboard"))
            except ImportError:  # tensorboard is a dependency; stay usable without it
                self._tb = None

    def write(self, row: dict[str, Any]) -> None:
        if not self.enabled:
            return
        new = not self.path.exists()
        if self._fields is None or new:
            self._fields = FIELDS if new else self._header()
        with open(self.path, "a", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=self._fields, extrasaction="ignore")
            if new:
                writer.writeheader()
            writer.writerow({k: row.get(k, "") for k in self._fields})
        if self._tb is not None:
            step = int(row["samples"])
            for k in FIELDS[3:]:
                v = row.get(k)
                if isinstance(v, (int, float)) and v == v:
                    self._tb.add_scalar(f"train/{k}", v, step)

    def keep_until(self, updates: int) -> int:
        """Resuming from a checkpoint of ``updates`` updates: drop the rows of later updates, which a run killed
        between two checkpoints (SIGKILL, a lost machine) logged but did not save, so that the resumed run's rows
        follow on without repeats. Returns the number of rows dropped. Written to a temporary file, then renamed."""
        if not self.enabled or not self.path.exists():
            return 0
        with open(self.path, newline="") as fh:
            reader = csv.reader(fh)
            header = next(reader, None)
            rows = list(reader)
        if header is None or "update" not in header:
            return 0
        col = header.index("update")
        kept = [r for r in rows if len(r) > col and r[col] != "" and int(float(r[col])) <= updates]
        if len(kept) == len(rows):
            return 0
        tmp = self.path.with_name(f".{self.path.name}.tmp")
        with open(tmp, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(header)
            writer.writerows(kept)
        tmp.replace(self.path)
        return len(rows) - len(kept)

    def _header(self) -> list[str]:
        with open(self.path, newline="") as fh:
            return next(csv.reader(fh), None) or FIELDS

    def close(self) -> None:
        if self._tb is not None:
            self._tb.flush()
            self._tb.close()


def read_metrics(path: Path) -> list[dict[str, float]]:
    if not path.exists():
        return []
    with open(path) as fh:
        return [{k: float(v) if v not in ("", None) else float("nan") for k, v in row.items()}
                for row in csv.DictReader(fh)]


def plot_curves(run_dir: Path) -> Path | None:
    """curves.png: reward, success rate, imitation and valid losses against samples."""
    rows = read_metrics(run_dir / "metrics.csv")
    if not rows:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = [r["samples"] for r in rows]
    panels = [("rl_reward", "reward per agent, policy-acted episodes"),
              ("success_rate", "success rate, policy-acted (last 100)"),
              ("loss_imitation", "imitation loss"), ("loss_valid", "valid-action loss"),
              ("loss_value", "value loss"), ("samples_per_s", "samples per second")]
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    for ax, (key, title) in zip(axes.flat, panels, strict=True):
        ax.plot(x, [r[key] for r in rows], lw=1)
        ax.set_title(title)
        ax.set_xlabel("agent-steps")
        ax.grid(alpha=0.3)
    fig.suptitle(f"training curves: {run_dir.name}")
    fig.tight_layout()
    out = run_dir / "curves.png"
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out
