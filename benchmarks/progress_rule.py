"""Which agents' preferences LaCAM re-orders distance first: every agent's (eval's rule), only the agent of highest
priority (the least that keeps PIBT's progress guarantee), none (the network's own order), or those LaGAT's
deadlock detection finds stuck (``deadlock``: the network's own order until an agent stands still among the same
neighbours; ``planning.lacam``).

    python benchmarks/progress_rule.py --rule all top none deadlock --seed 5150 --episodes 10 \\
        --cell 10,0.3,32 --cell 20,0.3,64 [--checkpoint RUN/checkpoint.pt] [--greedy] --out rules.csv

Each world (generated as eval generates them) is planned with LaCAM's first plan as ``primalctl eval --lacam-refine 0``
plans it, once per rule, by the shipped default model (or ``--checkpoint``; ``--policy pibt`` for PIBT's own
order, for which every rule but ``deadlock`` is the same). Prints success and the mean sum of costs per cell and
rule, the latter over the worlds every rule solved; writes one CSV row per world and rule.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import time
from pathlib import Path

import numpy as np

from primalctl.core.env import MAPFEnv
from primalctl.core.paths import costs
from primalctl.evaluation.inference import Inference
from primalctl.evaluation.sources import WorldRequest, build_cells
from primalctl.planning import lacam as lacam_module
from primalctl.planning.rules import progress_rule
from primalctl.planning.shield import distance_first
from primalctl.planning.shielded import DistanceGuided

RULES = ("all", "top", "none", "deadlock")


class RuledSearch(lacam_module.LacamSearch):
    """LaCAM with the network's raw preferences, re-ordered distance first for the agents ``rule`` names."""

    def __init__(self, *args, rule: str, **kwargs) -> None:
        super().__init__(*args, rules=[progress_rule("deadlock")] if rule == "deadlock" else (), **kwargs)
        self.rule = rule

    def node(self, cells, parent):
        node = super().node(cells, parent)
        if self.rule == "all":
            node.prefs = distance_first(self.env, node.prefs)
        elif self.rule == "top":  # the agent of highest priority: PIBT's guarantee needs only its order
            top = int(node.order[0])
            node.prefs[top] = distance_first(self.env, node.prefs)[top]
        return node


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rule", nargs="+", choices=RULES, default=list(RULES))
    parser.add_argument("--cell", action="append", default=[], help="SIDE,DENSITY,AGENTS (repeat)")
    parser.add_argument("--policy", choices=("model", "pibt"), default="model")
    parser.add_argument("--checkpoint", type=Path, default=None)
    parser.add_argument("--lacam-nodes", type=int, default=None)
    parser.add_argument("--greedy", action="store_true", help="rank by probability (default: sampled, as eval)")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=5150)
    parser.add_argument("--out", type=Path, default=Path("rules.csv"))
    args = parser.parse_args()
    if not args.cell:
        parser.error("no worlds: give --cell SIDE,DENSITY,AGENTS (it may repeat)")
    sample = False if args.greedy else None
    policy = Inference(policy=args.policy, checkpoint=args.checkpoint, sample=sample, shield="lacam",
                       lacam_nodes=args.lacam_nodes, lacam_refine=0, guide_margin=-1,
                       heuristic=True if args.policy == "model" else None).resolved()()
    ranker = policy.ranker.ranker if isinstance(policy.ranker, DistanceGuided) else policy.ranker
    trained = policy.observation.env_kwargs() if policy.observation is not None else {}
    rows = []
    for spec in args.cell:
        side, density, agents = spec.split(",")
        cw = build_cells(WorldRequest(2, int(side), float(density), int(agents), args.episodes, args.seed))[0][0]
        for k, world in enumerate(cw.worlds):
            for rule in args.rule:
                env = MAPFEnv(world=world, max_steps=cw.cell.max_steps, copy_obs=False, **trained)
                env.reset(options={"world": world})
                policy.reset(env)
                t0 = time.perf_counter()
                found = RuledSearch(env, ranker, policy.shield, cw.cell.max_steps, rule=rule).run(policy.budget)
                seconds = time.perf_counter() - t0
                soc = costs(env.grid.positions(found.cells), world.goals)[0] if found.solved else ""
                rows.append({"cell": spec, "world": k, "rule": rule, "solved": int(found.solved),
                             "sum_of_costs": soc, "nodes": found.nodes, "seconds": round(seconds, 2)})
                print(f"{spec} world {k} {rule}: {'solved' if found.solved else 'unsolved'}, {found.nodes} nodes, "
                      f"{seconds:.1f} s", flush=True)
    with args.out.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"\n{'cell':14} {'rule':8} {'success':>8} {'SoC (all solved)':>17}")
    for spec in args.cell:
        sel = [r for r in rows if r["cell"] == spec]
        common = {w for w in {r["world"] for r in sel} if all(r["solved"] for r in sel if r["world"] == w)}
        for rule in args.rule:
            mine = [r for r in sel if r["rule"] == rule]
            soc = [r["sum_of_costs"] for r in mine if r["world"] in common]
            print(f"{spec:14} {rule:8} {100 * np.mean([r['solved'] for r in mine]):7.0f}% "
                  f"{statistics.mean(soc) if soc else float('nan'):17.1f}")


if __name__ == "__main__":
    main()
