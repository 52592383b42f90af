"""Refinement on pinned worlds gives the plans recorded (re-recorded when the shield's starting priorities, and so the
plans refined, changed: the same rounds kept, the same sums of costs, the same cells, as a sha256 prefix of the int64
plan), and every refined plan is valid under the collision model."""

import hashlib

import numpy as np
import pytest

from primalctl import _native
from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.core.paths import validate_paths
from primalctl.planning.lacam import lacam
from primalctl.planning.shield import DistanceRanker, PibtShield

# (dim, size, density, agents, k): improved, failed, sum of costs before -> after, steps, plan sha256[:16];
# 300 rounds of 8 agents, seed 1234 + k, horizon 512
RECORDED = [
    ((2, 20, 0.2, 48, 0), 36, 264, 864, 709, 28, "47b26f54b710d669"),
    ((2, 32, 0.1, 120, 1), 92, 208, 3601, 2829, 53, "4c03b9e62f4eaced"),
    ((3, 8, 0.1, 40, 2), 11, 289, 351, 309, 13, "21be00d1f7643d7c"),
    ((2, 64, 0.2, 400, 3), 248, 52, 27287, 23051, 115, "5533b74fd4528159"),
]


# a horizon of 2^30 steps: one bit per (t, cell) would take too much memory, so the searches use the hashed
# tables alone; no bound reaches 512 on these worlds, so the plans are the same
@pytest.mark.parametrize("horizon", [512, 2**30])
@pytest.mark.parametrize("case, improved, failed, before, after, steps, sha", RECORDED)
def test_refined_plans_are_the_recorded_ones(case, improved, failed, before, after, steps, sha, horizon):
    dim, size, density, agents, k = case
    world = random_world(np.random.default_rng([11, dim, size, k]), dim, size, density, agents)
    env = MAPFEnv(world=world, view_size=3, copy_obs=False, max_steps=512)
    env.reset(options={"world": world})
    ranker, shield = DistanceRanker(), PibtShield(0)
    ranker.reset(env)
    shield.reset(env)
    found = lacam(env, ranker, shield, 3000, 512)
    assert found.solved
    plan, rounds, kept, gave_up, cost_before, cost_after = _native.refine_plan(
        env.grid.blocked, env.grid.pad, np.ascontiguousarray(found.cells, dtype=np.int64),
        np.ascontiguousarray(env.goal_cells, dtype=np.int64), env.goal_distances(), horizon, 300, 8, 1234 + k)
    plan = np.ascontiguousarray(plan, dtype=np.int64)
    assert (rounds, kept, gave_up, cost_before, cost_after) == (300, improved, failed, before, after)
    assert (plan.shape[0] - 1, hashlib.sha256(plan.tobytes()).hexdigest()[:16]) == (steps, sha)
    report = validate_paths(world, env.grid.positions(plan))
    assert report.valid and report.reached, str(report)
    assert report.sum_of_costs == after
