"""Bad input is refused before any search, with a message naming the problem."""

from __future__ import annotations

import numpy as np
import pytest

from primalctl.errors import ConfigError, WorldError
from primalctl.expert import solve

GRID = np.zeros((4, 4), dtype=bool)
GRID[1, 1] = True
S = np.array([[0, 0], [3, 3]])
G = np.array([[3, 3], [0, 0]])


@pytest.mark.parametrize(
    "obstacles,starts,goals,message",
    [
        (GRID, S[:, :1], G, r"starts must have shape \(N, 2\)"),
        (GRID, S, G[:1], r"differ in shape"),
        (GRID, np.array([[0, 0], [4, 0]]), G, r"agent 1: start \(4, 0\) is outside the \(4, 4\) grid"),
        (GRID, np.array([[1, 1], [3, 3]]), G, r"agent 0: start \(1, 1\) is on an obstacle"),
        (GRID, S, np.array([[1, 1], [0, 0]]), r"agent 0: goal \(1, 1\) is on an obstacle"),
        (GRID, np.array([[0, 0], [0, 0]]), G, r"agents 0 and 1 share the start cell \(0, 0\)"),
        (GRID, S, np.array([[2, 2], [2, 2]]), r"agents 0 and 1 share the goal cell \(2, 2\)"),
        (np.zeros(5, dtype=bool), S, G, r"obstacle grid must be 2D or 3D"),
        (GRID, S.astype(float), G, r"starts must be integer array indices"),
    ],
)
def test_world_errors(obstacles, starts, goals, message):
    with pytest.raises(WorldError, match=message):
        solve(obstacles, starts, goals)


def test_goal_outside_the_start_region():
    walled = np.zeros((3, 5), dtype=bool)
    walled[:, 2] = True
    with pytest.raises(WorldError, match=r"agent 0: goal \(0, 4\) is not reachable from its start \(0, 0\)"):
        solve(walled, np.array([[0, 0]]), np.array([[0, 4]]))


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"inflation": 0.5}, r"inflation 0.5 is below 1"),
        ({"inflation": float("nan")}, r"inflation nan is below 1"),
        ({"time_limit": 0}, r"time limit 0 must be a positive, finite number of seconds"),
        ({"time_limit": -1.0}, r"time limit -1.0 must be a positive"),
        ({"memory_limit": 0}, r"memory limit 0 must be a positive number of bytes or None"),
        ({"memory_limit": 2.5}, r"memory limit 2.5 must be a positive number"),
    ],
)
def test_option_errors(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        solve(GRID, S, G, **kwargs)
