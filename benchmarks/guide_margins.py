"""The guide paths' margin on MovingAI placements: ``--policy pibt``'s LaCAM first plan and its refinement (1000
rounds) with each margin beside none, per instance, and the medians over instances of each margin's costs over the
unguided ones (docs/evaluation.md, "Guide paths").

    python benchmarks/guide_margins.py --maps DIR --scenario 2 --agents 100 500 1000 --margins none 5 10 20

For every ``NAME.map`` in DIR with a ``NAME-random-K.scen`` beside it and every team size the scenario holds. The
refinement runs with one seed (0) for every margin, so the margins differ only in the plans they start from.
"""

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from primalctl import _native
from primalctl.core.env import MAPFEnv
from primalctl.evaluation.sources import WorldRequest, build_cells
from primalctl.planning.lacam import LACAM_NODES, REFINE_GROUP
from primalctl.planning.shield import DistanceRanker
from primalctl.planning.shielded import SearchBudget, Searched


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", type=Path, required=True)
    ap.add_argument("--scenario", type=int, default=2)
    ap.add_argument("--agents", type=int, nargs="+", default=[100, 500, 1000])
    ap.add_argument("--margins", nargs="+", default=["none", "5", "10", "20"], help="'none' first: the reference")
    ap.add_argument("--rounds", type=int, default=1000)
    ap.add_argument("--max-steps", type=int, default=2048)
    a = ap.parse_args()
    margins = [None if m == "none" else int(m) for m in a.margins]
    rows = []
    for m in sorted(a.maps.glob("*.map")):
        scen = a.maps / f"{m.stem}-random-{a.scenario}.scen"
        if not scen.exists():
            continue
        held = sum(1 for line in scen.read_text().splitlines()[1:] if line.strip())
        for n in (k for k in a.agents if k <= held):
            world = build_cells(WorldRequest(map=m, scen=scen, agents=n, max_steps=a.max_steps))[0][0].worlds[0]
            res = {}
            for g in margins:
                env = MAPFEnv(world=world, max_steps=a.max_steps, copy_obs=False)
                env.reset(options={"world": world})
                env.goal_distances()
                t0 = time.perf_counter()
                stage = Searched(DistanceRanker(guide_margin=g), SearchBudget(LACAM_NODES, grows=True), 0)
                stage.reset(env)
                found = stage.search(env)
                if not found.solved:
                    res[g] = None
                    continue
                _, _, _, _, before, after = _native.refine_plan(
                    env.grid.blocked, env.grid.pad, np.ascontiguousarray(found.cells, dtype=np.int64),
                    np.ascontiguousarray(env.goal_cells, dtype=np.int64), env.goal_distances(),
                    max(a.max_steps, len(found.cells) - 1), a.rounds, REFINE_GROUP, 0, -1.0)
                res[g] = (before, after, time.perf_counter() - t0)
            ref = res[margins[0]]
            cells = "  ".join(f"{g}: " + ("unsolved" if v is None else f"{v[0]} -> {v[1]} ({v[2]:.2f} s)")
                              for g, v in res.items())
            print(f"{m.stem:24s} {n:5d}  {cells}", flush=True)
            if ref is not None and all(v is not None for v in res.values()):
                rows.append({g: (v[0] / ref[0], v[1] / ref[1], v[2] / ref[2]) for g, v in res.items()})
    for g in margins[1:]:
        med = [round(statistics.median(r[g][k] for r in rows), 4) for k in range(3)]
        print(f"margin {g}: first plans {med[0]}, refined {med[1]}, time {med[2]} times margin {margins[0]}'s "
              f"(medians over {len(rows)} instances)")


if __name__ == "__main__":
    main()
