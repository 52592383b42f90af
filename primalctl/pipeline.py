"""The end-to-end demonstration behind ``primalctl demo`` (and the README's first command).

Today it generates a 2D and a 3D dataset and runs one episode per world with the greedy shortest-path
baseline under the collision model; each later stage of the toolkit joins it as it lands.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from primalctl.core.baselines import ShortestPathPolicy
from primalctl.core.dataset import Dataset
from primalctl.core.episodes import run_episode
from primalctl.core.worldgen import GenSpec, write_worlds


@dataclass(frozen=True)
class DemoConfig:
    seed: int = 0
    worlds: int = 4
    size_2d: int = 16
    size_3d: int = 10
    density_2d: float = 0.2
    density_3d: float = 0.1
    agents: int = 8
    max_steps: int = 128


@dataclass
class DemoRow:
    dataset: str
    index: int
    dim: int
    shape: tuple[int, ...]
    agents: int
    success: bool
    steps: int
    on_goal: float
    collisions: int
    sum_of_costs: int


@dataclass
class DemoSummary:
    out_dir: Path
    datasets: list[Path] = field(default_factory=list)
    rows: list[DemoRow] = field(default_factory=list)


def run_demo(out_dir: Path, cfg: DemoConfig = DemoConfig(), log: Callable[[str], None] = print) -> DemoSummary:
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = DemoSummary(out_dir)
    plans = [("worlds-2d.h5", GenSpec(dim=2, size=cfg.size_2d, density=cfg.density_2d, agents=cfg.agents)),
             ("worlds-3d.h5", GenSpec(dim=3, size=cfg.size_3d, density=cfg.density_3d, agents=cfg.agents))]
    for name, spec in plans:
        path = out_dir / name
        path.unlink(missing_ok=True)  # the demo's own output: start afresh each run
        write_worlds(spec, cfg.worlds, cfg.seed, path)
        log(f"gen-maps: {cfg.worlds} {spec.dim}D worlds of side {spec.size} -> {path}")
        summary.datasets.append(path)
        with Dataset(path) as ds:
            for rec in ds:
                res = run_episode(rec.world, ShortestPathPolicy(rec.world), max_steps=cfg.max_steps)
                summary.rows.append(DemoRow(name, rec.index, rec.world.dim, rec.world.shape, rec.world.num_agents,
                                            res.success, res.steps, res.on_goal_fraction, res.collisions,
                                            res.sum_of_costs))
    return summary
