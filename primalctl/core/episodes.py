"""Running whole episodes of a policy in the environment and summarising them."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from primalctl.core.env import MAPFEnv
from primalctl.core.paths import costs
from primalctl.core.world import World

Policy = Callable[[np.ndarray, np.ndarray], np.ndarray]  # (positions, valid mask) -> actions


@dataclass(frozen=True)
class EpisodeResult:
    success: bool  # all agents on their goals at the same time
    steps: int
    on_goal_fraction: float
    collisions: int
    sum_of_costs: int
    makespan: int
    paths: np.ndarray  # (T+1, N, D)


def run_episode(world: World, policy: Policy, max_steps: int = 256, view_size: int = 11) -> EpisodeResult:
    """Roll ``policy`` on ``world`` until every agent is on its goal or ``max_steps`` pass."""
    env = MAPFEnv(world=world, max_steps=max_steps, view_size=view_size, copy_obs=False)
    _, info = env.reset(options={"world": world})
    paths, collisions = [env.positions], 0
    terminated = truncated = False
    while not (terminated or truncated):
        actions = policy(paths[-1], info["valid_actions"])
        _, _, terminated, truncated, info = env.step(actions)
        collisions += int(info["collisions"].sum())
        paths.append(env.positions)
    traj = np.stack(paths)
    soc, makespan = costs(traj, world.goals)
    return EpisodeResult(bool(terminated), env.steps, float(info["on_goal"].mean()), collisions, soc, makespan, traj)
