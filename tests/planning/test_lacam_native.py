"""LaCAM's native loop (src/native/lacam.cpp) against the Python reference (planning.lacam.LacamSearch): the same plans,
solved flags, node counts and draws from the ranker's generator, for shortest-path preferences."""

import time

import numpy as np
import pytest
from lacam_worlds import room_and_a_swap  # tests/planning/lacam_worlds.py

from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.core.paths import validate_paths
from primalctl.core.world import World
from primalctl.planning import lacam as lacam_module
from primalctl.planning.lacam import SearchBudget, lacam, native_ranked
from primalctl.planning.rules import progress_rule
from primalctl.planning.shield import DistanceRanker, PibtShield


def started(world: World, seed: int = 0, guide_margin: int | None = None):
    env = MAPFEnv(world=world, view_size=3, copy_obs=False, max_steps=256)
    env.reset(options={"world": world})
    ranker, shield = DistanceRanker(seed, guide_margin), PibtShield(seed)
    ranker.reset(env)
    shield.reset(env)
    return env, ranker, shield


def both(world: World, budget: SearchBudget, max_depth: int = 256, seed: int = 0, samples: int = 1,
         guide_margin: int | None = None):
    """The Python and the native search from the same start, and each ranker's generator state afterwards."""
    env, ranker, shield = started(world, seed, guide_margin)
    python = lacam_module.LacamSearch(env, ranker, shield, max_depth, samples=samples).run(budget)
    python_state = ranker.generator.bit_generator.state
    env, ranker, shield = started(world, seed, guide_margin)
    native = lacam_module.native_lacam(env, ranker, shield, budget, max_depth, samples)
    np.testing.assert_array_equal(env.occ.cells, env.grid.cells(world.starts))  # back at the start
    return python, native, python_state, ranker.generator.bit_generator.state


# (dim, side, density, agents, world seed, node budget): what the Python search makes of each, pinned.
WORLDS = {
    "2d-8-20%-12": ((2, 8, 0.2, 12, [2, 0]), 3000, True, 14),
    "2d-10-30%-10-closed-corridor": ((2, 10, 0.3, 10, [2, 3]), 3000, False, 2597),  # the stack runs dry
    "2d-8-20%-36-budget": ((2, 8, 0.2, 36, [2, 8, 4]), 50, False, 50),  # the node budget ends it (91 solve it)
    "2d-16-30%-60-long": ((2, 16, 0.3, 60, [2, 16, 4]), 1500, True, 69),
    "2d-16-30%-60-dry": ((2, 16, 0.3, 60, [2, 16, 3]), 1500, False, 1230),
    "2d-32-20%-64": ((2, 32, 0.2, 64, [2, 0]), 3000, True, 44),
    "2d-12-0%-60": ((2, 12, 0.0, 60, [2, 1]), 3000, True, 23),
    "3d-4-10%-8": ((3, 4, 0.1, 8, [3, 2]), 3000, True, 8),
    "3d-5-20%-50": ((3, 5, 0.2, 50, [3, 5, 3]), 1500, True, 18),
    "3d-4-0%-40": ((3, 4, 0.0, 40, [3, 4, 1]), 1500, True, 16),
}


@pytest.mark.parametrize("name", WORLDS)
def test_native_and_python_searches_give_the_same_plans(name):
    (dim, side, density, agents, seed), nodes, solved, generated = WORLDS[name]
    world = random_world(np.random.default_rng(seed), dim, side, density, agents)
    python, native, python_state, native_state = both(world, SearchBudget(nodes))
    assert (python.solved, python.nodes) == (solved, generated)  # the world is still the one pinned
    assert (native.solved, native.nodes) == (python.solved, python.nodes)
    np.testing.assert_array_equal(native.cells, python.cells)
    assert native_state == python_state  # the generator drew as much, so later draws agree too
    report = validate_paths(world, started(world)[0].grid.positions(native.cells), require_goals=native.solved)
    assert report.valid and report.reached == native.solved, str(report)


@pytest.mark.parametrize("name", ["2d-8-20%-12", "2d-16-30%-60-long", "2d-8-20%-36-budget", "3d-5-20%-50"])
def test_monte_carlo_configuration_generation_agrees_between_native_and_python(name):
    (dim, side, density, agents, seed), nodes, _, _ = WORLDS[name]
    world = random_world(np.random.default_rng(seed), dim, side, density, agents)
    python, native, python_state, native_state = both(world, SearchBudget(nodes), samples=3)
    assert (native.solved, native.nodes) == (python.solved, python.nodes)
    np.testing.assert_array_equal(native.cells, python.cells)
    assert native_state == python_state  # three rankings' draws per successor, on both sides
    one = both(world, SearchBudget(nodes))[1]
    assert not np.array_equal(native.cells, one.cells) or native.nodes != one.nodes  # the extra runs do choose
    report = validate_paths(world, started(world)[0].grid.positions(native.cells), require_goals=native.solved)
    assert report.valid and report.reached == native.solved, str(report)


def test_more_pibt_runs_never_make_the_first_step_dearer():
    # the first run of a successor is the one-run search's, so the kept one costs at most as much
    for seed in range(4):
        world = random_world(np.random.default_rng([5, seed]), 2, 16, 0.2, 60)
        costs = []
        for samples in (1, 4):
            env, ranker, shield = started(world)
            search = lacam_module.LacamSearch(env, ranker, shield, 256, samples=samples)
            root = search.node(env.occ.cells.copy(), None)
            cells = search.successor(root)
            costs.append(search.successor_cost(root.cells, cells))
        assert costs[1] <= costs[0]


def test_a_budget_of_nodes_a_step_limit_and_another_seed_agree():
    world = room_and_a_swap()
    python, native, python_state, native_state = both(world, SearchBudget(300))
    assert not native.solved and native.nodes == python.nodes == 261  # 3,000 search steps come first
    np.testing.assert_array_equal(native.cells, python.cells)
    assert native_state == python_state
    world = random_world(np.random.default_rng([2, 16, 4]), 2, 16, 0.3, 60)
    for depth, seed in ((12, 0), (256, 3)):
        python, native, python_state, native_state = both(world, SearchBudget(800), max_depth=depth, seed=seed)
        assert (native.solved, native.nodes) == (python.solved, python.nodes)
        assert len(native.cells) - 1 <= depth
        np.testing.assert_array_equal(native.cells, python.cells)
        assert native_state == python_state


def test_the_clock_ends_an_endless_native_search():
    env, ranker, shield = started(room_and_a_swap())
    t0 = time.perf_counter()
    found = lacam_module.native_lacam(env, ranker, shield, SearchBudget(nodes=None, seconds=0.05), 256)
    seconds = time.perf_counter() - t0
    assert not found.solved and found.nodes > 1
    assert seconds >= 0.05  # the clock, not the stack running dry, ended it
    assert seconds < 30.0  # very loose (the machine is shared): the point is that it ends at all


class Reranked(DistanceRanker):
    """A subclass may rank otherwise: the native loop does not stand in for it."""


def test_lacam_takes_the_native_loop_only_for_shortest_path_preferences_without_a_progress_rule(monkeypatch):
    world = random_world(np.random.default_rng([2, 0]), 2, 8, 0.2, 12)
    assert native_ranked(DistanceRanker()) and not native_ranked(Reranked())
    calls = []
    native = lacam_module.native_lacam
    monkeypatch.setattr(lacam_module, "native_lacam", lambda *a: calls.append(1) or native(*a))
    cases = ((DistanceRanker, False, 1), (DistanceRanker, True, 0), (Reranked, False, 0))
    for ranker_type, deadlock, expected in cases:
        calls.clear()
        env, _, shield = started(world)
        ranker = ranker_type()
        ranker.reset(env)
        rules = [progress_rule("deadlock")] if deadlock else ()
        assert lacam(env, ranker, shield, 3000, 256, rules=rules).solved
        assert len(calls) == expected, (ranker_type.__name__, deadlock)


def test_the_native_loop_refuses_a_shield_not_reset():
    env, ranker, _ = started(random_world(np.random.default_rng([2, 0]), 2, 8, 0.2, 12))
    with pytest.raises(RuntimeError, match=r"call shield.reset\(env\) before a search"):
        lacam(env, ranker, PibtShield(0), 100, 256)


def test_a_search_that_runs_dry_proves_that_no_plan_exists():
    """Two agents that must swap in a walled-off strip, beside two more in a small room: the search generates every
    reachable configuration and none is a solution, so both loops report ``exhausted``. A search whose stack runs dry
    only because the step limit cut it off (a goal four steps away, a limit of two) proves nothing."""
    obstacles = np.ones((4, 3), bool)
    obstacles[:2] = False
    obstacles[3, :2] = False
    world = World(obstacles, np.array([[0, 0], [1, 2], [3, 0], [3, 1]]), np.array([[1, 2], [0, 0], [3, 1], [3, 0]]))
    python, native, _, _ = both(world, SearchBudget(10_000))
    assert not python.solved and python.exhausted and python.nodes < 10_000
    assert (native.solved, native.exhausted, native.nodes) == (False, True, python.nodes)
    far = World(np.zeros((1, 5), bool), np.array([[0, 0]]), np.array([[0, 4]]))
    python, native, _, _ = both(far, SearchBudget(10_000), max_depth=2)
    assert not python.solved and not python.exhausted and not native.exhausted
    python, native, _, _ = both(far, SearchBudget(10_000), max_depth=4)
    assert python.solved and native.solved and not native.exhausted
    budget, _, _, _ = both(room_and_a_swap(), SearchBudget(50))  # the budget ended it: no proof either
    assert not budget.solved and not budget.exhausted


@pytest.mark.parametrize("name", ["2d-8-20%-12", "2d-16-30%-60-long", "2d-32-20%-64", "3d-5-20%-50"])
@pytest.mark.parametrize("samples", [1, 3])
def test_guided_searches_agree_between_native_and_python(name, samples):
    (dim, side, density, agents, seed), nodes, _, _ = WORLDS[name]
    world = random_world(np.random.default_rng(seed), dim, side, density, agents)
    python, native, python_state, native_state = both(world, SearchBudget(nodes), samples=samples, guide_margin=4)
    assert (native.solved, native.nodes) == (python.solved, python.nodes)
    np.testing.assert_array_equal(native.cells, python.cells)
    assert native_state == python_state
    unguided = both(world, SearchBudget(nodes), samples=samples)[1]
    assert not np.array_equal(native.cells, unguided.cells)  # the guide paths do steer the search
    report = validate_paths(world, started(world)[0].grid.positions(native.cells), require_goals=native.solved)
    assert report.valid and report.reached == native.solved, str(report)
