"""LaCAM's search budget (planning.lacam.SearchBudget): configurations, seconds of wall time, or both."""

import time

import numpy as np
import pytest
from lacam_worlds import room_and_a_swap  # tests/planning/lacam_worlds.py

from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.core.world import World
from primalctl.planning.lacam import LACAM_NODES, SearchBudget, lacam
from primalctl.planning.shield import DistanceRanker, PibtShield


def search(world: World, budget):
    env = MAPFEnv(world=world, view_size=3, copy_obs=False, max_steps=256)
    env.reset(options={"world": world})
    ranker, shield = DistanceRanker(), PibtShield(0)
    ranker.reset(env)
    shield.reset(env)
    t0 = time.perf_counter()
    found = lacam(env, ranker, shield, budget, 256)
    return found, time.perf_counter() - t0


def test_the_clock_alone_ends_a_search_that_would_not_end():
    found, seconds = search(room_and_a_swap(), SearchBudget(nodes=None, seconds=0.05))
    assert not found.solved and found.nodes > 1
    assert seconds >= 0.05  # the clock, not the stack running dry, ended it
    assert seconds < 30.0  # very loose (the machine is shared): the point is that it ends at all


def test_whichever_budget_ends_first_stops_the_search():
    found, _ = search(room_and_a_swap(), SearchBudget(nodes=20, seconds=60.0))
    assert not found.solved and found.nodes <= 20


def test_a_budget_not_reached_changes_nothing():
    world = random_world(np.random.default_rng([5150, 1]), 2, 10, 0.2, 8)
    by_nodes, _ = search(world, 3000)  # an int is a node budget, no clock
    timed, _ = search(world, SearchBudget(3000, 5.0))
    assert by_nodes.solved and timed.solved and by_nodes.nodes == timed.nodes
    np.testing.assert_array_equal(by_nodes.cells, timed.cells)


def test_the_default_is_the_node_budget_without_a_clock():
    assert SearchBudget() == SearchBudget(LACAM_NODES, None)
    with pytest.raises(ValueError, match="a node budget, a time limit or both"):
        SearchBudget(nodes=None)
