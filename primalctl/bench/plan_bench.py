"""``primalctl bench plan``: eval's PIBT planning at scale, its stages timed apart: the world's distance maps, the
guide paths (space utilisation optimisation), LaCAM's search (the native loop, shortest-path preferences) and the
large neighbourhood search that refines its plan, on the worlds ``eval --policy pibt --agents N`` picks."""

from __future__ import annotations

import statistics
import time
from typing import Any

from primalctl.core.env import MAPFEnv
from primalctl.evaluation.inference import GUIDE_MARGIN, LACAM_REFINE
from primalctl.evaluation.sources import WorldRequest, build_cells
from primalctl.planning.lacam import LACAM_NODES, SearchBudget
from primalctl.planning.shield import DistanceRanker
from primalctl.planning.shielded import Searched


def plan_stages(world, max_steps: int, rounds: int = LACAM_REFINE) -> dict[str, Any]:
    """eval --policy pibt's planning of one world, its stages timed apart: the environment's reset with the distance
    maps, the guide paths, LaCAM's search, the refinement (and the search's configurations and steps, the sums of
    costs)."""
    env = MAPFEnv(world=world, max_steps=max_steps, copy_obs=False)
    t0 = time.perf_counter()
    env.reset(options={"world": world})
    env.goal_distances()
    t1 = time.perf_counter()
    ranker = DistanceRanker(guide_margin=GUIDE_MARGIN)
    stage = Searched(ranker, SearchBudget(LACAM_NODES, grows=True), rounds)  # eval's --policy pibt search
    stage.reset(env)
    ranker.guide_for(env)
    tg = time.perf_counter()
    found = stage.search(env)
    t2 = time.perf_counter()
    refined = stage.refined(env, found)
    t3 = time.perf_counter()
    before, after = refined.refined or (1, 1)
    return {"reset_s": t1 - t0, "guide_s": tg - t1, "search_s": t2 - tg, "refine_s": t3 - t2, "solved": found.solved,
            "nodes": found.nodes, "steps": len(found.cells) - 1, "soc_before": before, "soc_after": after,
            "refined_soc": after / before}


def plan_case(agents: int, episodes: int, seed: int, rounds: int = LACAM_REFINE) -> dict[str, Any]:
    """Medians over ``episodes`` worlds of the team size's default cell (eval's world for it and step limit)."""
    cells, _ = build_cells(WorldRequest(2, None, None, agents, episodes, seed))
    cw = cells[0]
    rows = [plan_stages(world, cw.cell.max_steps, rounds) for world in cw.worlds]
    med = {k: statistics.median(r[k] for r in rows)
           for k in ("reset_s", "guide_s", "search_s", "refine_s", "nodes", "steps", "refined_soc")}
    return {"agents": agents, "world": f"{cw.cell.shape[0]}x{cw.cell.shape[1]}, {cw.cell.density:g}",
            "max_steps": cw.cell.max_steps, "episodes": len(rows), "solved": sum(r["solved"] for r in rows),
            "rounds": rounds, **med}


def run_plan_bench(agents: tuple[int, ...] = (1000, 10000), episodes: int = 3, seed: int = 0,
                   rounds: int = LACAM_REFINE) -> dict[str, Any]:
    return {"cases": [plan_case(n, episodes, seed, rounds) for n in agents]}
