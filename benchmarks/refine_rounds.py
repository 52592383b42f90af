"""How much large neighbourhood search (``planning.lacam.refine``) buys on LaCAM's plans, per budget of rounds.

    python benchmarks/refine_rounds.py --rounds 0 250 500 1000 2000 4000 --seed 5150 --episodes 5 \\
        --cell 20,0.3,64 --cell 40,0.2,128 --map MAPS/warehouse-10-20-10-2-1.map:100 --out refine.csv

Each world is planned once with LaCAM as ``primalctl eval`` plans it (``--policy`` model, the default shipped one,
or pibt; ``--lacam-nodes``), then the same plan is refined with every budget in ``--rounds`` (each round
replans a group of 8 agents; the refinement's seed as in eval). Prints, per world source and budget,
the mean sum of costs over the plans' own (budget 0) and over the agents' shortest paths, and the median
seconds the refinement took; writes one CSV row per world and budget. Worlds: ``--cell SIDE,DENSITY,AGENTS``
(generated as eval generates them, world k from default_rng((seed, k))) and ``--map FILE:AGENTS`` (that many
agents placed at random on the map, as ``eval --map`` without ``--scen``).
"""

from __future__ import annotations

import argparse
import csv
import statistics
import time
from pathlib import Path

from primalctl.core.env import MAPFEnv
from primalctl.core.paths import costs
from primalctl.evaluation.inference import Inference
from primalctl.evaluation.metrics import lower_bounds
from primalctl.evaluation.sources import WorldRequest, build_cells


def sources(args: argparse.Namespace) -> list[tuple[str, list]]:
    out = []
    for spec in args.cell:
        side, density, agents = spec.split(",")
        req = WorldRequest(args.dim, int(side), float(density), int(agents), args.episodes, args.seed)
        out.append((f"{side}/{density}/{agents}", build_cells(req)[0][0]))
    for spec in args.map:
        path, agents = spec.rsplit(":", 1)
        req = WorldRequest(args.dim, agents=int(agents), episodes=args.episodes, seed=args.seed,
                           max_steps=args.max_steps, map=Path(path))
        out.append((f"{Path(path).stem}/{agents}", build_cells(req)[0][0]))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, nargs="+", default=[0, 250, 500, 1000, 2000, 4000])
    parser.add_argument("--cell", action="append", default=[], help="SIDE,DENSITY,AGENTS (repeat)")
    parser.add_argument("--map", action="append", default=[], help="MAP_FILE:AGENTS (repeat)")
    parser.add_argument("--dim", type=int, default=2)
    parser.add_argument("--policy", choices=("model", "pibt"), default="model")
    parser.add_argument("--lacam-nodes", type=int, default=None)
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--seed", type=int, default=5150)
    parser.add_argument("--max-steps", type=int, default=2048, help="step limit on maps (cells: PRIMAL's)")
    parser.add_argument("--out", type=Path, default=Path("refine.csv"))
    args = parser.parse_args()
    if not args.cell and not args.map:
        parser.error("no worlds: give --cell SIDE,DENSITY,AGENTS or --map MAP_FILE:AGENTS (either may repeat)")
    policy = Inference(policy=args.policy, dim=args.dim, shield="lacam", lacam_nodes=args.lacam_nodes,
                       lacam_refine=0).resolved()()
    trained = policy.observation.env_kwargs() if policy.observation is not None else {}
    rows = []
    worlds = sources(args)
    for label, cw in worlds:
        for k, world in enumerate(cw.worlds):
            env = MAPFEnv(world=world, max_steps=cw.cell.max_steps, copy_obs=False, **trained)
            env.reset(options={"world": world})
            policy.reset(env)
            t0 = time.perf_counter()
            found = policy.search(env)
            search = time.perf_counter() - t0
            if not found.solved:
                print(f"{label} world {k}: LaCAM found no plan, skipped")
                continue
            lb = lower_bounds(world)[0]
            first = costs(env.grid.positions(found.cells), world.goals)[0]
            for r in args.rounds:
                t0 = time.perf_counter()
                ref = policy.refined(env, found, r)
                seconds = time.perf_counter() - t0
                rows.append({"worlds": label, "world": k, "rounds": r,
                             "sum_of_costs": ref.refined[1] if ref.refined else first, "first_plan": first,
                             "lower_bound": lb, "refine_s": round(seconds, 4), "search_s": round(search, 3)})
            print(f"{label} world {k}: " + ", ".join(f"{row['rounds']}: {row['sum_of_costs']}"
                                                    for row in rows if row["worlds"] == label and row["world"] == k),
                  flush=True)
    with args.out.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"\n{'worlds':28} {'rounds':>12} {'SoC / first':>11} {'SoC / LB':>9} {'refine s':>9}")
    for label, _ in worlds:
        for r in args.rounds:
            sel = [row for row in rows if row["worlds"] == label and row["rounds"] == r]
            if not sel:
                continue
            first = statistics.mean(row["sum_of_costs"] / row["first_plan"] for row in sel)
            lbr = statistics.mean(row["sum_of_costs"] / row["lower_bound"] for row in sel)
            seconds = statistics.median(row["refine_s"] for row in sel)
            print(f"{label:28} {r:12d} {first:11.3f} {lbr:9.3f} {seconds:9.3f}")


if __name__ == "__main__":
    main()
