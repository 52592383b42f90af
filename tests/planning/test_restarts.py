"""The search's restarts (``Searched.search``): a try that spends its configurations without a plan gives way to a
fresh one with other PIBT priorities and twice the configurations, within the whole budget."""

import time
from pathlib import Path

import numpy as np
import pytest

import primalctl
from primalctl.core.env import MAPFEnv
from primalctl.core.paths import validate_paths
from primalctl.evaluation.errors import EvaluationError
from primalctl.evaluation.inference import Inference
from primalctl.evaluation.sources import WorldRequest, build_cells
from primalctl.planning.lacam import LACAM_NODES, SearchBudget
from primalctl.planning.shield import DistanceRanker, PibtShield
from primalctl.planning.shielded import Searched

MAZE = Path(primalctl.__file__).parent / "maps" / "maze-33x33.map"


def maze_env(agents: int, episode: int, seed: int, max_steps: int) -> MAPFEnv:
    world = build_cells(WorldRequest(map=MAZE, agents=agents, episodes=episode + 1, seed=seed))[0][0].worlds[episode]
    env = MAPFEnv(world=world, max_steps=max_steps, copy_obs=False)
    env.reset(options={"world": world})
    return env


def search(env: MAPFEnv, budget: SearchBudget, restart_nodes: int | None):
    stage = Searched(DistanceRanker(), budget, restart_nodes=restart_nodes)
    stage.reset(env)
    return stage.search(env)


def test_restarts_solve_a_maze_one_search_of_the_same_budget_does_not():
    # 20 agents in the shipped maze (a tree of corridors): one depth-first search spends all 3000 configurations in
    # one part of the space; tries of 600 (the step limit), 1200 ... with other priorities find a plan within it
    env = maze_env(20, 1, 1, 600)
    once = search(env, SearchBudget(3000), None)
    assert not once.solved and once.nodes == 3000
    again = search(env, SearchBudget(3000), 300)
    assert again.solved and 600 < again.nodes <= 3000
    assert validate_paths(env.world, env.grid.positions(again.cells)).valid


def test_restarts_stay_within_the_budget_and_keep_the_best_partial_plan():
    env = maze_env(30, 9, 4242, 300)  # too few steps for this crowd
    found = search(env, SearchBudget(2500), 200)  # tries of 300 (the step limit), 600, 1200, then the 400 left
    assert not found.solved and found.nodes == 2500
    home = int((found.cells[-1] == env.goal_cells).sum())
    single = search(env, SearchBudget(200), None)  # the first try alone
    assert home >= int((single.cells[-1] == env.goal_cells).sum())


def test_a_search_that_solves_in_its_first_try_is_the_search_without_restarts():
    env = maze_env(10, 0, 1, 600)
    with_restarts, without = search(env, SearchBudget(2000), 1000), search(env, SearchBudget(2000), None)
    assert with_restarts.solved and with_restarts.nodes < 1000
    np.testing.assert_array_equal(with_restarts.cells, without.cells)


def test_the_first_priorities_put_the_farther_agents_first_and_a_restart_draws_an_order_at_random():
    env = maze_env(30, 0, 1, 600)
    shield = PibtShield(3)
    shield.reset(env)
    first = shield.base.copy()
    far = env.goal_distances()[np.arange(30), env.occ.cells]
    assert (np.diff(far[np.argsort(first)]) >= 0).all()  # by priority, the distances never fall
    assert len(set(first)) == 30 and first.min() >= 0 and first.max() < 1  # distinct, in [0, 1)
    shield.reset(env, 0)
    np.testing.assert_array_equal(shield.base, first)
    shield.reset(env, 1)
    np.testing.assert_array_equal(np.sort(shield.base), np.arange(30) / 30)  # an order drawn at random
    assert not np.array_equal(np.argsort(shield.base), np.argsort(first))


def test_the_default_budget_grows_with_the_step_limit_and_a_given_one_does_not():
    default = Inference(policy="pibt").resolved().budget
    assert default.nodes_for(256) == LACAM_NODES and default.nodes_for(100) == LACAM_NODES
    assert default.nodes_for(1192) == LACAM_NODES * 1192 // 256
    assert Inference(policy="pibt", lacam_nodes=2000).resolved().budget.nodes_for(1192) == 2000


def test_restart_options_are_checked():
    assert Inference(policy="pibt").resolved().lacam_restart == 1000
    assert Inference(policy="pibt", lacam_restart=0).resolved().lacam_restart == 0
    with pytest.raises(EvaluationError, match="--lacam-restart -1 must be 0"):
        Inference(policy="pibt", lacam_restart=-1).resolved()
    with pytest.raises(EvaluationError, match="--lacam-restart restarts the search of --shield lacam"):
        Inference(policy="pibt", shield="pibt", lacam_restart=100).resolved()


def test_with_a_clock_alone_the_tries_go_on_until_it_runs_out():
    env = maze_env(30, 9, 4242, 300)  # too few steps for this crowd: no try finds a plan
    t0 = time.perf_counter()
    found = search(env, SearchBudget(None, 0.3), 200)
    seconds = time.perf_counter() - t0
    assert not found.solved and not found.exhausted
    assert found.nodes > 300 + 600  # more than the first two tries (300: the step limit, then 600)
    assert seconds >= 0.3  # the clock, not a node budget, ended it
    assert seconds < 30.0  # very loose (the machine is shared): the point is that it ends at all
