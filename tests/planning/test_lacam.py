"""LaCAM over the collision shield (planning.lacam): complete where PIBT is not, plans valid under the collision
model."""

import numpy as np
import pytest

from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.core.paths import validate_paths
from primalctl.core.world import World
from primalctl.planning import lacam as lacam_module
from primalctl.planning.base import RankingPolicy
from primalctl.planning.lacam import lacam
from primalctl.planning.rules import progress_rule
from primalctl.planning.shield import (
    DistanceRanker,
    PibtShield,
    constrained_actions,
    distance_first,
    distance_preferences,
)

STAY, DOWN, UP, RIGHT, LEFT = range(5)


def started(world: World, max_steps: int = 256) -> MAPFEnv:
    env = MAPFEnv(world=world, view_size=3, copy_obs=False, max_steps=max_steps)
    env.reset(options={"world": world})
    return env


def search(world: World, max_nodes: int = 5000, max_depth: int = 256):
    env = started(world)
    ranker, shield = DistanceRanker(), PibtShield(0)
    ranker.reset(env)
    shield.reset(env)
    found = lacam(env, ranker, shield, max_nodes, max_depth)
    np.testing.assert_array_equal(env.occ.cells, env.grid.cells(world.starts))  # back at the start
    return env, found


def pibt_solves(world: World, steps: int) -> bool:
    env = started(world)
    shield, rng = PibtShield(0), np.random.default_rng(0)
    shield.reset(env)
    for _ in range(steps):
        _, _, term, _, _ = env.step(shield(env, distance_preferences(env, rng)))
        if term:
            return True
    return False


def drawn(rows: str, starts: list, goals: list) -> World:
    obstacles = np.array([[c == "#" for c in row] for row in rows.split()])
    return World(obstacles, np.array(starts), np.array(goals))


# five agents in a 5x5 world with dead ends, where PIBT (with its swap) goes round in circles
KNOT = drawn("""
.#...
.....
#.#..
###.#
....#
""", [[1, 0], [1, 3], [2, 4], [2, 1], [0, 0]], [[1, 3], [1, 4], [0, 0], [2, 3], [1, 1]])


def test_lacam_solves_what_pibt_does_not():
    assert not pibt_solves(KNOT, 200)
    env, found = search(KNOT)
    assert found.solved
    report = validate_paths(KNOT, env.grid.positions(found.cells))
    assert report.valid and report.reached, str(report)


def test_an_agent_at_home_in_the_mouth_of_a_pocket_comes_out_for_the_one_whose_goal_is_inside():
    """A random 40x40 world (10%, 8 agents) where one agent's goal ends a two-cell pocket whose mouth is another's
    goal: the second must come out, let the first in and follow it. Before the swap's pull worked next to walls,
    no budget (20,000 configurations) solved it; ODrM* does, with makespan 44."""
    world = random_world(np.random.default_rng([90210, 8]), 2, 40, 0.1, 8)
    env, found = search(world, max_nodes=1000)
    assert found.solved
    report = validate_paths(world, env.grid.positions(found.cells))
    assert report.valid and report.reached, str(report)


# World 3 of the 10x10 set has no solution: agents 7 and 5 are shut in a corridor of three cells closed at both ends,
# (9, 6) to (9, 8), and agent 7 must get past agent 5 to its goal at the far end. Every other world is solved.
@pytest.mark.parametrize("dim, size, density, agents, unsolvable", [
    (2, 8, 0.2, 12, ()), (2, 10, 0.3, 10, (3,)), (3, 4, 0.1, 8, ()),
])
def test_plans_are_valid_under_the_collision_model(dim, size, density, agents, unsolvable):
    for k in range(4):
        world = random_world(np.random.default_rng([dim, k]), dim, size, density, agents)
        env, found = search(world, max_nodes=3000)
        assert found.solved is (k not in unsolvable), (k, found.nodes)
        if not found.solved:  # the closed corridor above: agents 5 and 7 alone in a region of three cells
            region = world.padded().components()
            corridor = region == region[tuple(world.starts[7])]
            assert corridor.sum() == 3 and corridor[tuple(world.starts[5])]
        # a shared cell, a swap, a rotation, a jump, a wall, off the map, a wrong start or a goal not held: invalid
        report = validate_paths(world, env.grid.positions(found.cells), require_goals=found.solved)
        assert report.valid and report.reached == found.solved, str(report)


def test_the_budget_and_the_step_limit_are_kept():
    _, found = search(KNOT, max_nodes=3)
    assert not found.solved and found.nodes <= 1 + 3  # the start, and at most one configuration per step
    _, found = search(KNOT, max_depth=5)  # agent 0 alone needs 6 steps
    assert not found.solved and len(found.cells) - 1 <= 5


def test_fixed_moves_come_first_and_conflicts_are_reported():
    prefs = np.array([[STAY, RIGHT, LEFT], [STAY, RIGHT, LEFT]])
    for width, fits in ((3, True), (2, False)):  # A sent onto B's cell: B must make room, which needs a third cell
        env = started(World(np.zeros((1, width), bool), np.array([[0, 0], [0, 1]]), np.array([[0, 0], [0, 1]])))
        cells = env.occ.cells
        actions, valid = constrained_actions(env, prefs, np.array([1, 0]), np.array([cells[1], -1]))
        assert valid is fits
        if fits:
            assert actions.tolist() == [RIGHT, RIGHT]
    _, valid = constrained_actions(env, prefs, np.array([0, 1]), np.array([cells[1], cells[0]]))
    assert not valid  # a swap
    _, valid = constrained_actions(env, prefs, np.array([0, 1]), np.array([cells[0] + 2, -1]))
    assert not valid  # not a neighbouring cell


def test_distance_first_keeps_the_given_order_among_equal_distances():
    env = started(World(np.zeros((3, 3), bool), np.array([[1, 1]]), np.array([[0, 2]])))
    # from the centre, up and right are one step closer, stay is level, down and left one step further
    assert distance_first(env, np.array([[LEFT, STAY, RIGHT, DOWN, UP]])).tolist() == [[RIGHT, UP, STAY, LEFT, DOWN]]
    assert distance_first(env, np.array([[UP, RIGHT, -1, -1, -1]])).tolist() == [[UP, RIGHT, -1, -1, -1]]


class StayFirst(RankingPolicy):
    """A ranking that breaks PIBT's progress rule: every agent would rather stay than move."""

    name = "stay first"
    observes = False

    def reset(self, env: MAPFEnv) -> None:
        pass

    def preferences(self, env: MAPFEnv, obs, info) -> np.ndarray:
        return np.tile(np.arange(env.grid.action_offsets().size), (env.config.num_agents, 1))


def test_deadlock_detection_lets_stuck_agents_rank_distance_first():
    """With every agent ranking stay first, LaCAM's constraints alone move one agent per configuration and 6000
    configurations bring no team home; LaGAT's deadlock detection finds the agents that stand still among the
    same neighbours, ranks their moves distance first, and every team gets home on a valid plan."""
    for k in range(4):
        world = random_world(np.random.default_rng([7, k]), 2, 10, 0.2, 8)
        for deadlock in (False, True):
            env = started(world)
            shield = PibtShield(0)
            shield.reset(env)
            found = lacam(env, StayFirst(), shield, 6000, 256, rules=[progress_rule("deadlock")] if deadlock else ())
            assert found.solved is deadlock, (k, deadlock, found.nodes)
            report = validate_paths(world, env.grid.positions(found.cells), require_goals=found.solved)
            assert report.valid, str(report)


def test_deadlock_detection_looks_two_to_four_configurations_back_among_the_same_neighbours():
    """A hand-built path c0 -> c1 -> c2 (expanded) -> c3 (new) on an open 5x5 world. Agent 0 stands in c3 where it
    stood in c1 with nobody around it either time: stuck at c1; it stood there in c0 too, but beside agent 1,
    so not at c0. Agent 1 stands where it stood in c2 only, one configuration back, which does not count. Agent 2
    stands on its goal: never stuck."""
    world = World(np.zeros((5, 5), bool), np.array([[2, 2], [1, 2], [0, 3]]), np.array([[4, 4], [4, 0], [0, 4]]))
    env = started(world)
    shield = PibtShield(0)
    shield.reset(env)
    rule = progress_rule("deadlock")
    search = lacam_module.LacamSearch(env, StayFirst(), shield, 256, rules=[rule])
    path = [[[2, 2], [1, 2], [0, 3]], [[2, 2], [1, 1], [0, 4]], [[2, 1], [0, 1], [0, 4]], [[2, 2], [0, 1], [0, 4]]]
    nodes = []
    for positions in path:
        nodes.append(search.node(env.grid.cells(np.array(positions)), nodes[-1] if nodes else None))
    c0, c1, c2, c3 = nodes
    c1.tree.clear()
    policy_prefs = c1.prefs.copy()
    env.occ.place(c1.cells)
    stuck_prefs = distance_first(env, policy_prefs)[0]
    assert rule.after(search, c3, c2) == [c1]
    assert c1.stuck.tolist() == [True, False, False]
    assert list(c1.tree) == [()]  # its successors generated afresh, under the new ranks
    assert c0.stuck is None and c2.stuck is None
    # the stuck agent's row ranks distance first there, the others keep the policy's order
    np.testing.assert_array_equal(c1.prefs[0], stuck_prefs)
    np.testing.assert_array_equal(c1.prefs[1:], policy_prefs[1:])
    assert not (stuck_prefs == policy_prefs[0]).all()  # stay first is not distance first: the row did change
    assert rule.after(search, c3, c2) == []  # nothing new: nothing searched again


def test_the_warehouse_aisles_are_passed_with_the_clear_case():
    """The shipped warehouse's one-cell aisles with 100 agents (eval's second placement of seed 777): PIBT's swap with
    its clear case lets agents pass in the aisles, and LaCAM finds a plan within a few hundred configurations, where
    without the clear case it found none in 200,000 (and LaCAM3 without it fails as well)."""
    from pathlib import Path

    from primalctl.evaluation.sources import WorldRequest, build_cells

    world = build_cells(WorldRequest(map=Path("warehouse-48x32"), agents=100, episodes=5, seed=777))[0][0].worlds[1]
    env = started(world)
    ranker, shield = DistanceRanker(0), PibtShield(0)
    ranker.reset(env)
    shield.reset(env)
    found = lacam(env, ranker, shield, 500, 256)
    assert found.solved
    report = validate_paths(world, env.grid.positions(found.cells), require_goals=True)
    assert report.valid, str(report)
