"""The team's distance maps (``_native.goal_distances``, ``MAPFEnv.goal_distances``): the same values as one
breadth-first search per goal (``_native.distance_map``, the search they replaced), whatever the thread count,
and the thread count taken from the environment (``core.threads``)."""

import numpy as np
import pytest

from primalctl import _native
from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.core.grid import PaddedGrid
from primalctl.core.threads import native_threads
from primalctl.errors import ConfigError


def one_by_one(grid: PaddedGrid, goals: np.ndarray) -> np.ndarray:
    out = np.empty((len(goals), grid.volume), dtype=np.int32)
    for k, goal in enumerate(goals):
        _native.distance_map(grid.blocked, grid.pad, int(goal), out[k])
    return out


def team(grid: PaddedGrid, goals: np.ndarray, threads: int) -> np.ndarray:
    out = np.full((len(goals), grid.volume), 7, dtype=np.int32)
    _native.goal_distances(grid.blocked, grid.pad, goals, out, threads)
    return out


@pytest.mark.parametrize("shape, density, pad", [
    ((12, 17), 0.0, 1),    # open box: the Manhattan distance, no search
    ((9, 9, 6), 0.0, 2),   # open box in 3D
    ((20, 20), 0.2, 1),
    ((15, 31), 0.4, 3),    # many components: cells apart from the goal's stay -1
    ((8, 7, 9), 0.3, 1),
    ((1, 9), 0.0, 1),      # a corridor
])
def test_maps_equal_one_search_per_goal_for_any_thread_count(shape, density, pad):
    rng = np.random.default_rng([3, len(shape), int(density * 10)])
    grid = PaddedGrid(rng.random(shape) < density, pad)
    free = np.flatnonzero(grid.blocked.reshape(-1) == 0)
    goals = np.ascontiguousarray(rng.choice(free, size=min(len(free), 40), replace=False), dtype=np.int64)
    expected = one_by_one(grid, goals)
    for threads in (1, 2, 3, 64):
        np.testing.assert_array_equal(team(grid, goals, threads), expected)


def test_a_grid_with_one_obstacle_is_searched_not_boxed():
    obstacles = np.zeros((6, 6), dtype=bool)
    obstacles[2, 1:5] = True  # a wall the Manhattan distance would cut through
    grid = PaddedGrid(obstacles, 1)
    goals = grid.cells(np.array([[0, 2], [5, 5]]))
    np.testing.assert_array_equal(team(grid, goals, 2), one_by_one(grid, goals))
    assert team(grid, goals, 1)[0].reshape(8, 8)[4, 3] == 7  # (3, 2) from (0, 2): around the wall, not 3


def test_environment_maps_do_not_depend_on_threads(monkeypatch):
    world = random_world(np.random.default_rng(5), 2, 24, 0.25, 30)
    maps = {}
    for threads in ("1", "2"):
        monkeypatch.setenv("PRIMALCTL_THREADS", threads)
        env = MAPFEnv(world=world, view_size=3, copy_obs=False)
        env.reset(options={"world": world})
        maps[threads] = env.goal_distances().copy()
    np.testing.assert_array_equal(maps["1"], maps["2"])
    np.testing.assert_array_equal(maps["1"], one_by_one(env.grid, env.goal_cells))


def test_a_bad_thread_count_is_refused():
    grid = PaddedGrid(np.zeros((4, 4), dtype=bool), 1)
    with pytest.raises(ValueError, match="threads must be at least 1, got 0"):
        team(grid, grid.cells(np.array([[0, 0]])), 0)


@pytest.mark.parametrize("environ, threads", [
    ({"PRIMALCTL_THREADS": "3", "OMP_NUM_THREADS": "1"}, 3),  # primalctl's own variable first
    ({"OMP_NUM_THREADS": "1"}, 1),                           # then the convention the project's runs use
    ({"PRIMALCTL_THREADS": " ", "OMP_NUM_THREADS": "2"}, 2),  # blank counts as unset
    ({"OMP_NUM_THREADS": "3,1"}, 3),                         # OpenMP's nested list: its first level
])
def test_thread_count_from_the_environment(environ, threads):
    assert native_threads(environ) == threads


def test_thread_count_defaults_to_the_usable_cores():
    cores = native_threads({})
    assert cores >= 1
    assert native_threads({"OMP_NUM_THREADS": "lots"}) == cores  # not primalctl's variable: ignored


@pytest.mark.parametrize("value", ["0", "two", "-1", "1.5"])
def test_a_bad_thread_variable_names_itself(value):
    with pytest.raises(ConfigError, match=f"PRIMALCTL_THREADS='{value}' must be a whole number of threads"):
        native_threads({"PRIMALCTL_THREADS": value})
