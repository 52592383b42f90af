"""Thread scaling of the native expert: the same worlds solved with 1 and with 2 worker threads.

    python benchmarks/expert_threads.py [--count 40] [--size 40] [--density 0.2] [--agents 48] [--workers 1,2]

``primalctl.expert.solve`` releases the GIL during the search, so a ``ThreadPoolExecutor`` runs solves in
parallel. Worlds come from ``random_world`` with a seeded generator (goals in the start's region). Prints one
JSON object: per worker count the wall time and process CPU time of the whole batch, the solved count and
the speed-up over the first worker count. On a shared machine, other load lowers the speed-up; check ``os.cpu_count()``.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from primalctl.core.generators import random_world
from primalctl.expert.planner import solve


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--count", type=int, default=40)
    ap.add_argument("--size", type=int, default=40)
    ap.add_argument("--density", type=float, default=0.2)
    ap.add_argument("--agents", type=int, default=48)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--inflation", type=float, default=2.0)
    ap.add_argument("--time-limit", type=float, default=10.0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    worlds = [random_world(rng, 2, args.size, args.density, args.agents) for _ in range(args.count)]

    def one(w):
        return solve(w.obstacles, w.starts, w.goals, inflation=args.inflation, time_limit=args.time_limit)

    rows = []
    for n in [int(x) for x in args.workers.split(",")]:
        t0, c0 = time.perf_counter(), time.process_time()
        with ThreadPoolExecutor(max_workers=n) as pool:
            sols = list(pool.map(one, worlds))
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        rows.append({
            "workers": n,
            "wall_s": round(wall, 3),
            "solved": sum(s.status == "solved" for s in sols),
            "sum_solve_time_s": round(sum(s.wall_time for s in sols), 3),
            "process_cpu_s": round(cpu, 3),  # above wall_s only when threads really run at once
        })
    for r in rows:
        r["speedup"] = round(rows[0]["wall_s"] / r["wall_s"], 2)
    print(json.dumps({"benchmark": "expert_threads", "cpu_count": os.cpu_count(), "worlds": args.count,
                      "size": args.size, "density": args.density, "agents": args.agents, "runs": rows}, indent=1))


if __name__ == "__main__":
    main()
