"""eval --policy pibt's planning on a MovingAI instance, stage by stage: distance maps, guide paths, LaCAM's native
search, the refinement (``primalctl bench plan``'s ``plan_stages``, which that command runs on the worlds eval
generates).

    python benchmarks/map_stages.py MAP SCEN AGENTS [AGENTS ...] [--rounds 1000] [--max-steps 2048]

Prints, per team size, the seconds of each stage, the search's configurations and steps, and the sum of costs
before and after the refinement.
"""

import argparse
from pathlib import Path

from primalctl.bench.plan_bench import plan_stages
from primalctl.evaluation.inference import LACAM_REFINE
from primalctl.evaluation.sources import WorldRequest, build_cells


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("map", type=Path)
    ap.add_argument("scen", type=Path)
    ap.add_argument("agents", type=int, nargs="+")
    ap.add_argument("--rounds", type=int, default=LACAM_REFINE)
    ap.add_argument("--max-steps", type=int, default=2048)
    a = ap.parse_args()
    for n in a.agents:
        world = build_cells(WorldRequest(map=a.map, scen=a.scen, agents=n, max_steps=a.max_steps))[0][0].worlds[0]
        r = plan_stages(world, a.max_steps, a.rounds)
        print(f"{a.map.stem} {n:5d} agents: maps {r['reset_s']:.2f} s, guide {r['guide_s']:.2f} s, "
              f"search {r['search_s']:.2f} s ({r['nodes']} "
              f"configurations, {r['steps']} steps, solved {r['solved']}), refinement {r['refine_s']:.2f} s "
              f"(sum of costs {r['soc_before']} -> {r['soc_after']})")


if __name__ == "__main__":
    main()
