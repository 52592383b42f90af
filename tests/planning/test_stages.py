"""The planning stages that other packages build from: a rollout's PIBT move is eval's PIBT stage, and the expert's
LaCAM fallback is eval's search stage with PIBT's preferences."""

import numpy as np

from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.core.paths import validate_paths
from primalctl.expert.fallback import lacam_solution
from primalctl.planning.lacam import SearchBudget
from primalctl.planning.shield import DistanceRanker, PibtShield
from primalctl.planning.shielded import DistanceGuided, Searched, Shielded, guided_move


class Reversed(DistanceRanker):
    """Shortest-path preferences read backwards: a ranking that the distance-first stage must re-order."""

    def preferences(self, env, obs, info):
        return super().preferences(env, obs, info)[:, ::-1].copy()


def test_guided_move_is_evals_pibt_stage_on_given_preferences():
    world = random_world(np.random.default_rng(3), 2, 12, 0.2, 24)
    stage_env, move_env = (MAPFEnv(world=world, max_steps=64, copy_obs=False) for _ in range(2))
    stage_env.reset(options={"world": world})
    move_env.reset(options={"world": world})
    stage, shield, ranker = Shielded(DistanceGuided(Reversed(1)), seed=7), PibtShield(7), Reversed(1)
    stage.reset(stage_env)
    shield.reset(move_env)
    ranker.reset(move_env)
    moved = 0
    for _ in range(20):
        expected = stage.act(stage_env, None, None)
        got = guided_move(shield, move_env, ranker.preferences(move_env, None, None))
        np.testing.assert_array_equal(got, expected)
        moved += int((expected != 0).sum())
        stage_env.step(expected)
        move_env.step(got)
    assert moved > 0


def test_the_fallback_plans_as_the_search_stage_does():
    world = random_world(np.random.default_rng(5), 2, 10, 0.2, 12)
    solution = lacam_solution(world, max_nodes=2000, rounds=20, max_steps=128, seed=4)
    env = MAPFEnv(world=world, max_steps=128, copy_obs=False)
    env.reset(options={"world": world})
    stage = Searched(DistanceRanker(4), SearchBudget(2000), refine=20, seed=4, restart_nodes=None)  # one search
    stage.reset(env)
    found = stage.plan_for(env)
    assert solution.status == "solved" and found.solved
    paths = env.grid.positions(found.cells)
    np.testing.assert_array_equal(solution.paths, paths[:len(solution.paths)])
    assert validate_paths(world, solution.paths).valid
    assert found.refined is not None and found.refined[1] <= found.refined[0]
