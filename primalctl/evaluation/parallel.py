"""Many episodes, in this process or over ``workers`` spawned processes, results in job order.

Each worker builds its own policy once, from the picklable ``Factory``, on its first job ('spawn'
context: no state is inherited, which is safe with threads and GPU libraries in the parent); a
``JobRunner`` keeps its workers from one batch of jobs (a cell) to the next. An error in a
worker (a ``PrimalError`` such as an unreadable checkpoint) reaches the caller unchanged. Each worker gets
its share of the cores for the network's threads (``OMP_NUM_THREADS``, unless already set): torch's default
of one thread per core in every worker oversubscribes them (`--workers 2` on two cores: 341 s at two threads
per worker against 52 s at one for the same 20 episodes, docs/results.md).
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

from primalctl.core.world import World
from primalctl.evaluation.policy import BatchPolicy, Factory
from primalctl.evaluation.runner import EpisodeRecord, run_episode

Progress = Callable[[int], None]


@dataclass(frozen=True)
class Job:
    world: World
    max_steps: int
    pred_steps: int = 0
    keep_paths: bool = False
    collision_system: str = "block_both"


_WORKER_POLICY: list = []  # the policy of this worker process, built on its first job


def _run(policy: BatchPolicy, job: Job) -> EpisodeRecord:
    return run_episode(policy, job.world, job.max_steps, pred_steps=job.pred_steps, keep_paths=job.keep_paths,
                       collision_system=job.collision_system)


def _worker_job(factory: Factory, job: Job) -> EpisodeRecord:
    if not _WORKER_POLICY:
        _WORKER_POLICY.append(factory())
    return _run(_WORKER_POLICY[0], job)


def share_cores(threads: int) -> None:
    """Worker initializer: ``threads`` threads for the network (before torch is imported), unless the user set it."""
    os.environ.setdefault("OMP_NUM_THREADS", str(threads))


def worker_threads(workers: int, cores: int | None = None) -> int:
    """Threads per worker: the cores shared out, at least one."""
    return max(1, (cores or os.cpu_count() or 1) // max(1, workers))


def _portable(job: Job) -> Job:
    """The job with a fresh World (no cached padded grids to pickle)."""
    w = job.world
    return dataclasses.replace(job, world=World(w.obstacles, w.starts, w.goals, name=w.name))


class JobRunner:
    """Runs batches of jobs: serially with one policy, or on ``workers`` spawned processes that stay up from
    one batch to the next (each builds its policy once). Use as a context manager; ``policy``: an already
    built policy for the serial case (saves building it twice)."""

    def __init__(self, factory: Factory, workers: int = 1, policy: BatchPolicy | None = None) -> None:
        self.factory, self.workers, self._policy = factory, workers, policy
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> JobRunner:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def run(self, jobs: Sequence[Job], progress: Progress | None = None) -> list[EpisodeRecord]:
        """Every job's record, in job order; ``progress(done)`` after each."""
        if self.workers <= 1:
            if self._policy is None:
                self._policy = self.factory()
            return _serial(self._policy, jobs, progress)
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=multiprocessing.get_context("spawn"),
                                             initializer=share_cores, initargs=(worker_threads(self.workers),))
        results: list[EpisodeRecord | None] = [None] * len(jobs)
        futures = {self._pool.submit(_worker_job, self.factory, _portable(job)): i for i, job in enumerate(jobs)}
        try:
            for done, future in enumerate(as_completed(futures), start=1):
                results[futures[future]] = future.result()
                if progress:
                    progress(done)
        except BaseException:
            for future in futures:
                future.cancel()
            raise
        return results  # type: ignore[return-value]


def _serial(policy: BatchPolicy, jobs: Sequence[Job], progress: Progress | None) -> list[EpisodeRecord]:
    results = []
    for done, job in enumerate(jobs, start=1):
        results.append(_run(policy, job))
        if progress:
            progress(done)
    return results
