"""Many episodes, in this process or over ``workers`` spawned processes, results in job order.

Each worker builds its own policy once, from the picklable ``PolicyFactory``, on its first job ('spawn'
context: no state is inherited, which is safe with threads and GPU libraries in the parent). An error in a
worker (a ``PrimalError`` such as an unreadable checkpoint) reaches the caller unchanged.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

from primalctl.core.world import World
from primalctl.evaluation.policy import BatchPolicy, PolicyFactory
from primalctl.evaluation.runner import EpisodeRecord, run_episode

Progress = Callable[[int], None]


@dataclass(frozen=True)
class Job:
    world: World
    max_steps: int
    pred_steps: int = 0
    keep_paths: bool = False


_WORKER_POLICY: list = []  # the policy of this worker process, built on its first job


def _run(policy: BatchPolicy, job: Job) -> EpisodeRecord:
    return run_episode(policy, job.world, job.max_steps, pred_steps=job.pred_steps, keep_paths=job.keep_paths)


def _worker_job(factory: PolicyFactory, job: Job) -> EpisodeRecord:
    if not _WORKER_POLICY:
        _WORKER_POLICY.append(factory())
    return _run(_WORKER_POLICY[0], job)


def _portable(job: Job) -> Job:
    """The job with a fresh World (no cached padded grids to pickle)."""
    w = job.world
    return Job(World(w.obstacles, w.starts, w.goals, name=w.name), job.max_steps, job.pred_steps, job.keep_paths)


def run_jobs(factory: PolicyFactory, jobs: Sequence[Job], workers: int = 1, progress: Progress | None = None,
             policy: BatchPolicy | None = None) -> list[EpisodeRecord]:
    """Run every job; ``policy``: an already built policy for the serial case (saves building it twice)."""
    if workers <= 1 or len(jobs) <= 1:
        return _serial(policy or factory(), jobs, progress)
    results: list[EpisodeRecord | None] = [None] * len(jobs)
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=context) as pool:
        futures = {pool.submit(_worker_job, factory, _portable(job)): i for i, job in enumerate(jobs)}
        try:
            for done, future in enumerate(as_completed(futures), start=1):
                results[futures[future]] = future.result()
                if progress:
                    progress(done)
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise
    return results  # type: ignore[return-value]


def _serial(policy: BatchPolicy, jobs: Sequence[Job], progress: Progress | None) -> list[EpisodeRecord]:
    results = []
    for done, job in enumerate(jobs, start=1):
        results.append(_run(policy, job))
        if progress:
            progress(done)
    return results
