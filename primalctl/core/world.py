"""The one world type for 2D and 3D: an obstacle grid plus agent starts and goals.

Positions are integer array indices: (row, col) in 2D, (x, y, z) in 3D, so ``obstacles[tuple(p)]`` is the
cell an agent stands on. Validation reports the first problem with the agent and cell it concerns.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from primalctl.core.grid import PaddedGrid
from primalctl.errors import WorldError

PRIMAL_LARGEST_SIDE = 160  # the largest world of PRIMAL's test grid, where its step limit stops growing


def step_limit(shape: tuple[int, ...] | list[int]) -> int:
    """The step limit of a world of this shape (evaluation's episodes, solve-expert's LaCAM fallback and DAgger's
    LaCAM labels all stop there): PRIMAL's where its test grid defines it, by the largest side: 256, 384 from
    side 80, 512 from side 160. Beyond side 160 it grows with the world as PRIMAL's 512 at 160x160 does: 512
    steps per 318, the longest shortest path of an empty 160x160 world (the sum of its sides less one each),
    so about 1.6 times the longest shortest path of the empty world of this shape (a 500x500 world: 1,607)."""
    side = max(shape)
    limit = 256 + 128 * int(side >= 80) + 128 * int(side >= PRIMAL_LARGEST_SIDE)
    if side > PRIMAL_LARGEST_SIDE:
        diameter = sum(int(s) - 1 for s in shape)
        limit = max(limit, -(-512 * diameter // (2 * (PRIMAL_LARGEST_SIDE - 1))))
    return limit


def longest_shortest_path(grid: PaddedGrid) -> int:
    """The longest shortest path between two free cells of one connected component (the grid's diameter), by a
    double sweep per component (a breadth-first search from any cell, then from the farthest cell it found): exact
    on trees (a maze), a lower bound elsewhere. The largest components come first, and a component of k cells,
    which holds no path longer than k - 1, ends it. Reads the grid's cached components (``PaddedGrid.components``)."""
    labels = grid.components().ravel()
    free = labels >= 0
    if not free.any():
        return 0
    _, first, sizes = np.unique(labels[free], return_index=True, return_counts=True)
    firsts = np.flatnonzero(free)[first]
    best = 0
    for k in np.argsort(-sizes, kind="stable"):
        if sizes[k] - 1 <= best:
            break
        start = np.array(np.unravel_index(firsts[k], grid.obstacles.shape))
        for _ in range(2):
            dist = grid.distance_map(start)
            start = np.array(np.unravel_index(int(np.argmax(dist)), dist.shape))
        best = max(best, int(dist.max()))
    return best


def map_step_limit(grid: PaddedGrid) -> int:
    """The step limit of a map's episodes (``eval --map``; ``grid``: the map's ``World.padded()``): ``step_limit`` of
    its shape, scaled by how much longer its longest shortest path is than that of the empty world of its shape (never
    below ``step_limit``). An open map keeps PRIMAL's limit; a maze, whose corridors wind, gets as many more steps as
    its paths are longer (the shipped 33x33 maze: 298 steps against 64 across, so 1,192 steps, not 256)."""
    shape = grid.obstacles.shape
    limit = step_limit(shape)
    diameter = sum(int(s) - 1 for s in shape)
    return max(limit, -(-limit * longest_shortest_path(grid) // max(diameter, 1)))


def _fmt(cell: np.ndarray) -> str:
    return "(" + ", ".join(str(int(c)) for c in cell) + ")"


@dataclass(frozen=True)
class World:
    """An obstacle grid (bool, (H, W) or (X, Y, Z)) and agents' starts and goals (int64, (N, D))."""

    obstacles: np.ndarray
    starts: np.ndarray
    goals: np.ndarray
    name: str = ""
    _grid: list = field(default_factory=list, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        obstacles = np.ascontiguousarray(np.asarray(self.obstacles, dtype=bool))
        if obstacles.ndim not in (2, 3):
            raise WorldError(f"obstacle grid must be 2D or 3D, got shape {obstacles.shape}")
        if min(obstacles.shape) < 1:
            raise WorldError(f"obstacle grid has an empty axis: shape {obstacles.shape}")
        object.__setattr__(self, "obstacles", obstacles)
        for name in ("starts", "goals"):
            arr = np.asarray(getattr(self, name))
            if arr.size == 0:
                arr = arr.reshape(0, obstacles.ndim)
            if arr.ndim != 2 or arr.shape[1] != obstacles.ndim:
                raise WorldError(
                    f"{name} must have shape (N, {obstacles.ndim}) for a {obstacles.ndim}D world, got {arr.shape}"
                )
            if not np.issubdtype(arr.dtype, np.integer):
                raise WorldError(f"{name} must be integer array indices, got dtype {arr.dtype}")
            object.__setattr__(self, name, np.ascontiguousarray(arr, dtype=np.int64))
        if self.starts.shape != self.goals.shape:
            raise WorldError(f"starts {self.starts.shape} and goals {self.goals.shape} differ in shape")

    @property
    def dim(self) -> int:
        return self.obstacles.ndim

    @property
    def shape(self) -> tuple[int, ...]:
        return self.obstacles.shape

    @property
    def num_agents(self) -> int:
        return int(self.starts.shape[0])

    @property
    def density(self) -> float:
        return float(self.obstacles.mean())

    def padded(self, pad: int = 1) -> PaddedGrid:
        """The obstacle grid padded for the native kernels (cached per padding)."""
        for grid in self._grid:
            if grid.pad == pad:
                return grid
        grid = PaddedGrid(self.obstacles, pad)
        self._grid.append(grid)
        return grid

    def with_agents(self, starts: np.ndarray, goals: np.ndarray, *, sound: bool = False) -> World:
        """The same obstacle grid with other starts and goals, sharing this world's padded grids (and so their
        connected components): the expert's per-state searches in DAgger build one of these per call.
        ``sound``: the caller vouches that ``validate`` would pass (the cells an environment's agents stand on,
        distinct and free, each reached from its start and so connected to its goal, with the goals of a sound
        world), and ``validate`` returns at once; it was a tenth of a DAgger update."""
        other = World(self.obstacles, starts, goals, self.name)
        object.__setattr__(other, "_grid", self._grid)
        if sound:
            object.__setattr__(other, "_sound", True)
        return other

    def validate(self) -> World:
        """Raise WorldError naming the first agent and cell at fault; return self when the world is sound."""
        if self.__dict__.get("_sound"):
            return self
        for name, cells in (("start", self.starts), ("goal", self.goals)):
            _check_inside(self.obstacles, cells, name)
            _check_unique(self.obstacles.shape, cells, name)
        labels = self.padded().components()
        s_lab = labels[tuple(self.starts.T)]
        g_lab = labels[tuple(self.goals.T)]
        bad = np.flatnonzero(s_lab != g_lab)
        if bad.size:
            i = int(bad[0])
            raise WorldError(
                f"agent {i}: goal {_fmt(self.goals[i])} is not reachable from its start {_fmt(self.starts[i])}; "
                "draw goals from the start's connected region"
            )
        return self


def world_hash(world: World, prefix: bytes = b"", digest_size: int = 32) -> hashlib.blake2b:
    """The project's one hash of a world: blake2b over ``prefix``, then its obstacles (as bools), starts and goals
    (as int64), each after its shape. What looks a world up (an expert's replay), keys an evaluation's journal
    (``hexdigest``) and, with a seed as ``prefix``, seeds an episode's draws (``planning.shield.episode_seed``)."""
    h = hashlib.blake2b(prefix, digest_size=digest_size)
    for part, dtype in ((world.obstacles, np.bool_), (world.starts, np.int64), (world.goals, np.int64)):
        a = np.ascontiguousarray(part, dtype=dtype)
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h


def _check_inside(obstacles: np.ndarray, cells: np.ndarray, name: str) -> None:
    shape = np.asarray(obstacles.shape)
    outside = np.flatnonzero(((cells < 0) | (cells >= shape)).any(axis=1))
    if outside.size:
        i = int(outside[0])
        raise WorldError(f"agent {i}: {name} {_fmt(cells[i])} is outside the {tuple(obstacles.shape)} grid")
    on_obstacle = np.flatnonzero(obstacles[tuple(cells.T)])
    if on_obstacle.size:
        i = int(on_obstacle[0])
        raise WorldError(f"agent {i}: {name} {_fmt(cells[i])} is on an obstacle")


def _check_unique(shape: tuple[int, ...], cells: np.ndarray, name: str) -> None:
    """``cells`` lie inside ``shape`` (checked before)."""
    if len(cells) < 2:
        return
    flat = np.ravel_multi_index(tuple(cells.T), shape)  # 1D keys: np.unique(axis=0) is ten times slower
    _, first, counts = np.unique(flat, return_index=True, return_counts=True)
    dup = np.flatnonzero(counts > 1)
    if dup.size:
        cell = cells[first[dup[0]]]
        agents = np.flatnonzero((cells == cell).all(axis=1))
        raise WorldError(
            f"agents {int(agents[0])} and {int(agents[1])} share the {name} cell {_fmt(cell)}; "
            f"every agent needs its own {name}"
        )
