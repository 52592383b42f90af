"""The ODrM* baseline (``--baseline odrm``): the expert on the evaluation's own instances.

Searches run in ``workers`` threads (the native planner releases the GIL), each with its own time limit;
results come back in instance order.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

from primalctl.core.world import World
from primalctl.evaluation.errors import EvaluationError
from primalctl.expert import solve
from primalctl.expert.solution import Solution

BASELINES = ("odrm",)
PRIMAL_INFLATION = 10.0  # the inflation of the ODrM* lines in PRIMAL's published plots


@dataclass(frozen=True)
class BaselineSpec:
    name: str = "odrm"
    time_limit: float = 10.0
    inflation: float = 2.0

    def check(self) -> BaselineSpec:
        if self.name not in BASELINES:
            raise EvaluationError(f"baseline {self.name!r} is not one of {', '.join(BASELINES)}")
        if not self.time_limit > 0:
            raise EvaluationError(f"--baseline-time-limit {self.time_limit} must be a positive number of seconds")
        if not self.inflation >= 1.0:
            raise EvaluationError(f"--baseline-inflation {self.inflation} must be at least 1")
        return self


def solve_worlds(spec: BaselineSpec, worlds: Sequence[World], workers: int = 1,
                 progress: Callable[[int], None] | None = None) -> list[Solution]:
    """The expert's solution (or failure) for every world, in order."""

    def one(world: World) -> Solution:
        return solve(world.obstacles, world.starts, world.goals, inflation=spec.inflation,
                     time_limit=spec.time_limit)

    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        results = []
        for done, sol in enumerate(pool.map(one, worlds), start=1):
            results.append(sol)
            if progress:
                progress(done)
    return results
