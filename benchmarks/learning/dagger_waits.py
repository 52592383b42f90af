"""Does a model wait more than the expert it imitates? Greedy DAgger rollouts of a training recipe, counted.

Runs a model as a recipe's greedy DAgger episodes act (argmax over every action, a refused move standing still,
under the recipe's collision system) on worlds drawn from the recipe's world distribution, labels every agent-step
with the recipe's expert (``rollout.ExpertLabeller.of``: ODrM* at its inflation and time limit, LaCAM where it finds
no plan), and prints how often the label and the model's own choice are "stay", and where they differ, which way:
the label stays and the model moves, the label moves and the model stays, or both move elsewhere. A model that
stays more often than its labels do, greedily, is what imitation of a crowd's ambiguous "who yields" labels makes
of a decentralised policy: it learns how often the expert yields and its argmax turns that into always.
Usage: python benchmarks/learning/dagger_waits.py RECIPE.yaml CHECKPOINT [EPISODES] [STEPS]
(EPISODES worlds, default 8, each rolled out for at most STEPS steps, default 64; seed 2024).
"""

import sys

import numpy as np
import torch

from primalctl.config import load_yaml
from primalctl.core.env import MAPFEnv
from primalctl.models.config import TrainConfig
from primalctl.models.policy import load_policy
from primalctl.models.rollout import ExpertLabeller
from primalctl.models.worlds import WorldSource


def main(recipe: str, checkpoint: str, episodes: int, steps: int) -> None:
    torch.set_num_threads(1)
    cfg = load_yaml(TrainConfig, recipe)
    policy = load_policy(checkpoint, dim=cfg.dim, pred_step=cfg.pred_step, device="cpu")
    source, rng = WorldSource(cfg), np.random.default_rng(2024)
    counts = dict.fromkeys(("steps", "label_stay", "model_stay", "agree", "label_stays_model_moves",
                            "label_moves_model_stays", "both_move_elsewhere"), 0)
    solved = 0
    for _ in range(episodes):
        world = source.world(rng)
        env = MAPFEnv(world=world, max_steps=cfg.world.max_steps, collision_system=cfg.world.collision_system,
                      blocking=True, copy_obs=False, **policy.observation.env_kwargs())
        _, info = env.reset(options={"world": world})
        policy.reset(env)
        labeller = ExpertLabeller.of(cfg)
        for _ in range(steps):
            valid = env.observer.valid.astype(bool)
            label = labeller.label(env, valid)
            if label is None:
                break
            action = policy.act(env)  # greedy over every action (PRIMAL's protocol; the environment refuses)
            counts["steps"] += len(label)
            counts["label_stay"] += int((label == 0).sum())
            counts["model_stay"] += int((action == 0).sum())
            differ = label != action
            counts["agree"] += int((~differ).sum())
            counts["label_stays_model_moves"] += int((differ & (label == 0)).sum())
            counts["label_moves_model_stays"] += int((differ & (action == 0)).sum())
            counts["both_move_elsewhere"] += int((differ & (label != 0) & (action != 0)).sum())
            _, _, term, trunc, info = env.step(action)
            if term or trunc:
                solved += bool(term)
                break
    n = max(1, counts["steps"])
    print(f"{episodes} worlds of {recipe}, model {checkpoint}: {counts['steps']} agent-steps, {solved} episodes solved")
    print(f"  stay: labels {counts['label_stay'] / n:.1%}, model {counts['model_stay'] / n:.1%}; "
          f"agree {counts['agree'] / n:.1%}")
    print(f"  where they differ: label stays, model moves {counts['label_stays_model_moves'] / n:.1%}; label moves, "
          f"model stays {counts['label_moves_model_stays'] / n:.1%}; both move, elsewhere "
          f"{counts['both_move_elsewhere'] / n:.1%}")


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit("usage: python benchmarks/learning/dagger_waits.py RECIPE.yaml CHECKPOINT [EPISODES] [STEPS]")
    main(args[0], args[1], int(args[2]) if len(args) > 2 else 8, int(args[3]) if len(args) > 3 else 64)
