"""Batches of worlds for a dataset: what ``primalctl gen-maps`` does, as a library.

World k of a run with seed s is drawn from ``numpy.random.default_rng([s, k])``, so the same seed gives
the same worlds whatever the count, and any single world can be regenerated on its own.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Literal

import numpy as np

from primalctl import __version__
from primalctl.config import to_dict
from primalctl.core.dataset import DatasetWriter
from primalctl.core.generators import primal_world, random_world, world_on_map, world_problems
from primalctl.core.world import World
from primalctl.errors import ConfigError


@dataclass(frozen=True)
class GenSpec:
    """What worlds to make: random (uniform or PRIMAL's distribution) or agents on a given map."""

    dim: int = 2
    size: int = 32
    density: float = 0.2
    distribution: Literal["uniform", "primal"] = "uniform"
    agents: int = 16
    map_path: str | None = None
    scen_path: str | None = None

    def _check(self) -> list[str]:
        problems = world_problems(self.dim, self.size, self.density, min_size=2)
        if self.agents < 1:
            problems.append(f"agents: {self.agents} must be at least 1")
        if self.scen_path and not self.map_path:
            problems.append("a scenario (--scen) needs its map (--map)")
        return problems


@dataclass(frozen=True)
class GenSummary:
    path: Path
    first_index: int
    count: int
    total_worlds: int
    agents: int
    mean_density: float
    dims: int


def _map_source(spec: GenSpec) -> Callable[[np.random.Generator, int], World]:
    from primalctl.core import formats

    path = formats.map_file(spec.map_path or "")  # a file, or a shipped map by name, e.g. "warehouse-48x32"
    obstacles = formats.read_obstacles(path)
    name = path.stem
    if spec.scen_path:
        starts, goals = formats.read_scen(spec.scen_path, obstacles, spec.agents)
        scen_world = World(obstacles, starts, goals, name=name).validate()
        return lambda rng, k: scen_world
    return lambda rng, k: world_on_map(rng, obstacles, spec.agents, name=name)


def world_source(spec: GenSpec) -> Callable[[np.random.Generator, int], World]:
    """A function (rng, index) -> World for this spec."""
    if spec.map_path:
        return _map_source(spec)
    if spec.distribution == "primal":
        return lambda rng, k: primal_world(rng, spec.dim, spec.agents)
    return lambda rng, k: random_world(rng, spec.dim, spec.size, spec.density, spec.agents)


def iter_worlds(spec: GenSpec, count: int, seed: int) -> Iterator[World]:
    make = world_source(spec)
    for k in range(count):
        yield make(np.random.default_rng([seed, k]), k)


def write_worlds(spec: GenSpec, count: int, seed: int, out: str | Path,
                 progress: Callable[[int], None] | None = None) -> GenSummary:
    """Generate ``count`` worlds and append them to the dataset ``out`` (created if missing)."""
    if count < 1:
        raise ConfigError(f"count {count} must be at least 1")
    if spec.scen_path and count != 1:
        raise ConfigError(f"a scenario defines one world, but --count is {count}; use --count 1 with --scen")
    if seed < 0:
        raise ConfigError(f"seed {seed} must be 0 or more")
    source = world_source(spec)  # read maps before creating any output
    densities, dims = [], spec.dim
    with DatasetWriter(out) as writer:
        run = writer.add_run({"config": to_dict(spec), "seed": seed, "count": count, "first_index": len(writer),
                              "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                              "primalctl_version": __version__, "command": "gen-maps"})
        first = len(writer)
        for k in range(count):
            world = source(np.random.default_rng([seed, k]), k).validate()
            writer.add_world(world, {"seed": [seed, k], "run": run, "source": spec.map_path or spec.distribution})
            densities.append(world.density)
            dims = world.dim
            if progress:
                progress(k + 1)
        total = len(writer)
    return GenSummary(Path(out), first, count, total, spec.agents, float(np.mean(densities)), dims)
