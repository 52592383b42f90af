"""The expert as a scripted policy: success 1.0 and exactly the expert's cost (eval + env + expert agree)."""

import numpy as np
import pytest

from primalctl.core.generators import random_world
from primalctl.evaluation.cells import Cell, CellWorlds
from primalctl.evaluation.errors import EvaluationError
from primalctl.evaluation.pipeline import EvalSpec, evaluate
from primalctl.evaluation.policy import ExpertReplay, PolicyFactory, expert_replay_policy, world_key
from primalctl.evaluation.runner import run_episode
from primalctl.expert import solve


def solved_worlds(dim, size, density, agents, count, seed=11):
    worlds, sols = [], []
    for k in range(count):
        w = random_world(np.random.default_rng([seed, k]), dim, size, density, agents)
        sol = solve(w.obstacles, w.starts, w.goals, inflation=2.0, time_limit=5.0)
        assert sol.solved
        worlds.append(w)
        sols.append(sol)
    return worlds, sols


@pytest.mark.parametrize("dim, size, agents", [(2, 12, 10), (3, 6, 8)])
def test_replaying_the_expert_succeeds_at_the_experts_cost(dim, size, agents):
    worlds, sols = solved_worlds(dim, size, 0.2, agents, 4)
    replay = ExpertReplay({world_key(w): s.paths for w, s in zip(worlds, sols, strict=True)})
    for w, sol in zip(worlds, sols, strict=True):
        rec = run_episode(replay, w, 256, keep_paths=True)
        assert rec.success
        assert rec.sum_of_costs == sol.sum_of_costs and rec.makespan == sol.makespan
        assert rec.collisions == 0
        np.testing.assert_array_equal(rec.paths, sol.paths)


def test_pipeline_reports_success_one_and_the_experts_mean_cost():
    worlds, sols = solved_worlds(2, 10, 0.2, 6, 5, seed=3)
    paths = {world_key(w): s.paths for w, s in zip(worlds, sols, strict=True)}
    factory = PolicyFactory(expert_replay_policy, {"paths": paths})
    cell = Cell(2, (10, 10), 0.2, 6, 256)
    result = evaluate(EvalSpec(factory, "expert-replay", [CellWorlds(cell, worlds)]))
    summary = result.cells[0].summary
    assert summary["success_rate"] == 1.0
    assert summary["mean_sum_of_costs"] == pytest.approx(np.mean([s.sum_of_costs for s in sols]))
    assert summary["mean_episode_length"] == pytest.approx(np.mean([s.makespan for s in sols]))


def test_replay_without_paths_for_the_world_is_an_error():
    w = random_world(np.random.default_rng(0), 2, 8, 0.1, 3)
    with pytest.raises(EvaluationError, match="no expert paths"):
        run_episode(ExpertReplay({}), w, 10)
