"""Tiny hand-built worlds with valid paths (agents in parallel lanes) for the AirSim tests."""

from __future__ import annotations

import numpy as np

from primalctl.core.world import World


def lanes_3d() -> tuple[World, np.ndarray]:
    """3 agents in a 4x4x3 grid: one flies east, one waits a step then flies east, one climbs then east."""
    d1 = [(0, 0, 0), (0, 1, 0), (0, 2, 0), (0, 3, 0)]
    d2 = [(1, 0, 1), (1, 0, 1), (1, 1, 1), (1, 2, 1)]
    d3 = [(2, 0, 0), (2, 0, 1), (2, 0, 2), (2, 1, 2)]
    paths = np.array([d1, d2, d3], dtype=np.int64).transpose(1, 0, 2)  # (T+1, N, 3)
    world = World(np.zeros((4, 4, 3), dtype=bool), paths[0], paths[-1])
    return world.validate(), paths


def lanes_2d() -> tuple[World, np.ndarray]:
    """2 agents in a 3x4 grid flying east in rows 0 and 2."""
    paths = np.array([[(0, c), (2, c)] for c in range(4)], dtype=np.int64)
    world = World(np.zeros((3, 4), dtype=bool), paths[0], paths[-1])
    return world.validate(), paths


def head_on_2d() -> tuple[World, np.ndarray]:
    """2 agents in one row both entering the middle cell at step 0: a collision."""
    paths = np.array([[(0, 0), (0, 2)], [(0, 1), (0, 1)], [(0, 2), (0, 0)]], dtype=np.int64)
    world = World(np.zeros((1, 3), dtype=bool), paths[0], paths[-1])
    return world, paths
