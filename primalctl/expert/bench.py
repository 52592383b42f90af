"""The expert benchmark: ODrM* on random worlds like PRIMAL's (goals in the start's region).

``run_expert_bench`` returns a plain dict (JSON-ready) with, per set, the instances tried, how many were
solved, and the total and median wall time. Instances come from ``random_world`` with one seeded
``numpy.random.Generator`` per set, so every run sees the same worlds.
"""

from __future__ import annotations

import platform
import statistics
import time
from dataclasses import dataclass

import numpy as np

from primalctl.core.generators import random_world
from primalctl.core.paths import validate_paths
from primalctl.errors import ConfigError
from primalctl.expert.planner import PLANNER_VERSION, solve


@dataclass(frozen=True)
class BenchSet:
    dim: int
    size: int
    density: float
    agents: int
    instances: int

    @property
    def name(self) -> str:
        side = "x".join([str(self.size)] * self.dim)
        return f"{side} d{self.density:g} n{self.agents}"


# The sets of the reference table (../shared/reference/README.md) and the 3D target.
SETS = (
    BenchSet(2, 20, 0.2, 8, 20),
    BenchSet(2, 20, 0.2, 16, 20),
    BenchSet(2, 40, 0.2, 16, 20),
    BenchSet(2, 40, 0.1, 32, 20),
    BenchSet(2, 40, 0.2, 64, 10),
    BenchSet(2, 40, 0.3, 32, 10),
    BenchSet(2, 80, 0.1, 128, 10),
    BenchSet(2, 80, 0.2, 256, 10),
    BenchSet(2, 160, 0.0, 512, 10),
    BenchSet(3, 32, 0.1, 64, 10),
)
QUICK = (
    BenchSet(2, 20, 0.2, 8, 5),
    BenchSet(2, 40, 0.2, 64, 3),
    BenchSet(3, 32, 0.1, 64, 2),
)


def run_set(spec: BenchSet, *, seed: int, inflation: float, time_limit: float, check: bool) -> dict:
    """Solve every instance of one set; times are the planner's wall time per instance."""
    rng = np.random.default_rng([seed, spec.dim, spec.size, int(spec.density * 1000), spec.agents])
    times, statuses, costs, nodes = [], [], [], []
    for _ in range(spec.instances):
        world = random_world(rng, spec.dim, spec.size, spec.density, spec.agents)
        sol = solve(world.obstacles, world.starts, world.goals, inflation=inflation, time_limit=time_limit)
        if check and sol.status == "solved" and not validate_paths(world, sol.paths).valid:
            raise AssertionError(f"{spec.name}: the expert returned an invalid plan")
        times.append(sol.wall_time)
        statuses.append(sol.status)
        costs.append(sol.sum_of_costs)
        nodes.append(sol.nodes_expanded)
    solved = [t for t, s in zip(times, statuses, strict=False) if s == "solved"]
    return {
        "set": spec.name,
        "dim": spec.dim,
        "size": spec.size,
        "density": spec.density,
        "agents": spec.agents,
        "instances": spec.instances,
        "solved": len(solved),
        "statuses": {s: statuses.count(s) for s in sorted(set(statuses))},
        "total_time_s": round(sum(times), 4),
        "median_time_s": round(statistics.median(times), 5),
        "max_time_s": round(max(times), 4),
        "mean_sum_of_costs_solved": round(statistics.mean([c for c in costs if c >= 0]), 1) if solved else None,
        "nodes_expanded": int(sum(nodes)),
    }


def run_expert_bench(
    *,
    quick: bool = False,
    seed: int = 0,
    inflation: float = 2.0,
    time_limit: float = 10.0,
    check: bool = True,
    sets: tuple[BenchSet, ...] | None = None,
) -> dict:
    """Run the benchmark sets (``quick``: a small subset) and return a JSON-ready dict."""
    if inflation < 1.0 or time_limit <= 0:
        raise ConfigError("benchmark needs inflation >= 1 and a positive time limit")
    chosen = sets if sets is not None else (QUICK if quick else SETS)
    t0 = time.perf_counter()
    rows = [run_set(s, seed=seed, inflation=inflation, time_limit=time_limit, check=check) for s in chosen]
    return {
        "benchmark": "expert",
        "planner_version": PLANNER_VERSION,
        "inflation": inflation,
        "time_limit_s": time_limit,
        "seed": seed,
        "quick": quick,
        "machine": platform.machine(),
        "python": platform.python_version(),
        "sets": rows,
        "elapsed_s": round(time.perf_counter() - t0, 2),
    }
