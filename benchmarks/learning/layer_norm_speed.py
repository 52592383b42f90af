"""Does the `small` preset's layer norm slow training? Two trainers differing only in `model.layer_norm`.

Builds both with the `bench train` setting for 2D `small` pred_step 0 (4 workers x 8 agents x 32-step RL
rollouts on 20x20 at 10%), warms each up with one update, then updates them in turn 4 times and prints the
median and the single agent-steps-per-second figures of each. docs/benchmarks.md quotes its numbers.
Usage: python benchmarks/learning/layer_norm_speed.py
"""

import statistics
import tempfile
from pathlib import Path

from primalctl.config import load_config
from primalctl.models.config import TrainConfig
from primalctl.models.trainer import Trainer


def main() -> None:
    trainers, rates = {}, {0: [], 1: []}
    for ln in rates:
        cfg = load_config(TrainConfig, {
            "dim": 2, "pred_step": 0, "model": {"preset": "small", "layer_norm": ln}, "workers": 4, "rollout": 32,
            "il_prob": 0.0, "world": {"distribution": "uniform", "size": 20, "density": 0.1, "agents": 8}})
        trainers[ln] = Trainer(cfg, Path(tempfile.mkdtemp()), device="cpu", logs=False)
        trainers[ln].update()  # warm-up
    for _ in range(4):
        for ln in rates:
            rates[ln].append(trainers[ln].update()["samples_per_s"])
    for ln, r in rates.items():
        print(f"layer_norm {ln}: median {statistics.median(r):,.0f} agent-steps/s, updates {[round(x) for x in r]}")


if __name__ == "__main__":
    main()
