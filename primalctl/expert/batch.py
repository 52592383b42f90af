"""``solve-expert`` as a library: solve every world of a dataset, in parallel, resumably.

Results go to a journal as each world finishes and are folded into the target dataset every
``flush_seconds`` and at the end (see journal.py). A rerun folds what a killed run left, then skips
every world that already has a result (``retry_failed`` re-solves the ones that timed out or failed).
With ``shard = (k, n)`` only worlds with index % n == k are solved, into a separate solutions file.
With ``fallback = "lacam"`` a world ODrM* cannot solve in time (or memory) is planned by LaCAM with PIBT's
preferences and LNS instead (``expert.fallback``); its solution records ``planner = "lacam"`` and the ODrM* status.
"""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from primalctl.core.dataset import Dataset
from primalctl.core.world import World, step_limit
from primalctl.errors import ConfigError, DatasetError
from primalctl.expert import STATUSES, Solution, solve
from primalctl.expert.fallback import FALLBACKS, lacam_solution
from primalctl.expert.journal import Journal

SOLUTIONS_FILE_KIND = "solutions"


@dataclass(frozen=True)
class SolveJob:
    dataset: Path
    inflation: float = 2.0
    time_limit: float = 10.0
    memory_limit: int | None = None
    workers: int = 1
    shard: tuple[int, int] | None = None
    retry_failed: bool = False
    flush_seconds: float = 30.0
    fallback: str = "none"  # or "lacam": plan the worlds ODrM* cannot solve in time with LaCAM + LNS
    fallback_nodes: int = 2000  # LaCAM's configurations per world
    fallback_rounds: int = 1000  # LNS rounds on its plan

    def _check(self) -> list[str]:
        problems = []
        if self.inflation < 1.0:
            problems.append(f"inflation {self.inflation} must be at least 1.0 (1.0 is optimal)")
        if self.time_limit <= 0:
            problems.append(f"time limit {self.time_limit} must be positive (seconds)")
        if self.workers < 1:
            problems.append(f"workers {self.workers} must be at least 1")
        if self.shard is not None and not 0 <= self.shard[0] < self.shard[1]:
            problems.append(f"shard {self.shard[0]}/{self.shard[1]} needs 0 <= K < N")
        if self.fallback not in FALLBACKS:
            problems.append(f"fallback {self.fallback!r} is not one of {', '.join(FALLBACKS)}")
        if self.fallback_nodes < 1 or self.fallback_rounds < 0:
            problems.append(f"fallback nodes {self.fallback_nodes} must be at least 1 and rounds "
                            f"{self.fallback_rounds} at least 0")
        return problems

    @property
    def target(self) -> Path:
        """Where results go: the dataset itself, or a shard's own solutions file."""
        if self.shard is None:
            return self.dataset
        k, n = self.shard
        return self.dataset.with_name(f"{self.dataset.stem}.shard-{k}-of-{n}{self.dataset.suffix}")


@dataclass
class SolveSummary:
    target: Path
    total: int = 0  # worlds in this job (shard)
    skipped: int = 0  # already had a result
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(STATUSES, 0))
    times: list[float] = field(default_factory=list)
    costs: list[int] = field(default_factory=list)
    wall_time: float = 0.0
    fallback: int = 0  # of the solved ones: planned by the fallback (LaCAM), not ODrM*

    @property
    def done(self) -> int:
        return sum(self.counts.values())


def parse_shard(text: str | None) -> tuple[int, int] | None:
    if not text:
        return None
    try:
        k, n = (int(x) for x in text.split("/"))
    except ValueError:
        raise ConfigError(f"--shard {text!r} must look like K/N, e.g. 0/4") from None
    return k, n


@dataclass(frozen=True)
class Outcome:
    """One world's result: ODrM*'s solution, or the fallback's where ODrM* ran out of time or memory."""

    solution: Solution
    odrm_status: str  # ODrM*'s own status
    planner: str  # "odrm" or "lacam"


def solve_one(job: SolveJob, world: World) -> Outcome:
    sol = solve(world.obstacles, world.starts, world.goals, inflation=job.inflation, time_limit=job.time_limit,
                memory_limit=job.memory_limit)
    if job.fallback == "lacam" and sol.status in ("timeout", "memory"):
        planned = lacam_solution(world, max_nodes=job.fallback_nodes, rounds=job.fallback_rounds,
                                 max_steps=step_limit(world.obstacles.shape))
        if planned.solved:  # its wall time counts ODrM*'s attempt too
            return Outcome(replace(planned, wall_time=sol.wall_time + planned.wall_time), sol.status, "lacam")
    return Outcome(sol, sol.status, "odrm")


def solution_attrs(outcome: Outcome, job: SolveJob) -> dict:
    sol = outcome.solution
    return {"status": sol.status, "sum_of_costs": sol.sum_of_costs, "makespan": sol.makespan,
            "wall_time": sol.wall_time, "nodes_expanded": sol.nodes_expanded, "inflation": sol.inflation,
            "time_limit": job.time_limit, "planner_version": sol.planner_version,
            "planner": outcome.planner, "odrm_status": outcome.odrm_status,
            "solved_by": f"{socket.gethostname()}:{os.getpid()}"}


def _pending(job: SolveJob, ds: Dataset) -> tuple[list[int], int]:
    indices = range(len(ds)) if job.shard is None else range(job.shard[0], len(ds), job.shard[1])
    have: dict[int, str] = {}
    if job.target.exists():
        with Dataset(job.target) as out:
            have = {i: out.solution_status(i) for i in out.solution_indices()}
    todo = [i for i in indices if i not in have or (job.retry_failed and have[i] != "solved")]
    return todo, len(indices) - len(todo)


def _file_attrs(job: SolveJob, n_worlds: int) -> dict | None:
    if job.shard is None:
        return None
    return {"kind": SOLUTIONS_FILE_KIND, "source": job.dataset.name, "source_worlds": n_worlds,
            "shard_json": list(job.shard)}


def _results(job: SolveJob, ds: Dataset, todo: list[int]) -> Iterator[tuple[int, Outcome]]:
    """Solve ``todo`` with ``workers`` threads (the native search releases the GIL), in any order."""
    queue = iter(todo)
    with ThreadPoolExecutor(max_workers=job.workers) as pool:
        running: dict[Future, int] = {}

        def submit() -> None:
            for i in queue:
                running[pool.submit(solve_one, job, ds.world(i))] = i
                if len(running) >= 2 * job.workers:
                    return

        submit()
        while running:
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in finished:
                yield running.pop(fut), fut.result()
            submit()


def solve_dataset(job: SolveJob, progress: Callable[[SolveSummary], None] | None = None) -> SolveSummary:
    """Solve the job's worlds; safe to kill at any moment and to rerun."""
    start = time.perf_counter()
    journal = Journal(job.target)
    with Dataset(job.dataset) as ds:
        if len(ds) == 0:
            raise DatasetError(f"{job.dataset} holds no worlds; add some with `primalctl gen-maps --out {job.dataset}`")
        attrs = _file_attrs(job, len(ds))
        journal.fold(attrs)  # whatever a killed run left behind
        todo, skipped = _pending(job, ds)
        summary = SolveSummary(job.target, total=len(todo) + skipped, skipped=skipped)
        if progress:
            progress(summary)
        last_fold = time.monotonic()
        for index, outcome in _results(job, ds, todo):
            sol = outcome.solution
            journal.write(index, sol.paths if sol.solved else None, solution_attrs(outcome, job))
            summary.counts[sol.status] += 1
            summary.fallback += outcome.planner == "lacam"
            summary.times.append(sol.wall_time)
            if sol.solved:
                summary.costs.append(sol.sum_of_costs)
            if progress:
                progress(summary)
            if time.monotonic() - last_fold > job.flush_seconds:
                journal.fold(attrs)
                last_fold = time.monotonic()
        journal.fold(attrs)
    summary.wall_time = time.perf_counter() - start
    return summary


def merge_solutions(base: Path, shards: list[Path], out: Path) -> int:
    """Write ``out``: a copy of dataset ``base`` with the solutions of every shard file; returns the count."""
    from primalctl.core.dataset import DatasetWriter

    with Dataset(base) as ds:
        n_worlds = len(ds)
    if out.exists() and out.resolve() != base.resolve():
        raise DatasetError(f"{out} exists; give a new --out path (or the base dataset itself)")
    template = None if out.resolve() == base.resolve() else base
    merged = 0
    with DatasetWriter(out, template=template) as writer:
        for shard in shards:
            with Dataset(shard) as s:
                if s.attrs.get("source_worlds", n_worlds) != n_worlds:
                    raise DatasetError(f"{shard} was solved from a dataset of {s.attrs['source_worlds']} worlds, "
                                       f"but {base} holds {n_worlds}; merge it with its own dataset")
                for i in sorted(s.solution_indices()):
                    rec = s.solution(i)
                    writer.put_solution(i, rec.paths, rec.attrs)
                    merged += 1
    return merged


def median(values: list[float]) -> float:
    return float(np.median(values)) if values else float("nan")
