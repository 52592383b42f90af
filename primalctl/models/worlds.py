"""Where training episodes come from: PRIMAL's distribution or uniform worlds, or a dataset's worlds,
and the expert demonstrations for imitation (stored in the dataset, or planned online)."""

from __future__ import annotations

import numpy as np

from primalctl.core.dataset import Dataset
from primalctl.core.generators import make_way_world, primal_world, random_world
from primalctl.core.grid import action_deltas
from primalctl.core.world import World
from primalctl.errors import DatasetError
from primalctl.models.config import TrainConfig


def paths_to_actions(paths: np.ndarray) -> np.ndarray:
    """(T, N) action indices moving paths[t] to paths[t+1] (positions (T+1, N, D))."""
    delta = np.diff(paths, axis=0)  # (T, N, D)
    deltas = action_deltas(paths.shape[2])  # (A, D)
    match = (delta[:, :, None, :] == deltas[None, None]).all(axis=3)  # (T, N, A)
    if not match.any(axis=2).all():
        raise ValueError("expert paths contain a move of more than one cell")
    return match.argmax(axis=2)


class WorldSource:
    """Draws training worlds and, for imitation episodes, expert demonstrations."""

    def __init__(self, cfg: TrainConfig) -> None:
        self.cfg = cfg
        self.cells = cfg.world.cells(cfg.dim)  # grid: the combinations drawn from, fixed for the run
        self.worlds: list[World] = []
        self.solutions: dict[int, np.ndarray] = {}
        self.planners: dict[str, int] = {}  # the dataset's demonstrations by planner ("odrm", "lacam")
        self.unsolvable = 0  # worlds left out: the expert proved they have no solution
        if cfg.data:
            self._load(cfg.data)

    def _load(self, path: str) -> None:
        with Dataset(path) as ds:
            for rec in ds:
                if rec.world.dim != self.cfg.dim:
                    continue
                if ds.solution_status(rec.index) == "no_solution":  # no plan exists: nothing to learn there
                    self.unsolvable += 1
                    continue
                sol = ds.solution(rec.index)
                if sol is not None and sol.paths is not None:
                    self.solutions[len(self.worlds)] = sol.paths
                    planner = str(sol.attrs.get("planner", "odrm"))  # written before the fallback: ODrM*'s
                    self.planners[planner] = self.planners.get(planner, 0) + 1
                self.worlds.append(rec.world)
        if not self.worlds and self.unsolvable:
            raise DatasetError(f"every {self.cfg.dim}D world in {path} has no solution (solve-expert proved it); "
                               f"add solvable ones with `primalctl gen-maps --dim {self.cfg.dim} --out {path}`")
        if not self.worlds:
            raise DatasetError(f"{path} holds no {self.cfg.dim}D worlds; generate some with "
                               f"`primalctl gen-maps --dim {self.cfg.dim} --out {path}`")

    def world(self, rng: np.random.Generator) -> World:
        if self.worlds:
            return self.worlds[int(rng.integers(len(self.worlds)))]
        w = self.cfg.world
        if w.distribution == "primal":
            return primal_world(rng, self.cfg.dim, w.agents)
        if w.distribution == "grid":
            size, density, team = self.cells[int(rng.integers(len(self.cells)))]
        else:
            size, density, team = w.size, w.density, w.agents
        if w.on_goal:
            home = int(np.floor(w.on_goal * team + rng.random()))  # mean on_goal * team
            return make_way_world(rng, self.cfg.dim, size, density, team, home)
        return random_world(rng, self.cfg.dim, size, density, team)

    def demonstration(self, rng: np.random.Generator) -> tuple[World, np.ndarray] | None:
        """A world with expert paths, or None when the expert could not solve one in time."""
        if self.worlds:
            if not self.solutions:
                return None
            keys = sorted(self.solutions)
            k = keys[int(rng.integers(len(keys)))]
            return self.worlds[k], self.solutions[k]
        from primalctl.expert import solve

        world = self.world(rng)
        sol = solve(world.obstacles, world.starts, world.goals, inflation=self.cfg.expert_inflation,
                    time_limit=self.cfg.expert_time_limit)
        return (world, sol.paths) if sol.solved else None
