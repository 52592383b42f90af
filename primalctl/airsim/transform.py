"""The one grid-to-AirSim transform: a 4x4 homogeneous matrix from grid cells to world NED metres.

A cell (i, j[, k]) maps to the *centre* of its cube in AirSim's world NED frame (x north, y east, z down,
metres, origin at the PlayerStart): north = s*(i + 1/2) + o_n, east = s*(j + 1/2) + o_e, and grid up (+k)
becomes negative z, down = o_d - s*(k + 1/2). ``origin`` is the NED point of the grid's floor corner (the
outer corner of cell (0, 0[, 0])); the grid floor is the ground. 2D cells are flown at ``altitude`` metres
above the ground (down = o_d - altitude). AirSim's multirotor API takes each vehicle's positions relative to
its own spawn point: local = world - spawn (see ``to_local``). The derivation is in docs/coordinates.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from primalctl.airsim.errors import ExportError


@dataclass(frozen=True)
class GridFrame:
    """Where a 2D or 3D grid lies in AirSim's world NED frame."""

    dim: int
    cell_size: float = 2.0
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    altitude: float = 2.0  # 2D only: metres above the ground

    def __post_init__(self) -> None:
        if self.dim not in (2, 3):
            raise ExportError(f"grid dimension must be 2 or 3, got {self.dim}")
        if not self.cell_size > 0:
            raise ExportError(f"cell size must be positive metres, got {self.cell_size}")
        if len(self.origin) != 3:
            raise ExportError(f"origin must be three NED metres (north, east, down), got {self.origin}")
        if self.dim == 2 and not self.altitude > 0:
            raise ExportError(f"2D paths need a positive flight altitude in metres, got {self.altitude}")
        object.__setattr__(self, "origin", tuple(float(v) for v in self.origin))

    @property
    def matrix(self) -> np.ndarray:
        """4x4 homogeneous matrix: NED = M @ (i, j, k, 1); 2D cells use k = 0."""
        s = float(self.cell_size)
        o_n, o_e, o_d = self.origin
        down = o_d - (s / 2 if self.dim == 3 else self.altitude)
        return np.array(
            [
                [s, 0.0, 0.0, o_n + s / 2],
                [0.0, s, 0.0, o_e + s / 2],
                [0.0, 0.0, -s, down],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )

    def to_ned(self, cells: np.ndarray) -> np.ndarray:
        """Cells (..., dim) to world NED metres (..., 3), at cell centres."""
        cells = np.asarray(cells, dtype=np.float64)
        if cells.shape[-1] != self.dim:
            raise ExportError(f"cells have {cells.shape[-1]} coordinates, this frame is {self.dim}D")
        return _apply(self.matrix, _lift(cells))

    def from_ned(self, ned: np.ndarray) -> np.ndarray:
        """Inverse of ``to_ned``: world NED metres (..., 3) to fractional cells (..., dim)."""
        grid = _apply(np.linalg.inv(self.matrix), np.asarray(ned, dtype=np.float64))
        return grid[..., : self.dim]

    def to_cell(self, ned: np.ndarray) -> np.ndarray:
        """The cell (int64) whose centre is nearest to each NED point."""
        return np.rint(self.from_ned(ned)).astype(np.int64)

    def ground(self, cells: np.ndarray) -> np.ndarray:
        """The ground point below each cell's centre (where a drone starting there spawns)."""
        ned = self.to_ned(cells)
        ned[..., 2] = self.origin[2]
        return ned


def _lift(cells: np.ndarray) -> np.ndarray:
    """(..., 2) or (..., 3) grid coordinates to (..., 3), with k = 0 for 2D."""
    if cells.shape[-1] == 3:
        return cells
    return np.concatenate([cells, np.zeros(cells.shape[:-1] + (1,))], axis=-1)


def _apply(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a 4x4 homogeneous matrix to (..., 3) points."""
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def to_local(world_ned: np.ndarray, spawn_ned: np.ndarray) -> np.ndarray:
    """World NED to a vehicle's own frame (what moveToPosition takes): local = world - spawn."""
    return np.asarray(world_ned, dtype=np.float64) - np.asarray(spawn_ned, dtype=np.float64)


def to_world(local_ned: np.ndarray, spawn_ned: np.ndarray) -> np.ndarray:
    """A vehicle-local NED point back to world NED: world = local + spawn."""
    return np.asarray(local_ned, dtype=np.float64) + np.asarray(spawn_ned, dtype=np.float64)
