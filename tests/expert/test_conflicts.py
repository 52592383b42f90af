"""The expert's native conflict checks judge joint moves exactly like the collision model (Occupancy)."""

from __future__ import annotations

import numpy as np
import pytest

from primalctl import _native
from primalctl.core.collision import Occupancy
from primalctl.core.grid import PaddedGrid, action_deltas


def random_joint_moves(seed: int, dim: int, count: int):
    """Dense random agents on small grids with random actions (targets inside the grid, not on walls)."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        shape = tuple(int(x) for x in rng.integers(2, 5, size=dim))
        obstacles = rng.random(shape) < 0.15
        grid = PaddedGrid(obstacles, 1)
        free = np.argwhere(~obstacles)
        if len(free) < 2:
            continue
        n = int(rng.integers(2, len(free) + 1))
        pos = free[rng.choice(len(free), n, replace=False)]
        deltas = action_deltas(dim)
        tgt = pos + deltas[rng.integers(0, len(deltas), size=n)]
        inside = ((tgt >= 0) & (tgt < np.array(shape))).all(axis=1)
        tgt[~inside] = pos[~inside]
        tgt[obstacles[tuple(tgt.T)]] = pos[obstacles[tuple(tgt.T)]]
        yield grid, grid.cells(pos), grid.cells(tgt)


def refused_by_model(grid: PaddedGrid, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    return Occupancy(grid, src).apply_targets(dst).collided.astype(bool)


@pytest.mark.parametrize("dim", [2, 3])
def test_full_check_matches_collision_model(dim):
    illegal_seen = legal_seen = 0
    for grid, src, dst in random_joint_moves(7 + dim, dim, 1500):
        refused = refused_by_model(grid, src, dst)
        labels = np.array(_native.expert_conflicts(grid.blocked, grid.pad, src, dst))
        assert (labels >= 0).any() == refused.any()
        illegal_seen += int(refused.any())
        legal_seen += int(not refused.any())
    assert illegal_seen > 100 and legal_seen > 100


@pytest.mark.parametrize("dim", [2, 3])
def test_od_incremental_check_matches_collision_model(dim):
    for grid, src, dst in random_joint_moves(30 + dim, dim, 1500):
        refused = refused_by_model(grid, src, dst)
        assert (_native.expert_od_conflicts(src, dst) >= 0) == refused.any()


def test_test_oracle_mirror_matches_collision_model(mirror_legal):
    for grid, src, dst in random_joint_moves(99, 2, 1000):
        s = tuple(map(tuple, grid.positions(src)))
        d = tuple(map(tuple, grid.positions(dst)))
        assert mirror_legal(s, d) == (not refused_by_model(grid, src, dst).any())


def test_rotation_follow_and_swap_cases():
    grid = PaddedGrid(np.zeros((2, 3), dtype=bool), 1)
    ring = grid.cells(np.array([[0, 0], [0, 1], [1, 1], [1, 0]]))
    turned = np.roll(ring, -1)
    labels = _native.expert_conflicts(grid.blocked, grid.pad, ring, turned)
    assert labels == [0, 0, 0, 0]  # a 4-cycle: all four agents in one conflict group
    chain = grid.cells(np.array([[0, 0], [0, 1], [0, 2]]))
    follow = grid.cells(np.array([[0, 1], [0, 2], [1, 2]]))
    assert _native.expert_conflicts(grid.blocked, grid.pad, chain, follow) == [-1, -1, -1]
    swap_to = grid.cells(np.array([[0, 1], [0, 0], [0, 2]]))
    assert _native.expert_conflicts(grid.blocked, grid.pad, chain, swap_to) == [0, 0, -1]
