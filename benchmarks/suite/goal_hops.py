"""Why a crowd misses "all agents home at once": how often agents on their goals step off, and who was near.

Runs a model policy (the shipped one, or --checkpoint) on one cell of generated worlds, the same worlds as
`primalctl eval` with the same --size/--density/--agents/--seed, and counts, over the agent-steps spent on
the agent's own goal: how many chose to step off (after invalid actions are replaced by stay), how many of
those had the blocking label (another agent's shortest path cut or more than 10 steps longer with it there),
and how many had an agent still travelling within 1, 2 and 3 cells. With --hold-goal R the rule of
`primalctl eval --hold-goal` applies first, so the counts show what it leaves.

    python benchmarks/suite/goal_hops.py --size 20 --density 0.2 --agents 64 --episodes 3 --seed 777 \
        --heuristic --pred-step 2 --temperature 0.5
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch

from primalctl.core.env import MAPFEnv
from primalctl.core.grid import near_any
from primalctl.evaluation.cells import generated_cell
from primalctl.evaluation.runner import replace_invalid
from primalctl.models.policy import load_policy

RADII = (1, 2, 3)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=20)
    ap.add_argument("--density", type=float, default=0.2)
    ap.add_argument("--agents", type=int, default=64)
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--seed", type=int, default=777)
    ap.add_argument("--checkpoint", type=Path, default=None)
    ap.add_argument("--heuristic", action="store_true")
    ap.add_argument("--pred-step", type=int, default=0)
    ap.add_argument("--temperature", type=float, default=None, help="sample at this temperature (default: greedy)")
    ap.add_argument("--hold-goal", type=int, default=0)
    args = ap.parse_args()

    torch.set_num_threads(1)
    sample = args.temperature is not None
    policy = load_policy(args.checkpoint, dim=2, pred_step=args.pred_step, device="cpu", sample=sample,
                         heuristic=args.heuristic, temperature=args.temperature or 1.0, hold_goal=args.hold_goal)
    cw = generated_cell(2, args.size, args.density, args.agents, args.episodes, args.seed)
    counts = {"episodes": 0, "successes": 0, "on_goal_agent_steps": 0, "stepped_off": 0, "stepped_off_blocking": 0,
              **{f"stepped_off_traveller_within_{r}": 0 for r in RADII}}
    for world in cw.worlds:
        env = MAPFEnv(world=world, max_steps=cw.cell.max_steps, copy_obs=False, **policy.env_kwargs())
        obs, info = env.reset(options={"world": world})
        policy.reset(env)
        done = success = bool(info["on_goal"].all())
        while not done:
            on_goal = info["on_goal"].copy()
            actions, _ = replace_invalid(policy.act(env, obs, info), info["valid_actions"])
            off = on_goal & (actions != 0)
            counts["on_goal_agent_steps"] += int(on_goal.sum())
            counts["stepped_off"] += int(off.sum())
            counts["stepped_off_blocking"] += int((off & env.blocking_labels()).sum())
            for r in RADII:
                near = near_any(world.obstacles.shape, env.positions, ~on_goal, r)
                counts[f"stepped_off_traveller_within_{r}"] += int((off & near).sum())
            obs, _, success, truncated, info = env.step(actions)
            done = success or truncated
        counts["episodes"] += 1
        counts["successes"] += int(success)
    counts["policy"] = policy.name
    print(json.dumps(counts, indent=1))


if __name__ == "__main__":
    main()
