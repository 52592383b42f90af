"""Inflation 1.0 gives the optimum of the brute-force oracle; inflation w stays within w times it."""

from __future__ import annotations

import numpy as np
import pytest

from primalctl.core.generators import random_world
from primalctl.core.paths import validate_paths
from primalctl.core.world import World
from primalctl.expert import solve


def small_worlds(seed: int, count: int, dim: int):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        size = int(rng.integers(3, 7)) if dim == 2 else int(rng.integers(2, 5))
        density = float(rng.choice([0.0, 0.15, 0.3]))
        agents = int(rng.integers(2, 5 if dim == 2 else 4))
        try:
            out.append(random_world(rng, dim, size, density, agents))
        except Exception:  # too many agents for the free cells: draw again
            continue
    return out


def check(world: World, sol, bound: float, optimum: int | None) -> None:
    if optimum is None:
        assert sol.status == "no_solution"
        return
    assert sol.status == "solved", sol
    report = validate_paths(world, sol.paths)
    assert report.valid, report.problem
    assert report.sum_of_costs == sol.sum_of_costs
    assert report.makespan == sol.makespan
    assert optimum <= sol.sum_of_costs <= bound * optimum + 1e-9


@pytest.mark.parametrize("dim,seed", [(2, 1), (2, 2), (2, 3), (3, 4)])
def test_matches_brute_force(oracle, dim, seed):
    for world in small_worlds(seed, 25, dim):
        opt = oracle(world.obstacles, world.starts, world.goals)
        for w in (1.0, 1.5, 3.0):
            sol = solve(world.obstacles, world.starts, world.goals, inflation=w, time_limit=10.0)
            check(world, sol, w, opt)
            if w == 1.0 and opt is not None:
                assert sol.sum_of_costs == opt, (world, opt, sol.sum_of_costs)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10, 20))
def test_matches_brute_force_many(oracle, seed):
    for world in small_worlds(seed, 40, 2 if seed % 3 else 3):
        opt = oracle(world.obstacles, world.starts, world.goals)
        for w in (1.0, 2.0):
            check(world, solve(world.obstacles, world.starts, world.goals, inflation=w), w, opt)


# Instances where parked agents wall others off or force detours: each once broke optimality or
# completeness of a development version of the parked-walls heuristic (see docs/expert.md).
WALL_CASES = [
    ([[1, 0, 1, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]],
     [[0, 3], [2, 2], [3, 0], [2, 3]], [[3, 1], [3, 2], [2, 0], [2, 1]]),
    ([[1, 1, 1, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 1], [1, 0, 0, 1, 0], [1, 0, 0, 1, 0]],
     [[1, 0], [2, 1], [1, 2]], [[1, 3], [1, 0], [1, 2]]),
    ([[0, 0, 0, 1, 0, 1], [0, 1, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0], [1, 0, 0, 0, 0, 0],
      [0, 0, 0, 0, 0, 0]],
     [[2, 5], [1, 2], [2, 0], [1, 4]], [[1, 2], [4, 5], [2, 4], [1, 3]]),
    ([[0] * 6] * 6, [[5, 5], [1, 0], [4, 1], [2, 4]], [[3, 4], [3, 5], [2, 1], [3, 2]]),
]


@pytest.mark.parametrize("case", range(len(WALL_CASES)))
def test_parked_walls_cases(oracle, case):
    rows, starts, goals = WALL_CASES[case]
    world = World(np.array(rows, dtype=bool), np.array(starts), np.array(goals)).validate()
    opt = oracle(world.obstacles, world.starts, world.goals)
    for w in (1.0, 2.0):
        sol = solve(world.obstacles, world.starts, world.goals, inflation=w, time_limit=10.0)
        check(world, sol, w, opt)
        if w == 1.0:
            assert sol.sum_of_costs == opt


def test_solve_world_is_solve_on_a_shared_grid():
    """DAgger's labeller searches through ``solve_world`` with one grid per episode: the same plans as ``solve``."""
    from primalctl.expert import solve_world

    rng = np.random.default_rng(3)
    for w in small_worlds(11, 40, 2):
        a = solve(w.obstacles, w.starts, w.goals, inflation=1.0, time_limit=5.0)
        order = rng.permutation(w.num_agents)
        shared = w.with_agents(w.starts[order], w.goals[order])
        b = solve_world(shared, inflation=1.0, time_limit=5.0)
        c = solve(w.obstacles, w.starts[order], w.goals[order], inflation=1.0, time_limit=5.0)
        assert a.status == b.status == c.status
        assert b.sum_of_costs == a.sum_of_costs
        if b.solved:
            assert np.array_equal(b.paths, c.paths)
