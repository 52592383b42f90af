"""Which worlds ``primalctl eval`` evaluates: generated, a dataset's, a MovingAI map's, or PRIMAL's suite.

``build_cells`` checks the options, picks a world fit for the team when no --size is given
(``cells.fit_world``) and returns the cells plus a one-line note saying what it chose, if anything.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from primalctl.core.generators import check_density
from primalctl.evaluation.cells import FIT_FILL, CellWorlds, dataset_cells, fit_world, generated_cell, map_cell
from primalctl.evaluation.errors import EvaluationError
from primalctl.evaluation.suite import SUITES, primal_suite

DEFAULT_EPISODES = 10
DEFAULT_DENSITY = 0.1  # with --size (the environment's default)


@dataclass(frozen=True)
class WorldRequest:
    dim: int | None = None  # None: 2 for generated worlds and the suite; --data/--map worlds have their own
    size: int | None = None
    density: float | None = None
    agents: int | None = None
    episodes: int | None = None
    seed: int = 0
    max_steps: int | None = None
    data: Path | None = None
    map: Path | None = None
    scen: Path | None = None
    suite: str | None = None
    suite_max_size: int | None = None
    suite_max_agents: int | None = None

    def check(self) -> WorldRequest:
        chosen = [name for name, v in (("--data", self.data), ("--map", self.map), ("--suite", self.suite)) if v]
        if len(chosen) > 1:
            raise EvaluationError(f"{' and '.join(chosen)} exclude each other: give one source of worlds")
        if self.scen is not None and self.map is None:
            raise EvaluationError("--scen needs its --map FILE.map")
        if self.dim is not None and self.dim not in (2, 3):
            raise EvaluationError(f"--dim {self.dim} is not supported: use 2 or 3")
        for name, value in (("--size", self.size), ("--agents", self.agents), ("--episodes", self.episodes),
                            ("--max-steps", self.max_steps)):
            if value is not None and value < 1:
                raise EvaluationError(f"{name} {value} must be at least 1")
        if self.density is not None:
            check_density(self.density)
        return self

    @property
    def world_dim(self) -> int:
        """The dimension of generated worlds."""
        return 2 if self.dim is None else self.dim


def _generated(req: WorldRequest) -> tuple[list[CellWorlds], str | None]:
    if req.agents is None:
        raise EvaluationError("give --agents N (or --data DATASET.h5, --map FILE.map, --suite primal)")
    note = None
    dim, size, density = req.world_dim, req.size, req.density
    if size is None:
        size, fit_density = fit_world(dim, req.agents)
        density = fit_density if density is None else density
        shape = "x".join([str(size)] * dim)
        note = (f"world chosen for {req.agents} agents: {dim}D {shape}, density {density} (agents fill at most "
                f"1/{round(1 / FIT_FILL)} of the cells, like PRIMAL's largest test); set --size/--density to choose")
    density = DEFAULT_DENSITY if density is None else density
    episodes = req.episodes or DEFAULT_EPISODES
    return [generated_cell(dim, size, density, req.agents, episodes, req.seed, req.max_steps)], note


def _suite(req: WorldRequest) -> list[CellWorlds]:
    if req.suite not in SUITES:
        raise EvaluationError(f"--suite {req.suite!r} is not one of {', '.join(SUITES)}")
    if req.size is not None or req.agents is not None or req.density is not None:
        raise EvaluationError("--suite primal sets sizes, densities and teams itself; "
                              "cut it down with --suite-max-size and --suite-max-agents")
    dim = req.world_dim
    cells = primal_suite(dim, req.suite_max_size, req.suite_max_agents)
    if not cells:
        raise EvaluationError("--suite-max-size/--suite-max-agents leave no cell of the suite (smallest: side 10, "
                              "4 agents)")
    episodes = req.episodes or DEFAULT_EPISODES
    return [generated_cell(dim, c.size, c.density, c.agents, episodes, req.seed, req.max_steps) for c in cells]


def build_cells(req: WorldRequest) -> tuple[list[CellWorlds], str | None]:
    """The cells to evaluate and a note about a world chosen for the team (None when nothing was chosen)."""
    req.check()
    if req.data is not None:
        if req.agents is not None or req.size is not None:
            raise EvaluationError("--data takes its worlds (and teams) from the dataset; leave out --agents/--size")
        cells = dataset_cells(req.data, req.episodes, req.max_steps)
        if not cells:
            raise EvaluationError(f"dataset {req.data} holds no worlds; add some with `primalctl gen-maps`")
        return cells, None
    if req.map is not None:
        if req.agents is None:
            raise EvaluationError("--map needs --agents K (with --scen: its first K lines)")
        return [map_cell(req.map, req.scen, req.agents, req.episodes or 1, req.seed, req.max_steps)], None
    if req.suite is not None:
        return _suite(req), None
    return _generated(req)
