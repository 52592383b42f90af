"""The standalone path validator: replays joint paths under the collision model.

Given a world and paths of shape (T+1, N, D) (t = 0 are the starts), it reports the first illegal move
(a jump of more than one cell, into an obstacle or off the map) or collision, or else the sum of costs
(each agent pays 1 per step until it reaches its goal for the last time) and the makespan.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from primalctl.core.collision import Occupancy
from primalctl.core.world import World


@dataclass(frozen=True)
class PathReport:
    valid: bool
    problem: str  # "" when valid
    step: int  # timestep of the first problem (the move from t to t+1), -1 when valid
    agents: tuple[int, ...]  # agents involved in the first problem
    sum_of_costs: int
    makespan: int
    reached: bool  # every agent ends on its goal

    def __str__(self) -> str:
        if self.valid:
            return f"valid: sum of costs {self.sum_of_costs}, makespan {self.makespan}"
        return self.problem


def costs(paths: np.ndarray, goals: np.ndarray) -> tuple[int, int]:
    """(sum of costs, makespan): per agent, the last timestep it is not on its goal, plus one."""
    off_goal = (paths != goals[None]).any(axis=2)  # (T+1, N)
    t_len = off_goal.shape[0]
    last_off = np.where(off_goal.any(axis=0), t_len - 1 - np.argmax(off_goal[::-1], axis=0), -1)
    per_agent = last_off + 1
    return int(per_agent.sum()), int(per_agent.max(initial=0))


def _fmt(p: np.ndarray) -> str:
    return "(" + ", ".join(str(int(c)) for c in p) + ")"


def validate_paths(world: World, paths: np.ndarray, *, require_goals: bool = True) -> PathReport:
    """Check ``paths`` (T+1, N, D) against ``world``; the report names the first problem found."""
    paths = np.asarray(paths)
    n, dim = world.num_agents, world.dim

    def fail(msg: str, step: int, agents: tuple[int, ...]) -> PathReport:
        return PathReport(False, msg, step, agents, -1, -1, False)

    if paths.ndim != 3 or paths.shape[1:] != (n, dim) or paths.shape[0] < 1:
        return fail(f"paths have shape {paths.shape}, expected (T+1, {n}, {dim})", -1, ())
    paths = paths.astype(np.int64)
    if not np.array_equal(paths[0], world.starts):
        i = int(np.flatnonzero((paths[0] != world.starts).any(axis=1))[0])
        return fail(f"agent {i} starts at {_fmt(paths[0, i])}, not at its start {_fmt(world.starts[i])}", 0, (i,))
    grid = world.padded()
    occ = Occupancy(grid, grid.cells(world.starts))
    shape = np.asarray(world.shape)
    for t in range(paths.shape[0] - 1):
        nxt = paths[t + 1]
        jump = np.abs(nxt - paths[t]).sum(axis=1)
        bad = np.flatnonzero(jump > 1)
        if bad.size:
            i = int(bad[0])
            return fail(f"agent {i} jumps from {_fmt(paths[t, i])} to {_fmt(nxt[i])} at step {t}", t, (i,))
        outside = np.flatnonzero(((nxt < 0) | (nxt >= shape)).any(axis=1))
        if outside.size:
            i = int(outside[0])
            return fail(f"agent {i} leaves the map at step {t}: {_fmt(nxt[i])}", t, (i,))
        walls = np.flatnonzero(world.obstacles[tuple(nxt.T)])
        if walls.size:
            i = int(walls[0])
            return fail(f"agent {i} enters the obstacle {_fmt(nxt[i])} at step {t}", t, (i,))
        result = occ.apply_targets(grid.cells(nxt))
        hit = np.flatnonzero(result.collided)
        if hit.size:
            agents = tuple(int(i) for i in hit)
            i = agents[0]
            return fail(
                f"collision at step {t}: agent {i} cannot move from {_fmt(paths[t, i])} to {_fmt(nxt[i])}"
                f" (agents involved: {', '.join(map(str, agents[:8]))})",
                t,
                agents,
            )
    reached = bool(np.array_equal(paths[-1], world.goals))
    if require_goals and not reached:
        i = int(np.flatnonzero((paths[-1] != world.goals).any(axis=1))[0])
        return PathReport(
            False, f"agent {i} ends at {_fmt(paths[-1, i])}, not on its goal {_fmt(world.goals[i])}",
            paths.shape[0] - 1, (i,), -1, -1, False,
        )
    soc, makespan = costs(paths, world.goals)
    return PathReport(True, "", -1, (), soc, makespan, reached)
