"""eval --policy pibt's planning on a MovingAI instance, stage by stage: distance maps, LaCAM's native search, the
refinement (``primalctl bench plan`` does the same on the worlds eval generates).

    python benchmarks/map_stages.py MAP SCEN AGENTS [AGENTS ...] [--rounds 1000] [--max-steps 2048]

Prints, per team size, the seconds of each stage, the search's configurations and steps, and the sum of costs
before and after the refinement.
"""

import argparse
import time
from pathlib import Path

from primalctl.core.env import MAPFEnv
from primalctl.evaluation.sources import WorldRequest, build_cells
from primalctl.planning.lacam import SearchBudget, lacam, refine
from primalctl.planning.shield import DistanceRanker, PibtShield, episode_seed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("map", type=Path)
    ap.add_argument("scen", type=Path)
    ap.add_argument("agents", type=int, nargs="+")
    ap.add_argument("--rounds", type=int, default=1000)
    ap.add_argument("--max-steps", type=int, default=2048)
    a = ap.parse_args()
    for n in a.agents:
        world = build_cells(WorldRequest(map=a.map, scen=a.scen, agents=n, max_steps=a.max_steps))[0][0].worlds[0]
        env = MAPFEnv(world=world, max_steps=a.max_steps, view_size=3, copy_obs=False)
        t0 = time.perf_counter()
        env.reset(options={"world": world})
        env.goal_distances()
        t1 = time.perf_counter()
        ranker, shield = DistanceRanker(0), PibtShield(0)
        ranker.reset(env)
        shield.reset(env)
        found = lacam(env, ranker, shield, SearchBudget(), a.max_steps)
        t2 = time.perf_counter()
        refined = refine(env, found, a.rounds, episode_seed(2, env), a.max_steps)
        t3 = time.perf_counter()
        before, after = refined.refined if refined.refined else (None, None)
        print(f"{a.map.stem} {n:5d} agents: maps {t1 - t0:.2f} s, search {t2 - t1:.2f} s ({found.nodes} "
              f"configurations, {len(found.cells) - 1} steps, solved {found.solved}), refinement {t3 - t2:.2f} s "
              f"(sum of costs {before} -> {after})")


if __name__ == "__main__":
    main()
