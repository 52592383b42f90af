"""Who should yield? The greedy 2D PRIMAL model's same-cell conflicts, and what the expert says about them.

Runs a model greedily (as `primalctl eval` does) on the learning check's 100 worlds (10x10, 10%, 4 agents,
seed 12345). For every pair of agents that choose the same cell at a step (a conflict), it asks ODrM*
(inflation 1: optimal sum of costs) for the team's best next move from there, and, when the expert lets
exactly one of the two take the cell, it prices the other choice: that one waits and the other takes the
cell, the rest as planned (sum of costs of the whole plan from this state, searched again from the state
that move leads to). It prints, split by whether the expert gives the cell to the agent first in
row-major order, how often its choice is strictly cheaper and how often it is a tie, and the conflicts
per episode outcome.
Usage: python benchmarks/learning/conflicts.py [CHECKPOINT]  (default: the shipped model)
"""

import sys
from collections import Counter
from pathlib import Path

import numpy as np

from primalctl.core.collision import Occupancy
from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.core.grid import action_deltas
from primalctl.core.paths import costs
from primalctl.models.policy import load_policy
from primalctl.models.rollout import sorted_plan


def plan(world, pos):
    return sorted_plan(world, pos, inflation=1.0, time_limit=1.0)  # as the DAgger labeller asks the expert


def legal(env, pos, nxt):
    occ = Occupancy(env.grid, env.grid.cells(pos))
    return not occ.apply_targets(env.grid.cells(nxt)).collided.any()


def price(env, world, pos, best, i, j, cell):
    """Swapping who takes ``cell``: 'costs the same', 'costs more' (the expert's choice is cheaper), 'is illegal'."""
    alt = best[1].copy()
    taker, waiter = (j, i) if (best[1][j] == cell).all() else (i, j)
    alt[waiter], alt[taker] = cell, pos[taker]
    if not legal(env, pos, alt):
        return "is illegal"
    rest = plan(world, alt)
    if rest is None:
        return "is unsolved"
    mine, other = costs(best, world.goals)[0], costs(np.concatenate([pos[None], rest]), world.goals)[0]
    return "costs the same" if other <= mine else "costs more"


def main() -> None:
    ckpt = Path(sys.argv[1]) if len(sys.argv) > 1 else None
    policy = load_policy(ckpt, dim=2, pred_step=0, device="cpu")
    deltas = action_deltas(2)
    verdicts, per_outcome, episodes = Counter(), Counter(), Counter()
    for k in range(100):
        world = random_world(np.random.default_rng([12345, k]), 2, 10, 0.1, 4)
        env = MAPFEnv(world=world, max_steps=256, pred_steps=0, view_size=11, copy_obs=False)
        obs, info = env.reset(options={"world": world})
        policy.reset(env)
        done, conflicts, success = False, 0, False
        while not done:
            valid = info["valid_actions"]
            a = policy.act(env, obs, info)
            a = np.where(valid[np.arange(len(a)), a], a, 0)
            pos = env.positions.copy()
            target = pos + deltas[a]
            movers = np.nonzero(a)[0]
            for x, i in enumerate(movers):
                for j in movers[x + 1:]:
                    if not (target[i] == target[j]).all():
                        continue
                    conflicts += 1
                    best = plan(world, pos)
                    if best is None:
                        verdicts["expert unsolved"] += 1
                        continue
                    takes = [(best[1][m] == target[i]).all() for m in (i, j)]
                    if sum(takes) != 1:
                        verdicts["the expert lets neither take it"] += 1
                        continue
                    taker = i if takes[0] else j
                    first = min((i, j), key=lambda m: tuple(pos[m]))  # row-major order
                    who = "the first in row-major order" if taker == first else "the second in row-major order"
                    verdicts[f"expert gives it to {who}; the other way round "
                             f"{price(env, world, pos, best, i, j, target[i])}"] += 1
            obs, _, success, truncated, info = env.step(a)
            done = success or truncated
        outcome = "success" if success else "failure"
        episodes[outcome] += 1
        per_outcome[outcome] += conflicts
    print(f"episodes: {dict(episodes)}; same-cell conflicts (agent pairs x steps): {dict(per_outcome)}")
    for verdict, n in verdicts.most_common():
        print(f"  {verdict}: {n}")


if __name__ == "__main__":
    main()
