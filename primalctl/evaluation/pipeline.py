"""The whole evaluation behind ``primalctl eval``: episodes of a policy over cells, the optional baseline,
published rates, and per-cell results ready for the reports."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from primalctl.evaluation.baseline import BaselineSpec, solve_worlds
from primalctl.evaluation.cells import Cell, CellWorlds
from primalctl.evaluation.metrics import EpisodeMetrics, aggregate, episode_metrics, solution_metrics
from primalctl.evaluation.parallel import Job, run_jobs
from primalctl.evaluation.policy import BatchPolicy, PolicyFactory
from primalctl.evaluation.published import published_success
from primalctl.evaluation.runner import EpisodeRecord

Progress = Callable[[int], None]
# what a baseline's aggregates mean (it plans, it does not act: no on-goal fraction, collisions or steps timed)
BASELINE_KEYS = ("episodes", "success_rate", "mean_episode_length", "mean_makespan_successful", "mean_sum_of_costs",
                 "mean_soc_ratio", "mean_makespan_ratio", "mean_planning_time_s")


@dataclass(frozen=True)
class EvalSpec:
    factory: PolicyFactory
    policy_name: str
    cells: list[CellWorlds]
    pred_steps: int = 0
    workers: int = 1
    keep_paths: int = 0  # trajectories kept for the first this many episodes (-1: all)
    baseline: BaselineSpec | None = None

    @property
    def episodes(self) -> int:
        return sum(len(c.worlds) for c in self.cells)


@dataclass
class CellResult:
    cell: Cell
    policy_name: str
    metrics: list[EpisodeMetrics]
    baseline_name: str | None = None
    baseline_metrics: list[EpisodeMetrics] | None = None
    published: float | None = None
    summary: dict = field(init=False)
    baseline_summary: dict | None = field(init=False)

    def __post_init__(self) -> None:
        self.summary = aggregate(self.metrics)
        if self.baseline_metrics:
            full = aggregate(self.baseline_metrics)
            self.baseline_summary = {k: full[k] for k in BASELINE_KEYS}
        else:
            self.baseline_summary = None

    def row(self) -> dict:
        """One flat record: world description, policy aggregates, published rate, baseline aggregates."""
        row = {**self.cell.describe(), "policy": self.policy_name, **self.summary,
               "primal_published_success": self.published, "baseline": self.baseline_name}
        for key, value in (self.baseline_summary or {}).items():
            row[f"baseline_{key}"] = value
        return row


@dataclass
class EvalResult:
    cells: list[CellResult]
    records: list[EpisodeRecord]  # every episode, cell by cell, in order

    def rows(self) -> list[dict]:
        return [c.row() for c in self.cells]


def _jobs(spec: EvalSpec) -> list[Job]:
    jobs = []
    for cw in spec.cells:
        for world in cw.worlds:
            keep = spec.keep_paths < 0 or len(jobs) < spec.keep_paths
            jobs.append(Job(world, cw.cell.max_steps, spec.pred_steps, keep))
    return jobs


def _split(items: list, cells: list[CellWorlds]) -> list[list]:
    out, start = [], 0
    for cw in cells:
        out.append(items[start:start + len(cw.worlds)])
        start += len(cw.worlds)
    return out


def run_policy(spec: EvalSpec, policy: BatchPolicy | None = None, progress: Progress | None = None
               ) -> list[EpisodeRecord]:
    """Every cell's episodes of the policy, in order; ``policy``: prebuilt, for serial use."""
    return run_jobs(spec.factory, _jobs(spec), spec.workers, progress, policy)


def run_baseline(spec: EvalSpec, progress: Progress | None = None) -> list[EpisodeMetrics] | None:
    """The baseline's metrics on every cell's worlds, in order (None without a baseline)."""
    if spec.baseline is None:
        return None
    worlds = [w for cw in spec.cells for w in cw.worlds]
    limits = [cw.cell.max_steps for cw in spec.cells for _ in cw.worlds]
    sols = solve_worlds(spec.baseline, worlds, spec.workers, progress)
    return [solution_metrics(w, s, m) for w, s, m in zip(worlds, sols, limits, strict=True)]


def collect(spec: EvalSpec, records: list[EpisodeRecord], baseline: list[EpisodeMetrics] | None) -> EvalResult:
    """Per-cell results from the episodes (and the baseline's metrics)."""
    per_cell = _split(records, spec.cells)
    base_per_cell = _split(baseline, spec.cells) if baseline is not None else [None] * len(spec.cells)
    name = spec.baseline.name if spec.baseline else None
    results = [CellResult(cw.cell, spec.policy_name, [episode_metrics(r) for r in recs], name, base,
                          published_success(cw.cell))
               for cw, recs, base in zip(spec.cells, per_cell, base_per_cell, strict=True)]
    return EvalResult(results, records)


def evaluate(spec: EvalSpec, policy: BatchPolicy | None = None) -> EvalResult:
    """The whole evaluation (policy, then baseline), without progress reports."""
    return collect(spec, run_policy(spec, policy), run_baseline(spec))
