"""How sure is the greedy 2D PRIMAL model where it disagrees with the expert?

Runs a model greedily (as `primalctl eval` does) on the learning check's 100 worlds (10x10, 10%, 4 agents,
seed 12345) and labels every agent-step with the expert's next move, as DAgger does (ODrM*, inflation 1,
agents sorted by position; benchmarks/learning/conflicts.py prices the conflicts themselves). For the
successful and the failed episodes apart, it prints how often the greedy action differs from the label, and
where it does, the network's probability of the label and of its own choice. A confidently wrong network
(label near 0) lacks information or capacity; a torn one (label and choice both well above 0) has seen
such states labelled both ways.
Usage: python benchmarks/learning/label_fit.py [CHECKPOINT]  (default: the shipped model)
"""

import sys
from pathlib import Path

import numpy as np
import torch

from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.models.policy import load_policy
from primalctl.models.rollout import ExpertLabeller


def episode(policy, k: int) -> tuple[bool, list[tuple[bool, float, float, bool]]]:
    """(success, per labelled agent-step: greedy == label, p(label), p(greedy), label is stay)."""
    world = random_world(np.random.default_rng([12345, k]), 2, 10, 0.1, 4)
    env = MAPFEnv(world=world, max_steps=256, pred_steps=0, view_size=11, copy_obs=False)
    _, info = env.reset(options={"world": world})
    policy.reset(env)
    labeller = ExpertLabeller(inflation=1.0, time_limit=1.0)
    rows, done, success = [], False, False
    while not done:
        valid = info["valid_actions"]
        with torch.inference_mode():
            step = policy.actor.step([env], policy.state, sample=False, valid_only=False)
        policy.state = step.out.state
        probs = torch.softmax(step.out.logits.float(), 1).numpy()
        a, label = step.actions, labeller.label(env, valid)
        if label is not None:
            rows += [(a[i] == label[i], probs[i, label[i]], probs[i, a[i]], label[i] == 0) for i in range(len(a))]
        _, _, success, truncated, info = env.step(np.where(valid[np.arange(len(a)), a], a, 0))
        done = success or truncated
    return success, rows


def main() -> None:
    ckpt = Path(sys.argv[1]) if len(sys.argv) > 1 else None
    policy = load_policy(ckpt, dim=2, pred_step=0, device="cpu")
    by_outcome: dict[str, list] = {"successful": [], "failed": []}
    count = {"successful": 0, "failed": 0}
    for k in range(100):
        success, rows = episode(policy, k)
        outcome = "successful" if success else "failed"
        count[outcome] += 1
        by_outcome[outcome] += rows
    for outcome, rows in by_outcome.items():
        wrong = [r for r in rows if not r[0]]
        print(f"{count[outcome]} {outcome} episodes: {len(rows)} labelled agent-steps, greedy action != label in "
              f"{len(wrong)} ({len(wrong) / max(1, len(rows)):.1%})")
        if wrong:
            p_label, p_own = np.array([r[1] for r in wrong]), np.array([r[2] for r in wrong])
            q = np.percentile(p_label, [10, 25, 50, 75, 90]).round(2).tolist()
            print(f"  where they differ: p(label) percentiles 10/25/50/75/90 {q}; median p(own choice) "
                  f"{np.median(p_own):.2f}; the label is to stand still in {np.mean([r[3] for r in wrong]):.0%}")


if __name__ == "__main__":
    main()
