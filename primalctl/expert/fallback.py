"""Demonstrations where ODrM* runs out of time: LaCAM with PIBT's shortest-path preferences, refined by LNS.

Crowded worlds (large teams, dense obstacles) are exactly where a learned policy has the most to learn and where
ODrM*'s joint search times out. There a complete, suboptimal search still finds plans: LaCAM over PIBT's
configurations (``planning.lacam``), its sum of costs then lowered by large neighbourhood search
(``planning.lacam.refine``).
MAPF-GPT (Andreychuk et al., 2024) trains its policy on LaCAM's solutions in the same way. Every plan is valid
under the project's collision model by construction (the shield generates every step; the refinement replans
under the same model); the dataset records which planner made each one (docs/dataset.md).
"""

from __future__ import annotations

import time

from primalctl.core.env import MAPFEnv
from primalctl.core.paths import costs
from primalctl.core.world import World
from primalctl.expert.solution import Solution
from primalctl.planning.lacam import SearchBudget
from primalctl.planning.shield import DistanceRanker
from primalctl.planning.shielded import Searched

FALLBACKS = ("none", "lacam")
LACAM_PLANNER = "lacam+lns (PIBT preferences)"


def lacam_solution(world: World, *, max_nodes: int, rounds: int, max_steps: int, seed: int = 0) -> Solution:
    """LaCAM's plan for ``world`` (at most ``max_nodes`` configurations, ``max_steps`` steps), refined by
    ``rounds`` rounds of LNS: eval's search stage (``planning.shielded.Searched``) with PIBT's own preferences;
    status 'solved' with its paths, or 'timeout' when the search found none."""
    t0 = time.perf_counter()
    env = MAPFEnv(world=world, max_steps=max_steps, copy_obs=False)
    env.reset(options={"world": world})
    stage = Searched(DistanceRanker(seed), SearchBudget(max_nodes), rounds, seed, restart_nodes=None)
    stage.reset(env)
    found = stage.plan_for(env)
    if not found.solved:
        return Solution("timeout", None, -1, -1, found.nodes, time.perf_counter() - t0, float("nan"), LACAM_PLANNER)
    paths = env.grid.positions(found.cells)
    soc, makespan = costs(paths, world.goals)
    return Solution("solved", paths[:makespan + 1], soc, makespan, found.nodes, time.perf_counter() - t0,
                    float("nan"), LACAM_PLANNER)
