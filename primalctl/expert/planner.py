"""``solve``: validate a world, run the native ODrM* search with the GIL released, return a Solution."""

from __future__ import annotations

import math
import time

import numpy as np

from primalctl import _native
from primalctl.core.paths import costs
from primalctl.core.world import World
from primalctl.errors import ConfigError
from primalctl.expert.solution import Solution

PLANNER_VERSION = "odrmstar-1"


def _check_options(inflation: float, time_limit: float, memory_limit: int | None) -> None:
    if not isinstance(inflation, (int, float)) or math.isnan(inflation) or inflation < 1.0:
        raise ConfigError(f"inflation {inflation!r} is below 1: use 1.0 for optimal plans or w > 1 for w-bounded ones")
    if not isinstance(time_limit, (int, float)) or not time_limit > 0 or math.isinf(time_limit):
        raise ConfigError(f"time limit {time_limit!r} must be a positive, finite number of seconds")
    if memory_limit is not None and (
        isinstance(memory_limit, bool) or not isinstance(memory_limit, (int, np.integer)) or memory_limit <= 0
    ):
        raise ConfigError(f"memory limit {memory_limit!r} must be a positive number of bytes or None")


def solve(
    obstacles: np.ndarray,
    starts: np.ndarray,
    goals: np.ndarray,
    *,
    inflation: float = 1.0,
    time_limit: float = 10.0,
    memory_limit: int | None = None,
) -> Solution:
    """Plan collision-free paths for every agent with ODrM*.

    ``obstacles`` is a bool array (H, W) or (X, Y, Z); ``starts``/``goals`` int arrays (N, D) of array
    indices. ``inflation`` w >= 1 bounds the cost at w times the optimum (1.0: optimal). ``time_limit`` is
    in seconds (fractions allowed); ``memory_limit`` caps the planner's own state in bytes (approximate
    accounting) and fails only this search with status "memory". Invalid input raises WorldError or
    ConfigError before any search.
    """
    return solve_world(World(obstacles, starts, goals), inflation=inflation, time_limit=time_limit,
                       memory_limit=memory_limit)


def solve_world(world: World, *, inflation: float = 1.0, time_limit: float = 10.0,
                memory_limit: int | None = None) -> Solution:
    """``solve`` for a ``World``: the same checks and search, reusing the world's cached padded grid and
    connected components (``World.with_agents`` shares them between searches on one obstacle grid)."""
    _check_options(inflation, time_limit, memory_limit)
    world.validate()
    grid = world.padded()
    t0 = time.perf_counter()
    status, cells, _cost, expanded, _mem, _planners = _native.expert_solve(
        grid.blocked, grid.pad, grid.cells(world.starts), grid.cells(world.goals),
        float(inflation), float(time_limit), -1 if memory_limit is None else int(memory_limit),
    )
    wall = time.perf_counter() - t0
    paths, soc, makespan = None, -1, -1
    if status == "solved":
        paths = grid.positions(np.asarray(cells, dtype=np.int64))
        soc, makespan = costs(paths, world.goals)
    return Solution(status, paths, soc, makespan, int(expanded), wall, float(inflation), PLANNER_VERSION)
