"""Print the expert benchmark as JSON: ``python benchmarks/expert_bench.py [--quick] [--sets 0,4,9]``."""

from __future__ import annotations

import argparse
import json

from primalctl.expert.bench import SETS, run_expert_bench


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a small subset of the sets")
    parser.add_argument("--sets", default="", help="comma-separated indices into the full list of sets")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--inflation", type=float, default=2.0)
    parser.add_argument("--time-limit", type=float, default=10.0)
    args = parser.parse_args()
    sets = tuple(SETS[int(i)] for i in args.sets.split(",")) if args.sets else None
    result = run_expert_bench(
        quick=args.quick, seed=args.seed, inflation=args.inflation, time_limit=args.time_limit, sets=sets
    )
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
