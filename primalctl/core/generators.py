"""World generators, each driven by a seeded ``numpy.random.Generator``.

- ``random_obstacles``: a uniform random obstacle grid with an exact obstacle count;
- ``primal_params``: PRIMAL's training distribution of (side, density);
- ``place_agents``: random distinct starts on free cells, each goal drawn from its start's connected
  region (distinct goals), so every agent can reach its goal on its own;
- ``make_way_world``: a random world where some agents start on their own goal, on another agent's shortest
  path, so that the other agent can pass only if they make way.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from primalctl.core.grid import PaddedGrid
from primalctl.core.world import World
from primalctl.errors import ConfigError, WorldError

PRIMAL_SIDES = (10, 40, 70)
PRIMAL_SIDE_PROBS = (0.5, 0.25, 0.25)
PRIMAL_DENSITY_TRIANGLE = (0.0, 0.33, 0.5)  # left, mode, right
DISTRIBUTIONS = ("uniform", "primal")


def check_density(density: float) -> float:
    if not 0.0 <= density < 1.0:
        raise ConfigError(f"density {density} is outside [0, 1): give the fraction of blocked cells, e.g. 0.2")
    return float(density)


def world_problems(dim: int, size: int, density: float, *, min_size: int = 1) -> list[str]:
    """The problems of a (dim, size, density) world description, one message per bad key."""
    problems = []
    if dim not in (2, 3):
        problems.append(f"dim: {dim} is not supported, use 2 or 3")
    if size < min_size:
        problems.append(f"size: {size} must be at least {min_size}")
    try:
        check_density(density)
    except ConfigError as exc:
        problems.append(f"density: {exc}")
    return problems


def random_obstacles(rng: np.random.Generator, shape: Sequence[int], density: float) -> np.ndarray:
    """A bool grid of ``shape`` with exactly round(density * volume) obstacles at uniform random cells."""
    check_density(density)
    volume = int(np.prod(shape))
    grid = np.zeros(volume, dtype=bool)
    grid[rng.permutation(volume)[: int(round(density * volume))]] = True
    return grid.reshape(tuple(shape))


def primal_params(rng: np.random.Generator) -> tuple[int, float]:
    """(side, density) from PRIMAL's training distribution."""
    side = int(rng.choice(PRIMAL_SIDES, p=PRIMAL_SIDE_PROBS))
    left, mode, right = PRIMAL_DENSITY_TRIANGLE
    return side, float(rng.triangular(left, mode, right))


def place_agents(rng: np.random.Generator, obstacles: np.ndarray, num_agents: int) -> tuple[np.ndarray, np.ndarray]:
    """Distinct random starts on free cells; each goal a distinct free cell of its start's region."""
    obstacles = np.asarray(obstacles, dtype=bool)
    labels = PaddedGrid(obstacles, 1).components().ravel()
    free = np.flatnonzero(labels >= 0)
    if num_agents > free.size:
        raise WorldError(
            f"{num_agents} agents do not fit on {free.size} free cells; use fewer agents or a lower density"
        )
    start_idx = free[rng.choice(free.size, num_agents, replace=False)]
    goal_idx = np.empty(num_agents, dtype=np.int64)
    order = np.argsort(labels[free], kind="stable")
    by_region = free[order]
    bounds = np.searchsorted(labels[by_region], np.arange(labels.max() + 2))
    start_regions = labels[start_idx]
    for region in np.unique(start_regions):
        members = np.flatnonzero(start_regions == region)
        cells = by_region[bounds[region] : bounds[region + 1]]
        goal_idx[members] = cells[rng.choice(cells.size, members.size, replace=False)]
    unravel = np.unravel_index
    starts = np.stack(unravel(start_idx, obstacles.shape), axis=1).astype(np.int64)
    goals = np.stack(unravel(goal_idx, obstacles.shape), axis=1).astype(np.int64)
    return starts, goals


def random_world(
    rng: np.random.Generator, dim: int, size: int, density: float, num_agents: int, name: str = ""
) -> World:
    """A cubic/square world of side ``size`` with uniform random obstacles and placed agents."""
    if dim not in (2, 3):
        raise ConfigError(f"dimension {dim} is not supported: use 2 or 3")
    if size < 1:
        raise ConfigError(f"world size {size} must be at least 1")
    obstacles = random_obstacles(rng, (size,) * dim, density)
    starts, goals = place_agents(rng, obstacles, num_agents)
    return World(obstacles, starts, goals, name=name)


def make_way_world(
    rng: np.random.Generator, dim: int, size: int, density: float, num_agents: int, on_goal: int, name: str = ""
) -> World:
    """``random_world`` where ``on_goal`` agents (the last ones; at most ``num_agents - 1``) start on their own
    goal, at a cell of a shortest path of one of the other agents (the movers), chosen among its bottleneck
    cells where it has any (cells that every shortest path of that mover crosses), so that the mover either
    waits for them to step aside or takes a longer way. Where no mover's shortest path has a cell left that no
    other agent starts or ends on, the agent starts on its goal at a random free cell."""
    world = random_world(rng, dim, size, density, num_agents, name=name)
    k = min(int(on_goal), num_agents - 1)
    if k <= 0:
        return world
    starts, goals = world.starts.copy(), world.goals.copy()
    grid = world.padded()
    shape = world.obstacles.shape
    movers = num_agents - k
    taken = np.zeros(world.obstacles.size, dtype=bool)  # flat: the cells placed so far
    taken[np.ravel_multi_index(tuple(starts[:movers].T), shape)] = True
    taken[np.ravel_multi_index(tuple(goals[:movers].T), shape)] = True
    candidates = []  # per mover: its bottleneck cells (or all its path cells), as flat indices
    for m in range(movers):
        ds, dg = grid.distance_map(starts[m]), grid.distance_map(goals[m])
        length = ds[tuple(goals[m])]
        on_path = (ds >= 0) & (dg >= 0) & (ds + dg == length)
        levels = np.bincount(ds[on_path], minlength=length + 1)
        bottleneck = on_path & (levels[np.clip(ds, 0, length)] == 1)
        candidates.append((np.flatnonzero(bottleneck.ravel()), np.flatnonzero(on_path.ravel())))
    for j in range(movers, num_agents):
        for m in rng.permutation(movers):
            cells = next((c[~taken[c]] for c in candidates[m] if (~taken[c]).any()), None)
            if cells is not None:
                cell = int(cells[rng.integers(cells.size)])
                starts[j] = goals[j] = np.unravel_index(cell, shape)
                taken[cell] = True
                break
        else:  # no mover's path has a cell left: at home on a random free cell instead
            free = np.flatnonzero(~taken & ~world.obstacles.ravel())
            cell = int(free[rng.integers(free.size)])
            starts[j] = goals[j] = np.unravel_index(cell, shape)
            taken[cell] = True
    return world.with_agents(starts, goals)  # shares the padded grid built above


def primal_world(rng: np.random.Generator, dim: int, num_agents: int, name: str = "") -> World:
    """A world from PRIMAL's training distribution (side in {10, 40, 70}, triangular density)."""
    side, density = primal_params(rng)
    return random_world(rng, dim, side, density, num_agents, name=name)


def world_on_map(rng: np.random.Generator, obstacles: np.ndarray, num_agents: int, name: str = "") -> World:
    """Agents placed at random on a given obstacle grid (for example a MovingAI map)."""
    starts, goals = place_agents(rng, obstacles, num_agents)
    return World(np.asarray(obstacles, dtype=bool), starts, goals, name=name)
