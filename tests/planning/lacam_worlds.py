"""Worlds the LaCAM tests share (test_lacam_budget.py, test_lacam_native.py)."""

import numpy as np

from primalctl.core.generators import random_world
from primalctl.core.world import World


def room_and_a_swap() -> World:
    """A 12x12 room with 40 agents, and walled off beside it a two-cell strip where two agents must swap: never
    solvable, with far more configurations than any search visits, so only a budget ends the search."""
    room = random_world(np.random.default_rng(7), 2, 12, 0.0, 40)
    obstacles = np.ones((14, 12), bool)
    obstacles[:12] = room.obstacles
    obstacles[13, :2] = False
    starts = np.concatenate([room.starts, [[13, 0], [13, 1]]])
    goals = np.concatenate([room.goals, [[13, 1], [13, 0]]])
    return World(obstacles, starts, goals)
