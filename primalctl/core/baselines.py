"""A classical decentralised baseline: every agent steps greedily along its own shortest path.

Each agent takes, among its currently valid actions, the one that most reduces its BFS distance to its
goal (staying when none does). It ignores other agents' plans, so it can deadlock: a floor, not a rival.
"""

from __future__ import annotations

import numpy as np

from primalctl.core.grid import action_deltas
from primalctl.core.world import World


class ShortestPathPolicy:
    """Greedy shortest-path actions for a world's agents (distance maps: N x volume int32)."""

    def __init__(self, world: World) -> None:
        grid = world.padded()
        self.dim = world.dim
        self.maps = np.stack([grid.distance_map(g) for g in world.goals]).reshape(world.num_agents, -1)
        self.maps = np.where(self.maps < 0, np.iinfo(np.int32).max, self.maps)
        self.shape = np.asarray(world.shape)
        self.deltas = action_deltas(world.dim)

    def __call__(self, positions: np.ndarray, valid: np.ndarray) -> np.ndarray:
        nbr = positions[:, None, :] + self.deltas[None]  # (N, A, D)
        inside = ((nbr >= 0) & (nbr < self.shape)).all(axis=2)
        flat = np.ravel_multi_index(tuple(np.clip(nbr, 0, self.shape - 1).transpose(2, 0, 1)), tuple(self.shape))
        dist = np.take_along_axis(self.maps, flat, axis=1).astype(np.int64)
        dist = np.where(inside & valid.astype(bool), dist, np.iinfo(np.int64).max)
        return np.argmin(dist, axis=1)  # ties (e.g. on the goal) favour action 0, stay
