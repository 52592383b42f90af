"""How many agents could the network's scores change a decision for? An upper bound on what scoring only those saves.

Under the shield the network's ranks are re-ordered distance first (``planning.shield.distance_first``): they only
break ties among moves whose cells lie equally far from the agent's goal. This plans an episode with LaCAM over PIBT
(shortest-path preferences, eval's ``--policy pibt``) on eval's own worlds and, at every configuration of the plan,
counts the agents that have (a) a tie among their nearest moves (the one class PIBT acts on unless pushed), (b) a tie
in any class of moves, (c) another agent in their 11-cell view, and both (a) and (c), (b) and (c): the agents a
network would have to score if the agents without ties, or alone in their view, kept earlier scores.
Usage: python benchmarks/tie_share.py [--agents N] [--size S --density D] [--episodes E] (eval's cells, seed 0).
"""

import argparse

import numpy as np

from primalctl.core.env import MAPFEnv
from primalctl.core.world import step_limit
from primalctl.evaluation.sources import WorldRequest, build_cells
from primalctl.planning.lacam import lacam
from primalctl.planning.shield import DistanceRanker, PibtShield, move_distances


def shares(world, view: int = 11) -> dict[str, float]:
    env = MAPFEnv(world=world, max_steps=step_limit(world.obstacles.shape), view_size=view, copy_obs=False)
    env.reset(options={"world": world})
    ranker, shield = DistanceRanker(0), PibtShield(0)
    ranker.reset(env)
    shield.reset(env)
    plan = lacam(env, ranker, shield, 2000, env.config.max_steps).cells
    counts = dict.fromkeys(("nearest_tie", "any_tie", "in_view", "nearest_tie_in_view", "any_tie_in_view"), 0)
    asked = 0
    for cells in plan[:-1]:
        env.place(cells)
        d = move_distances(env)
        finite = np.where(np.isinf(d), np.nan, d)
        best = np.nanmin(finite, axis=1)
        nearest = (d == best[:, None]).sum(1) >= 2
        same = d[:, :, None] == d[:, None, :]
        np.einsum("nii->ni", same)[:] = False  # a move ties with another, not with itself
        anytie = (same & np.isfinite(d)[:, :, None]).any((1, 2))
        seen = env.observer.view[:, 1].reshape(len(cells), -1).any(1)  # channel 1: other agents in the view
        counts["nearest_tie"] += int(nearest.sum())
        counts["any_tie"] += int(anytie.sum())
        counts["in_view"] += int(seen.sum())
        counts["nearest_tie_in_view"] += int((nearest & seen).sum())
        counts["any_tie_in_view"] += int((anytie & seen).sum())
        asked += len(cells)
    return {k: v / max(1, asked) for k, v in counts.items()} | {"steps": len(plan) - 1}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agents", type=int, default=1000)
    ap.add_argument("--size", type=int)
    ap.add_argument("--density", type=float)
    ap.add_argument("--episodes", type=int, default=1)
    a = ap.parse_args()
    cell = build_cells(WorldRequest(agents=a.agents, size=a.size, density=a.density, episodes=a.episodes, seed=0))[0][0]
    rows = [shares(w) for w in cell.worlds]
    w = cell.worlds[0]
    print(f"{a.agents} agents, {'x'.join(map(str, w.obstacles.shape))}, {len(rows)} episode(s), "
          f"{np.mean([r['steps'] for r in rows]):.0f} steps: share of agent-steps")
    for key in ("nearest_tie", "any_tie", "in_view", "nearest_tie_in_view", "any_tie_in_view"):
        print(f"  {key:22s} {np.mean([r[key] for r in rows]):6.1%}")


if __name__ == "__main__":
    main()
