"""Environment benchmark, issue figures: 2D 1000 agents on 256x256 at 20% and 3D 1000 agents on 64^3 at 10%.

Usage: python benchmarks/env_bench.py [--pogema-python .venv-peers/bin/python]
Prints one JSON object per configuration (medians over repeats, POGEMA side by side in 2D).
"""

from __future__ import annotations

import argparse
import json

from primalctl.bench.env_bench import BenchWorld, run_env_bench

CONFIGS = [BenchWorld(2, 1000, 256, 0.2), BenchWorld(3, 1000, 64, 0.1), BenchWorld(2, 64, 64, 0.2)]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--pogema-python", default=None)
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--steps", type=int, default=100)
    a = p.parse_args()
    for cfg in CONFIGS:
        print(json.dumps(run_env_bench(cfg, steps=a.steps, repeats=a.repeats, pogema_python=a.pogema_python)))


if __name__ == "__main__":
    main()
