"""The collision model (docs/collision-model.md), written once in the native core and driven from here.

``Occupancy`` holds where every agent stands as a map over the padded grid and applies a joint move under one
of three rules: simultaneous moves (``block_both``, the model's own; ``priority``), or PRIMAL's test protocol,
one agent at a time in index order (``sequential``). A refused move leaves the agent in place and counts as a
collision. The environment and the expert's tests go through this class; the path validator (core.paths) judges
plans from positions alone, as an independent check of it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from primalctl import _native
from primalctl.core.grid import PaddedGrid

COLLISION_SYSTEMS = ("block_both", "priority", "sequential")  # the native core's Rule, in its order


@dataclass
class MoveResult:
    """Per-agent outcome of one joint move (arrays are reused by the next call)."""

    collided: np.ndarray  # uint8 (N,): the agent tried to move and was refused
    moved: np.ndarray  # uint8 (N,): the agent changed cell
    refused: int  # number of agents refused by other agents (not counting walls)
    rounds: int  # rounds the fixed point took


class Occupancy:
    """Agents' cells on a padded grid, with the map cell -> agent + 1 kept in step."""

    def __init__(self, grid: PaddedGrid, cells: np.ndarray, collision_system: str = "block_both") -> None:
        """``collision_system``: ``block_both`` (the model's rule 2: every mover claiming a cell is refused),
        ``priority`` (of the movers claiming a cell nobody stays on, the lowest-index one takes it) or
        ``sequential`` (PRIMAL's test: each agent in index order moves unless its target is blocked or held now,
        after the moves of the agents before it)."""
        if collision_system not in COLLISION_SYSTEMS:
            raise ValueError(f"collision_system: {collision_system!r} is not one of {', '.join(COLLISION_SYSTEMS)}")
        self.grid = grid
        self.rule = COLLISION_SYSTEMS.index(collision_system)
        self.cells = np.array(cells, dtype=np.int64)
        self.occ = grid.new_cell_map()
        self._scratch = grid.new_cell_map()
        n = len(self.cells)
        self.occ.ravel()[self.cells] = np.arange(1, n + 1, dtype=np.int32)
        self._collided = np.zeros(n, dtype=np.uint8)
        self._moved = np.zeros(n, dtype=np.uint8)

    @property
    def num_agents(self) -> int:
        return len(self.cells)

    def positions(self) -> np.ndarray:
        return self.grid.positions(self.cells)

    def place(self, cells: np.ndarray) -> None:
        """Put every agent on the given flat padded cells (distinct free cells; a search's configuration)."""
        cells = np.asarray(cells, dtype=np.int64)
        self.occ.ravel()[self.cells] = 0
        self.cells[:] = cells
        self.occ.ravel()[self.cells] = np.arange(1, len(cells) + 1, dtype=np.int32)

    def apply_actions(self, actions: np.ndarray) -> MoveResult:
        """Move every agent by its action (0 stay, 2a+1 / 2a+2 = +1 / -1 along axis a)."""
        actions = np.ascontiguousarray(actions, dtype=np.int64)
        refused, rounds = _native.resolve_actions(
            self.grid.blocked, self.grid.pad, self.occ, self._scratch, self.cells, actions,
            self._collided, self._moved, self.rule,
        )
        return MoveResult(self._collided, self._moved, refused, rounds)

    def apply_targets(self, targets: np.ndarray) -> MoveResult:
        """Move every agent towards a target cell (flat padded index); targets must be neighbours or stays."""
        targets = np.ascontiguousarray(targets, dtype=np.int64)
        refused, rounds = _native.resolve_targets(
            self.grid.blocked, self.grid.pad, self.occ, self._scratch, self.cells, targets,
            self._collided, self._moved, self.rule,
        )
        return MoveResult(self._collided, self._moved, refused, rounds)
