"""Large neighbourhood search on LaCAM's plans (planning.lacam.refine, src/native/refine.cpp): refined plans stay
valid under the collision model and solved, never cost more, and are shorter where the first plan wastes steps."""

import numpy as np
import pytest

from primalctl import _native
from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.core.paths import validate_paths
from primalctl.core.world import World
from primalctl.planning.lacam import SearchResult, lacam, refine
from primalctl.planning.shield import DistanceRanker, PibtShield


def started(world: World) -> MAPFEnv:
    env = MAPFEnv(world=world, view_size=3, copy_obs=False, max_steps=256)
    env.reset(options={"world": world})
    return env


def first_plan(world: World) -> tuple[MAPFEnv, SearchResult]:
    env = started(world)
    ranker, shield = DistanceRanker(), PibtShield(0)
    ranker.reset(env)
    shield.reset(env)
    return env, lacam(env, ranker, shield, 3000, 256)


def report(env: MAPFEnv, world: World, cells: np.ndarray):
    return validate_paths(world, env.grid.positions(cells))


@pytest.mark.parametrize("dim, size, density, agents", [(2, 10, 0.3, 12), (2, 20, 0.2, 48), (3, 6, 0.1, 16)])
def test_refined_plans_are_valid_solved_and_never_cost_more(dim, size, density, agents):
    lowered = 0
    for k in range(4):
        world = random_world(np.random.default_rng([7, dim, k]), dim, size, density, agents)
        env, found = first_plan(world)
        if not found.solved:
            continue
        refined = refine(env, found, 4 * agents, seed=k, horizon=256)
        before, after = report(env, world, found.cells), report(env, world, refined.cells)
        # a shared cell, a swap, a rotation, a jump, a wall, a wrong start or an agent off its goal: invalid
        assert after.valid and after.reached, str(after)
        assert refined.refined == (before.sum_of_costs, after.sum_of_costs)
        assert after.sum_of_costs <= before.sum_of_costs
        lowered += after.sum_of_costs < before.sum_of_costs
    assert lowered >= 2  # crowded first plans waste steps; the search finds some of them


def drawn(rows: str, starts: list, goals: list) -> World:
    obstacles = np.array([[c == "#" for c in row] for row in rows.split()])
    return World(obstacles, np.array(starts), np.array(goals))


def test_a_wasteful_plan_becomes_the_optimal_one_with_following():
    """Two agents in a corridor, both going right; the plan given makes the back one wait two steps. The optimum
    has it follow the front one at once (following is allowed): both arrive at step 3."""
    world = drawn("......", [[0, 0], [0, 1]], [[0, 3], [0, 4]])
    env = started(world)
    rows = [[0, 1], [0, 2], [0, 3], [1, 4], [2, 4], [3, 4]]  # column of (back, front) per step
    cells = np.stack([env.grid.cells(np.array([[0, a], [0, b]])) for a, b in rows])
    refined = refine(env, SearchResult(cells, True, 0), rounds=4, seed=0, horizon=20)
    assert refined.refined == (5 + 3, 3 + 3)
    np.testing.assert_array_equal(env.grid.positions(refined.cells)[:, :, 1], [[0, 1], [1, 2], [2, 3], [3, 4]])


def test_no_swap_and_no_rotation_even_when_cheaper():
    """Four agents on a 2x2 ring, each going to the next cell: the rotation (cost 4) is refused by the collision
    model, and so is any swap; what the search keeps must replay cleanly."""
    world = drawn("""
    ...
    ...
    """, [[0, 0], [0, 1], [1, 1], [1, 0]], [[0, 1], [1, 1], [1, 0], [0, 0]])
    env, found = first_plan(world)
    assert found.solved
    refined = refine(env, found, 50, seed=1, horizon=256)
    after = report(env, world, refined.cells)
    assert after.valid and after.reached, str(after)
    assert after.sum_of_costs > 4  # the rotation would cost 4


def test_same_seed_same_plan_and_unsolved_or_zero_rounds_untouched():
    world = random_world(np.random.default_rng([7, 2, 1]), 2, 20, 0.2, 48)
    env, found = first_plan(world)
    assert found.solved
    a, b = (refine(env, found, 40, seed=3, horizon=256) for _ in range(2))
    np.testing.assert_array_equal(a.cells, b.cells)
    assert refine(env, found, 0, seed=3, horizon=256) is found
    partial = SearchResult(found.cells[:2], False, found.nodes)
    assert refine(env, partial, 40, seed=3, horizon=256) is partial


def test_a_time_limit_stops_the_rounds_and_a_loose_one_changes_nothing():
    from primalctl import _native

    world = random_world(np.random.default_rng([7, 2, 1]), 2, 20, 0.2, 48)
    env, found = first_plan(world)
    args = (env.grid.blocked, env.grid.pad, np.ascontiguousarray(found.cells, dtype=np.int64), env.goal_cells,
            env.goal_distances(), 256, 40, 8, 3)
    _, rounds, _, _, before, after = _native.refine_plan(*args, 0.0)  # the clock has run out before the first round
    assert rounds == 0 and after == before
    _, rounds, _, _, _, after = _native.refine_plan(*args, 60.0)
    assert rounds == 40
    bounded = refine(env, found, 40, seed=3, horizon=256, seconds=60.0)
    np.testing.assert_array_equal(bounded.cells, refine(env, found, 40, seed=3, horizon=256).cells)
    assert bounded.refined[1] == after < before


def test_the_native_call_refuses_plans_that_do_not_end_on_the_goals():
    world = drawn("....", [[0, 0]], [[0, 3]])
    env = started(world)
    cells = env.grid.cells(np.array([[0, 0]]))[None]
    with pytest.raises(ValueError, match="does not end on every goal"):
        _native.refine_plan(env.grid.blocked, env.grid.pad, cells, env.goal_cells, env.goal_distances(), 10, 1, 8, 0)
    with pytest.raises(ValueError, match="plan must be"):
        _native.refine_plan(env.grid.blocked, env.grid.pad, cells[0], env.goal_cells, env.goal_distances(), 10, 1, 8,
                            0)
