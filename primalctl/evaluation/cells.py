"""Cells: groups of evaluation instances that share a world description (dim, shape, density, team).

A cell comes from generated worlds (world k drawn from ``numpy.random.default_rng([seed, k])``, as
``gen-maps`` draws them), from a dataset's worlds (grouped by dimension, shape, team size and density), or
from a MovingAI map (with a scenario: its first K agents; without: K agents at random per episode).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from primalctl.core import formats
from primalctl.core.dataset import Dataset
from primalctl.core.formats import load_world_from_files
from primalctl.core.generators import random_world
from primalctl.core.world import World, map_step_limit, step_limit

# The team-fit rule used when no --size is given: agents fill at most 1/25 of the cells (PRIMAL's largest
# test, 1024 agents on 160x160, fills 4%), on the smallest side of this list that allows it.
FIT_SIDES = {2: (10, 20, 40, 80, 160), 3: (8, 16, 32, 64)}
FIT_FILL = 1 / 25
FIT_DENSITY = {2: 0.0, 3: 0.1}


@dataclass(frozen=True)
class Cell:
    """The world description shared by a cell's episodes."""

    dim: int
    shape: tuple[int, ...]
    density: float  # generated: the requested density; dataset or map: the measured one
    agents: int
    max_steps: int
    source: str = "random"  # "random", "dataset" or "map"
    map: str | None = None  # the map or dataset file name

    @property
    def size(self) -> int | None:
        """The side of a square/cubic world, else None."""
        return self.shape[0] if len(set(self.shape)) == 1 else None

    def describe(self) -> dict:
        return {**asdict(self), "shape": list(self.shape), "size": self.size}

    def label(self) -> str:
        where = "x".join(map(str, self.shape)) + (f" {self.map}" if self.map else "")
        return f"{self.dim}D {where} d={self.density:.2f} n={self.agents}"


@dataclass(frozen=True)
class CellWorlds:
    cell: Cell
    worlds: list[World]


def fit_world(dim: int, agents: int) -> tuple[int, float]:
    """(side, density) of a world fit for ``agents`` (the rule above; beyond the list the side grows)."""
    for side in FIT_SIDES[dim]:
        if agents <= FIT_FILL * side**dim:
            return side, FIT_DENSITY[dim]
    return math.ceil((agents / FIT_FILL) ** (1 / dim)), FIT_DENSITY[dim]


def generated_cell(dim: int, size: int, density: float, agents: int, episodes: int, seed: int,
                   max_steps: int | None = None) -> CellWorlds:
    shape = (size,) * dim
    cell = Cell(dim, shape, float(density), agents, max_steps or step_limit(shape))
    worlds = [random_world(np.random.default_rng([seed, k]), dim, size, density, agents) for k in range(episodes)]
    return CellWorlds(cell, worlds)


def map_cell(map_file: Path, scen: Path | None, agents: int, episodes: int, seed: int,
             max_steps: int | None = None) -> CellWorlds:
    """A map's cell: one scenario world (``episodes`` ignored), or ``episodes`` random placements."""
    map_file = formats.map_file(map_file)  # or a shipped map by name
    scen = formats.scen_file(scen) if scen is not None else None  # or a shipped scenario by name
    count = 1 if scen is not None else episodes
    worlds = [load_world_from_files(map_file, scen, agents=agents, rng=np.random.default_rng([seed, k]))
              for k in range(count)]
    w = worlds[0]
    cell = Cell(w.dim, w.shape, round(w.density, 4), w.num_agents, max_steps or map_step_limit(w.padded()), "map",
                map_file.name)
    return CellWorlds(cell, worlds)


def dataset_cells(path: Path, limit: int | None = None, max_steps: int | None = None) -> list[CellWorlds]:
    """The first ``limit`` (None: all) worlds of a dataset, grouped into cells in order of appearance."""
    groups: dict[tuple, list[World]] = {}
    with Dataset(path) as ds:
        for i in range(len(ds) if limit is None else min(limit, len(ds))):
            w = ds.world(i)
            groups.setdefault((w.dim, w.shape, w.num_agents, round(w.density, 2)), []).append(w)
    cells = []
    for (dim, shape, agents, _), worlds in groups.items():
        density = round(float(np.mean([w.density for w in worlds])), 4)
        cell = Cell(dim, shape, density, agents, max_steps or step_limit(shape), "dataset", path.name)
        cells.append(CellWorlds(cell, worlds))
    return cells
