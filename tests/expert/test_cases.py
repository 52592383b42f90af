"""Hand-made cases: pockets, dead ends, rotations, time and memory limits, determinism, 3D."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from primalctl.core.generators import random_world
from primalctl.core.paths import validate_paths
from primalctl.core.world import World
from primalctl.expert import PLANNER_VERSION, Solution, solve


def solved_and_valid(obstacles, starts, goals, **kw) -> Solution:
    sol = solve(obstacles, starts, goals, **kw)
    assert sol.status == "solved", sol.status
    world = World(obstacles, starts, goals)
    report = validate_paths(world, sol.paths)
    assert report.valid, report.problem
    assert report.sum_of_costs == sol.sum_of_costs and report.makespan == sol.makespan
    assert sol.paths.dtype == np.int64 and sol.paths.shape[1:] == starts.shape
    return sol


def test_corridor_swap_uses_the_side_pocket(drawn, oracle):
    grid, _, _ = drawn(["#######", "#.....#", "###.###", "#######"])
    starts, goals = np.array([[1, 1], [1, 5]]), np.array([[1, 5], [1, 1]])
    sol = solved_and_valid(grid, starts, goals, inflation=1.0)
    assert sol.sum_of_costs == oracle(grid, starts, goals)
    assert (sol.paths[:, :, 0] == 2).any()  # somebody stepped into the pocket


def test_dead_end_corridor_swap_has_no_solution(drawn, oracle):
    grid, _, _ = drawn(["#######", "#.....#", "#######"])
    starts, goals = np.array([[1, 1], [1, 4]]), np.array([[1, 4], [1, 1]])
    assert oracle(grid, starts, goals) is None
    for w in (1.0, 2.0):
        sol = solve(grid, starts, goals, inflation=w)
        assert sol.status == "no_solution" and sol.paths is None and sol.sum_of_costs == -1


def test_rotation_is_illegal_so_the_optimum_waits(oracle):
    grid = np.zeros((2, 3), dtype=bool)
    ring = np.array([[0, 0], [0, 1], [1, 1], [1, 0]])
    goals = np.roll(ring, -1, axis=0)
    sol = solved_and_valid(grid, ring, goals, inflation=1.0)
    opt = oracle(grid, ring, goals)
    assert sol.sum_of_costs == opt
    assert opt > 4  # the one-step rotation (cost 4) is refused by the collision model


def test_inner_goal_of_a_dead_end_is_filled_first(drawn, oracle):
    grid, starts, goals = drawn(["##########", "#AB......#", "###......#", "###.b..a.#", "##########"])
    sol = solved_and_valid(grid, starts, goals, inflation=1.0)
    assert sol.sum_of_costs == oracle(grid, starts, goals)
    solved_and_valid(grid, starts, goals, inflation=3.0)


def test_dead_successors_still_back_propagate():
    # regression: a sub-planner query that reached vertices proven dead by an earlier query must still
    # grow its collision sets from them (this 40x40 world needs agent 20 in its dead end before 46)
    rng = np.random.default_rng(0)
    for size, density, n in [(10, 0.2, 4)] * 3 + [(20, 0.2, 8)] * 3 + [(20, 0.2, 16)] * 3 + [(40, 0.2, 64)] * 3:
        world = random_world(rng, 2, size, density, n)
    solved_and_valid(world.obstacles, world.starts, world.goals, inflation=2.0)


def hard_world() -> World:
    return random_world(np.random.default_rng(5), 2, 40, 0.2, 64)


def test_timeout_returns_on_time():
    world = hard_world()
    for limit in (0.05, 0.3):
        t0 = time.perf_counter()
        sol = solve(world.obstacles, world.starts, world.goals, inflation=1.0, time_limit=limit)
        elapsed = time.perf_counter() - t0
        assert sol.status == "timeout" and sol.paths is None
        assert elapsed <= limit * 1.1 + 0.05
        assert sol.nodes_expanded > 0


def test_memory_limit_fails_only_that_search():
    world = hard_world()
    tiny = solve(world.obstacles, world.starts, world.goals, memory_limit=1000)
    assert tiny.status == "memory" and tiny.paths is None
    mid = solve(world.obstacles, world.starts, world.goals, inflation=1.0, memory_limit=20_000_000, time_limit=20)
    assert mid.status == "memory"
    again = solve(world.obstacles, world.starts, world.goals, inflation=2.0)
    assert again.status == "solved"


def test_same_inputs_same_paths():
    world = random_world(np.random.default_rng(11), 2, 40, 0.2, 48)
    a = solve(world.obstacles, world.starts, world.goals, inflation=2.0)
    b = solve(world.obstacles, world.starts, world.goals, inflation=2.0)
    assert a.status == b.status == "solved"
    assert np.array_equal(a.paths, b.paths) and a.nodes_expanded == b.nodes_expanded


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_3d_worlds(seed):
    world = random_world(np.random.default_rng(seed), 3, 10, 0.1, 24)
    sol = solved_and_valid(world.obstacles, world.starts, world.goals, inflation=2.0)
    assert sol.paths.shape[2] == 3


def test_trivial_worlds():
    grid = np.zeros((3, 3), dtype=bool)
    on_goal = solved_and_valid(grid, np.array([[1, 1]]), np.array([[1, 1]]))
    assert on_goal.sum_of_costs == 0 and on_goal.paths.shape == (1, 1, 2)
    empty = solve(grid, np.zeros((0, 2), dtype=int), np.zeros((0, 2), dtype=int))
    assert empty.status == "solved" and empty.sum_of_costs == 0 and empty.paths.shape == (1, 0, 2)


def test_solution_fields():
    grid = np.zeros((4, 4), dtype=bool)
    sol = solved_and_valid(grid, np.array([[0, 0], [3, 3]]), np.array([[3, 3], [0, 0]]), inflation=1.5)
    assert sol.inflation == 1.5 and sol.planner_version == PLANNER_VERSION and sol.wall_time >= 0
    with pytest.raises(AttributeError):
        sol.status = "timeout"  # frozen


def test_gil_is_released_during_search():
    world = hard_world()
    done = threading.Event()
    ticks = 0

    def work():
        solve(world.obstacles, world.starts, world.goals, inflation=1.0, time_limit=0.5)
        done.set()

    thread = threading.Thread(target=work)
    thread.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    thread.join()
    assert ticks > 50  # the main thread kept running while the search held no GIL
