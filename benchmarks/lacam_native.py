"""LaCAM with shortest-path preferences (``eval --policy pibt``): the Python loop against the native one, side by side.

    OMP_NUM_THREADS=1 python benchmarks/lacam_native.py --cell 32,0.2,64 --cell 64,0.1,256 --cell 160,0,1000 \\
        --episodes 3 --repeats 3 --seed 5150

Each world (generated as eval generates them, world k from default_rng((seed, k)); ``--dim 3`` for 3D) is searched
as eval searches it (the PIBT policy's ranker, shield and node budget, ``--lacam-nodes``; the step limit as the
horizon) by ``planning.lacam.LacamSearch`` (the Python reference) and by ``planning.lacam.lacam`` (the native
loop), in turn, ``--repeats`` times; the two plans must be identical. Prints per cell the median seconds of each
and their ratio, then the median ratio over every world.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from primalctl.core.env import MAPFEnv
from primalctl.evaluation.inference import Inference
from primalctl.evaluation.sources import WorldRequest, build_cells
from primalctl.planning.lacam import LacamSearch, SearchResult, lacam


def timed(policy, env: MAPFEnv, horizon: int, native: bool) -> tuple[SearchResult, float]:
    policy.reset(env)
    t0 = time.perf_counter()
    if native:
        found = lacam(env, policy.ranker, policy.shield, policy.budget, horizon)
    else:
        found = LacamSearch(env, policy.ranker, policy.shield, horizon).run(policy.budget)
    return found, time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cell", action="append", default=[], help="SIDE,DENSITY,AGENTS (repeat)")
    parser.add_argument("--dim", type=int, default=2)
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--lacam-nodes", type=int, default=None)
    parser.add_argument("--seed", type=int, default=5150)
    args = parser.parse_args()
    if not args.cell:
        parser.error("no worlds: give --cell SIDE,DENSITY,AGENTS (may repeat)")
    policy = Inference(policy="pibt", dim=args.dim, shield="lacam", lacam_nodes=args.lacam_nodes).resolved()()
    ratios = []
    print(f"{'world':18} {'solved':>6} {'nodes':>6} {'python s':>9} {'native s':>9} {'ratio':>7}")
    for spec in args.cell:
        side, density, agents = spec.split(",")
        req = WorldRequest(args.dim, int(side), float(density), int(agents), args.episodes, args.seed)
        cw = build_cells(req)[0][0]
        for k, world in enumerate(cw.worlds):
            env = MAPFEnv(world=world, max_steps=cw.cell.max_steps, copy_obs=False)
            env.reset(options={"world": world})
            env.goal_distances()  # computed once per world, outside both timings
            seconds: dict[bool, list[float]] = {False: [], True: []}
            for _ in range(args.repeats):
                (reference, s_py), (found, s_nat) = (timed(policy, env, cw.cell.max_steps, n) for n in (False, True))
                seconds[False].append(s_py)
                seconds[True].append(s_nat)
                if (found.solved, found.nodes) != (reference.solved, reference.nodes) or not np.array_equal(
                        found.cells, reference.cells):
                    raise SystemExit(f"{spec} world {k}: the native plan differs from the Python one")
            py, nat = statistics.median(seconds[False]), statistics.median(seconds[True])
            ratios.append(py / nat)
            print(f"{spec + f' #{k}':18} {found.solved!s:>6} {found.nodes:6d} {py:9.3f} {nat:9.4f} {py / nat:6.1f}x",
                  flush=True)
    print(f"median ratio Python / native over {len(ratios)} worlds: {statistics.median(ratios):.1f}x")


if __name__ == "__main__":
    main()
