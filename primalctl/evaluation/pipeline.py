"""The whole evaluation behind ``primalctl eval``: episodes of a policy over cells, the optional baseline,
published rates, and per-cell results ready for the reports. Cells run one after the other, each saved
to an optional ``journal`` as it finishes, so a killed run resumes."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field

from primalctl.evaluation.baseline import BaselineSpec, solve_worlds
from primalctl.evaluation.cells import Cell, CellWorlds
from primalctl.evaluation.journal import Journal
from primalctl.evaluation.metrics import EpisodeMetrics, aggregate, episode_metrics, solution_metrics
from primalctl.evaluation.parallel import Job, JobRunner
from primalctl.evaluation.policy import BatchPolicy, Factory
from primalctl.evaluation.published import published_success
from primalctl.evaluation.runner import EpisodeRecord

Progress = Callable[[int], None]
# what a baseline's aggregates mean (it plans, it does not act: no on-goal fraction, collisions or steps timed)
BASELINE_KEYS = ("episodes", "success_rate", "mean_episode_length", "mean_makespan_successful", "mean_sum_of_costs",
                 "mean_soc_ratio", "mean_makespan_ratio", "mean_planning_time_s")


@dataclass(frozen=True)
class EvalSpec:
    factory: Factory
    policy_name: str
    cells: list[CellWorlds]
    pred_steps: int = 0
    workers: int = 1
    keep_paths: int = 0  # trajectories kept for the first this many episodes (-1: all)
    baseline: BaselineSpec | None = None
    collision_system: str = "block_both"  # docs/collision-model.md

    @property
    def episodes(self) -> int:
        return sum(len(c.worlds) for c in self.cells)

    @property
    def work(self) -> int:
        """Progress units: each episode, and each baseline search."""
        return self.episodes * (2 if self.baseline is not None else 1)


@dataclass
class CellResult:
    cell: Cell
    policy_name: str
    metrics: list[EpisodeMetrics]
    baseline_name: str | None = None
    baseline_metrics: list[EpisodeMetrics] | None = None
    published: float | None = None
    collision_system: str = "block_both"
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
        row = {**self.cell.describe(), "policy": self.policy_name, "collision_system": self.collision_system,
               **self.summary, "primal_published_success": self.published, "baseline": self.baseline_name}
        for key, value in (self.baseline_summary or {}).items():
            row[f"baseline_{key}"] = value
        return row


@dataclass
class EvalResult:
    cells: list[CellResult]
    records: list[EpisodeRecord]  # every episode, cell by cell, in order

    def rows(self) -> list[dict]:
        return [c.row() for c in self.cells]


CellDone = Callable[[int, "CellResult", bool], None]  # (cell index, its result, loaded from the journal)


def _cell_jobs(spec: EvalSpec) -> list[list[Job]]:
    """Each cell's jobs; the first ``keep_paths`` episodes over all cells keep their trajectories."""
    out, n = [], 0
    for cw in spec.cells:
        jobs = []
        for world in cw.worlds:
            jobs.append(Job(world, cw.cell.max_steps, spec.pred_steps, spec.keep_paths < 0 or n < spec.keep_paths,
                            spec.collision_system))
            n += 1
        out.append(jobs)
    return out


def run_fingerprint(spec: EvalSpec) -> dict:
    """What every cell of this evaluation shares (the journal's key of a cell adds the cell itself)."""
    from primalctl import __version__

    base = None if spec.baseline is None else dataclasses.asdict(spec.baseline)
    return {"policy": spec.factory.fingerprint(), "name": spec.policy_name, "pred_steps": spec.pred_steps,
            "baseline": base, "collision_system": spec.collision_system, "version": __version__}


def _cell_key(journal: Journal, cw: CellWorlds, jobs: list[Job]) -> str:
    return journal.key(cw.cell.describe(), cw.worlds, [j.keep_paths for j in jobs])


def resumable_cells(spec: EvalSpec, journal: Journal) -> int:
    """How many of the cells the journal holds and can load (``evaluate`` then uses what was read here)."""
    return sum(journal.ready(_cell_key(journal, cw, jobs), cw.worlds)
               for cw, jobs in zip(spec.cells, _cell_jobs(spec), strict=True))


def _baseline(spec: EvalSpec, cw: CellWorlds, progress: Progress | None) -> list[EpisodeMetrics] | None:
    if spec.baseline is None:
        return None
    sols = solve_worlds(spec.baseline, cw.worlds, spec.workers, progress)
    return [solution_metrics(w, s, cw.cell.max_steps) for w, s in zip(cw.worlds, sols, strict=True)]


def evaluate(spec: EvalSpec, policy: BatchPolicy | None = None, progress: Progress | None = None,
             journal: Journal | None = None, on_cell: CellDone | None = None) -> EvalResult:
    """Cell by cell: the policy's episodes, then the baseline on the same worlds. ``policy``: prebuilt, for
    serial use; ``progress(done)`` counts units of ``spec.work``; with a ``journal`` each finished cell is
    saved and cells already saved are loaded instead of run; ``on_cell`` hears of each finished cell."""
    cells: list[CellResult] = []
    records: list[EpisodeRecord] = []
    done = 0

    def advance(k: int) -> None:
        if progress:
            progress(done + k)

    name = spec.baseline.name if spec.baseline else None
    with JobRunner(spec.factory, spec.workers, policy) as runner:
        for i, (cw, jobs) in enumerate(zip(spec.cells, _cell_jobs(spec), strict=True)):
            key = _cell_key(journal, cw, jobs) if journal else ""
            saved = journal.load(key, cw.worlds) if journal else None
            if saved is None:
                recs = runner.run(jobs, advance)
                done += len(jobs)
                base = _baseline(spec, cw, advance)
                done += len(jobs) if base is not None else 0
                if journal:
                    journal.save(key, recs, base)
            else:
                recs, base = saved
                done += len(jobs) * (2 if base is not None else 1)
                advance(0)
            result = CellResult(cw.cell, spec.policy_name, [episode_metrics(r) for r in recs], name, base,
                                published_success(cw.cell), spec.collision_system)
            cells.append(result)
            records += recs
            if on_cell:
                on_cell(i, result, saved is not None)
    return EvalResult(cells, records)
