"""The standalone path validator: judges joint paths from positions alone, an oracle for the collision model.

Given a world and paths of shape (T+1, N, D) (t = 0 are the starts), it reports the first problem, or else the sum
of costs (each agent pays 1 per step until it reaches its goal for the last time) and the makespan. It reads only
the path arrays and the obstacle grid, never ``Occupancy`` or the environment, so that a plan it accepts is checked
against the rules themselves, not against the code that stepped or planned it (tests/core/test_paths.py holds the
two to agreement). A joint move is legal exactly when the collision model (docs/collision-model.md, simultaneous
moves) refuses none of its moves: every agent stays or moves one cell along one axis into a free cell of the map;
no two agents stand on one cell after it; no two agents swap cells; and no cycle of agents each enters the cell
the next one leaves (a rotation). An agent may follow another into the cell that one leaves in the same step.

Each problem has a ``reason`` (``REASONS``), checked in this order: the shape of the array, the start, then time
by time (the positions at the start first, for a world that was not validated) the move into time t in the order
of the model's rules (a jump, off the map, into a wall, a shared cell, a swap, a rotation), and last the goals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from primalctl.core.world import World

REASONS = ("shape", "start", "jump", "off_map", "wall", "shared_cell", "swap", "rotation", "goal")


@dataclass(frozen=True)
class PathReport:
    valid: bool
    problem: str  # "" when valid
    step: int  # timestep of the first problem (the move from t to t+1), -1 when valid
    agents: tuple[int, ...]  # agents involved in the first problem
    sum_of_costs: int
    makespan: int
    reached: bool  # every agent ends on its goal
    reason: str = ""  # one of REASONS, "" when valid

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


def _names(agents) -> str:
    """'agent 0 and agent 3', 'agent 0, agent 1 and agent 2' (the first eight, then how many more)."""
    words = [f"agent {int(a)}" for a in agents[:8]]
    if len(agents) > 8:
        words.append(f"{len(agents) - 8} more")
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


def _fail(reason: str, msg: str, step: int, agents) -> PathReport:
    return PathReport(False, msg, step, tuple(int(a) for a in agents), -1, -1, False, reason)


def validate_paths(world: World, paths: np.ndarray, *, require_goals: bool = True) -> PathReport:
    """Check ``paths`` (T+1, N, D) against ``world``; the report names the first problem found (see the module)."""
    paths = np.asarray(paths)
    n, dim = world.num_agents, world.dim
    if paths.ndim != 3 or paths.shape[1:] != (n, dim) or paths.shape[0] < 1:
        return _fail("shape", f"paths have shape {paths.shape}, expected (T+1, {n}, {dim})", -1, ())
    paths = paths.astype(np.int64)
    if not np.array_equal(paths[0], world.starts):
        i = int(np.flatnonzero((paths[0] != world.starts).any(axis=1))[0])
        return _fail("start", f"agent {i} starts at {_fmt(paths[0, i])}, not at its start {_fmt(world.starts[i])}",
                     0, (i,))
    if n:
        problem = _first_problem(world.obstacles, paths)
        if problem is not None:
            return problem
    reached = bool(np.array_equal(paths[-1], world.goals))
    if require_goals and not reached:
        i = int(np.flatnonzero((paths[-1] != world.goals).any(axis=1))[0])
        return _fail("goal", f"agent {i} ends at {_fmt(paths[-1, i])}, not on its goal {_fmt(world.goals[i])}",
                     paths.shape[0] - 1, (i,))
    soc, makespan = costs(paths, world.goals)
    return PathReport(True, "", -1, (), soc, makespan, reached)


def _first_problem(obstacles: np.ndarray, paths: np.ndarray) -> PathReport | None:
    """The first problem, time by time, or None. Every check is vectorised over all times; the checks of time t
    may read garbage where an earlier check of time t fails (an agent off the map is looked up at the nearest
    cell), and the moves into time t assume the positions at t - 1 are distinct cells of the map, which holds
    because time t - 1 is judged first."""
    shape = np.asarray(obstacles.shape)
    outside = ((paths < 0) | (paths >= shape)).any(axis=2)  # (T+1, N)
    flat = np.ravel_multi_index(tuple(np.moveaxis(np.clip(paths, 0, shape - 1), 2, 0)), obstacles.shape)
    wall = obstacles.reshape(-1)[flat] & ~outside
    shared = _shared(flat)
    jump = np.abs(np.diff(paths, axis=0)).sum(axis=2) > 1  # (T, N): diagonal or longer
    follow = _follow(flat)
    n = paths.shape[1]
    swap = (follow < n) & (np.take_along_axis(follow, follow, axis=1) == np.arange(n + 1))
    rotation = _on_cycle(follow) & ~swap
    none = np.zeros((1, n), dtype=bool)
    checks = {  # all (T+1, N), row t: a problem of the move into time t, in the order they are judged
        "jump": np.vstack([none, jump]), "off_map": outside, "wall": wall, "shared_cell": shared,
        "swap": np.vstack([none, swap[:, :-1]]), "rotation": np.vstack([none, rotation[:, :-1]]),
    }
    bad_times = np.flatnonzero(np.logical_or.reduce([m.any(axis=1) for m in checks.values()]))
    if not bad_times.size:
        return None
    t = int(bad_times[0])
    reason = next(r for r, mask in checks.items() if mask[t].any())
    i = int(np.flatnonzero(checks[reason][t])[0])
    return _describe(reason, t, i, paths, flat, follow)


def _shared(flat: np.ndarray) -> np.ndarray:
    """(T+1, N) bool: the agent stands on a cell another agent stands on at the same time."""
    keys = (np.arange(len(flat))[:, None] * (int(flat.max()) + 1) + flat).ravel()
    _, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    return (counts[inverse.reshape(-1)] > 1).reshape(flat.shape)


def _follow(flat: np.ndarray) -> np.ndarray:
    """(T, N + 1) int: row t, agent i: the agent j that stands at time t on the cell i moves into (i enters the
    cell j leaves or stays on), or N where i stays or enters a cell nobody stands on; column N (nobody) points to
    itself. A swap is a pair pointing at each other, a rotation a longer cycle of these links."""
    steps, n = len(flat) - 1, flat.shape[1]
    if steps == 0:
        return np.full((0, n + 1), n)
    width = int(flat.max()) + 1
    now = (np.arange(steps)[:, None] * width + flat[:-1]).ravel()
    order = np.argsort(now, kind="stable")
    target = (np.arange(steps)[:, None] * width + flat[1:]).ravel()
    at = np.minimum(np.searchsorted(now[order], target), now.size - 1)
    found = (now[order][at] == target) & (flat[1:] != flat[:-1]).ravel()
    links = np.where(found, order[at] % n, n).reshape(steps, n)
    return np.hstack([links, np.full((steps, 1), n)])


def _on_cycle(follow: np.ndarray) -> np.ndarray:
    """(T, N + 1) bool: the agent lies on a closed walk of follow links (a swap or a rotation). Following the links
    2^k >= N + 1 times from an agent ends on 'nobody' unless the walk closes, found by pointer doubling."""
    n = follow.shape[1] - 1
    far = follow
    for _ in range(max(1, int(n).bit_length())):
        far = np.take_along_axis(far, far, axis=1)
    return far != n


def _describe(reason: str, t: int, i: int, paths: np.ndarray, flat: np.ndarray, follow: np.ndarray) -> PathReport:
    """The report of the problem ``reason`` of agent ``i`` at time ``t`` (step t - 1, the move into time t)."""
    step, here = max(t - 1, 0), paths[t, i]
    if reason == "jump":
        return _fail(reason, f"agent {i} jumps from {_fmt(paths[t - 1, i])} to {_fmt(here)} at step {step}", step,
                     (i,))
    if reason == "off_map":
        what = f"starts off the map at {_fmt(here)}" if t == 0 else f"leaves the map at step {step}: {_fmt(here)}"
        return _fail(reason, f"agent {i} {what}", step, (i,))
    if reason == "wall":
        what = f"starts on the obstacle {_fmt(here)}" if t == 0 else f"enters the obstacle {_fmt(here)} at step {step}"
        return _fail(reason, f"agent {i} {what}", step, (i,))
    if reason == "shared_cell":
        agents = np.flatnonzero(flat[t] == flat[t, i])
        if t == 0:
            return _fail(reason, f"collision at the start: {_names(agents)} start on the cell {_fmt(here)}", 0, agents)
        return _fail(reason, f"collision at step {step}: {_names(agents)} end it on the same cell {_fmt(here)} "
                     "(a vertex conflict)", step, agents)
    cycle = [i]
    while (j := int(follow[step, cycle[-1]])) != i:
        cycle.append(j)
    if reason == "swap":
        j = cycle[1]
        return _fail(reason, f"collision at step {step}: agent {i} and agent {j} swap the cells "
                     f"{_fmt(paths[step, i])} and {_fmt(paths[step, j])} (an edge conflict)", step, cycle)
    cells = ", ".join(_fmt(paths[step, a]) for a in cycle)
    return _fail(reason, f"collision at step {step}: {_names(cycle)} rotate through {cells}, each entering the cell "
                 "the next one leaves (a rotation, which the collision model refuses)", step, cycle)
