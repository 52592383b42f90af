"""primalctl's ODrM* side by side with the reference od_mstar3 (C++, from the original PRIMAL repository).

    python benchmarks/expert_vs_reference.py --reference-path /tmp/od_mstar3 [--sets 0,1,4] [--seed 0]

Both planners get exactly the same instances: the sets of ``primalctl.expert.bench`` (2D ones only, the
reference is 2D), drawn with ``random_world`` from the same seeded ``numpy.random.Generator`` (goals in the
start's region), inflation 2.0 and a 10 s limit by default. Prints one JSON object: per set the solved counts,
total times (single process, one instance at a time) and the time ratio primalctl / reference.

The reference is not part of this repository and nothing here fetches or builds it. Point
``--reference-path`` (or the environment variable PRIMALCTL_OD_MSTAR3) at an ``od_mstar3`` directory in
which its Cython extension ``cpp_mstar`` has been built. It runs in a child process: its wrapper caps the
address space of the whole process at 8 GiB on every call, and it must not cap this one.

Conventions converted: the reference takes ``world`` as nested lists (1 = obstacle) and ``(row, col)``
tuples, i.e. array indices, and an integer time limit (the limit is rounded up). Its cost model differs
(free waiting on a goal even when the agent leaves again; rotation cycles legal), so costs are reported
with primalctl's sum of costs computed on each planner's own paths, for information only.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time

import numpy as np

ENV_VAR = "PRIMALCTL_OD_MSTAR3"
HOW_TO = (
    f"expert_vs_reference: no reference given. Pass --reference-path DIR (or set {ENV_VAR}) where DIR is the\n"
    "od_mstar3 directory of the original PRIMAL repository (https://github.com/gsartoretti/PRIMAL) with its\n"
    "Cython extension cpp_mstar built in place (its own setup.py: `python setup.py build_ext --inplace`,\n"
    "which needs Cython and the Boost headers). Keep that copy outside this repository; never commit it."
)


def _worker(reference_path: str) -> None:
    """Child process: solve JSON requests from stdin with the reference, one JSON answer per line."""
    parent = os.path.dirname(os.path.abspath(reference_path.rstrip("/")))
    sys.path.insert(0, parent)
    package = os.path.basename(os.path.abspath(reference_path.rstrip("/")))
    cpp_mstar = __import__(f"{package}.cpp_mstar", fromlist=["find_path"])
    for line in sys.stdin:
        req = json.loads(line)
        starts = [tuple(p) for p in req["starts"]]
        goals = [tuple(p) for p in req["goals"]]
        t0 = time.perf_counter()
        status, path = "solved", None
        try:
            path = cpp_mstar.find_path(req["world"], starts, goals, req["inflation"], req["time_limit"])
        except Exception as exc:  # the wrapper raises its own OutOfTimeError / NoSolutionError
            name = type(exc).__name__
            status = "timeout" if "Time" in name else "no_solution" if "Solution" in name else f"error: {exc!r}"
        wall = time.perf_counter() - t0
        out = {"status": status, "wall_time": wall}
        if path is not None:
            out["path"] = [[list(p) for p in step] for step in path]
        sys.stdout.write(json.dumps(out) + "\n")
        sys.stdout.flush()


class Reference:
    def __init__(self, reference_path: str):
        self.proc = subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), "--_worker", reference_path],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        )

    def solve(self, world, inflation: float, time_limit: float) -> dict:
        req = {
            "world": world.obstacles.astype(int).tolist(),
            "starts": world.starts.tolist(),
            "goals": world.goals.tolist(),
            "inflation": float(inflation),
            "time_limit": int(math.ceil(time_limit)),
        }
        self.proc.stdin.write(json.dumps(req) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError("the reference worker died (see its error output above)")
        return json.loads(line)

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait(timeout=30)


def run(reference_path: str, set_indices: list[int], seed: int, inflation: float, time_limit: float) -> dict:
    from primalctl.core.generators import random_world
    from primalctl.core.paths import costs
    from primalctl.expert import solve
    from primalctl.expert.bench import SETS
    from primalctl.expert.planner import PLANNER_VERSION

    ref = Reference(reference_path)
    rows = []
    try:
        for si in set_indices:
            spec = SETS[si]
            if spec.dim != 2:
                continue
            rng = np.random.default_rng([seed, spec.dim, spec.size, int(spec.density * 1000), spec.agents])
            ours_t, ref_t, ours_ok, ref_ok, soc_pairs = [], [], 0, 0, []
            for _ in range(spec.instances):
                world = random_world(rng, spec.dim, spec.size, spec.density, spec.agents)
                sol = solve(world.obstacles, world.starts, world.goals, inflation=inflation, time_limit=time_limit)
                r = ref.solve(world, inflation, time_limit)
                ours_t.append(sol.wall_time)
                ref_t.append(r["wall_time"])
                ours_ok += sol.status == "solved"
                ref_ok += r["status"] == "solved"
                if sol.status == "solved" and r["status"] == "solved":
                    ref_soc, _ = costs(np.asarray(r["path"], dtype=np.int64), world.goals)
                    soc_pairs.append((sol.sum_of_costs, int(ref_soc)))
            tot_o, tot_r = sum(ours_t), sum(ref_t)
            rows.append({
                "set": spec.name,
                "instances": spec.instances,
                "solved": {"primalctl": ours_ok, "reference": ref_ok},
                "total_time_s": {"primalctl": round(tot_o, 4), "reference": round(tot_r, 4)},
                "median_time_s": {"primalctl": round(statistics.median(ours_t), 5),
                                  "reference": round(statistics.median(ref_t), 5)},
                "time_ratio": round(tot_o / tot_r, 4) if tot_r > 0 else None,
                "mean_sum_of_costs_both_solved": {
                    "primalctl": round(statistics.mean(p[0] for p in soc_pairs), 1) if soc_pairs else None,
                    "reference": round(statistics.mean(p[1] for p in soc_pairs), 1) if soc_pairs else None,
                },
                "targets_met": ours_ok >= ref_ok and (tot_r == 0 or tot_o <= 0.5 * tot_r),
            })
    finally:
        ref.close()
    return {
        "benchmark": "expert_vs_reference",
        "planner_version": PLANNER_VERSION,
        "reference": "od_mstar3 cpp_mstar (PRIMAL repository)",
        "inflation": inflation,
        "time_limit_s": time_limit,
        "seed": seed,
        "sets": rows,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--reference-path", default=os.environ.get(ENV_VAR, ""),
                        help=f"od_mstar3 directory with cpp_mstar built (or ${ENV_VAR})")
    parser.add_argument("--sets", default="0,1,2,3,4,5,6,7",
                        help="comma-separated indices into primalctl.expert.bench.SETS (2D ones are run)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--inflation", type=float, default=2.0)
    parser.add_argument("--time-limit", type=float, default=10.0)
    parser.add_argument("--_worker", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args._worker:
        _worker(args._worker)
        return 0
    if not args.reference_path or not os.path.isdir(args.reference_path):
        print(HOW_TO, file=sys.stderr)
        return 2
    result = run(args.reference_path, [int(i) for i in args.sets.split(",") if i],
                 args.seed, args.inflation, args.time_limit)
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
