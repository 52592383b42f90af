"""Refuse paths that cannot be flown as planned, and warn about what the grid cannot see.

The path validator decides collisions and illegal moves. Flying adds two physical hazards the grid does not
model: drones whose start (or goal) cells are stacked in one column share a spawn (or landing) spot, and a
3D drone climbs from the ground to its start cell through the cells below it.
"""

from __future__ import annotations

import numpy as np

from primalctl.airsim.errors import ExportError
from primalctl.airsim.plan import drone_name
from primalctl.core.paths import PathReport, validate_paths
from primalctl.core.world import World


def check_paths(world: World, paths: np.ndarray) -> PathReport:
    """Validate ``paths`` against ``world``; raise ExportError naming the first problem."""
    report = validate_paths(world, paths, require_goals=False)
    if not report.valid:
        raise ExportError(f"refusing to export: {report.problem}; fix or re-solve the paths first")
    return report


def flight_warnings(world: World, paths: np.ndarray) -> list[str]:
    """Physical hazards of flying these paths (empty for 2D worlds and most 3D ones)."""
    paths = np.asarray(paths)
    notes = []
    if not np.array_equal(paths[-1], world.goals):
        notes.append("some drones do not end on their goals (the paths stop before every agent arrived)")
    if world.dim != 3:
        return notes
    notes += _shared_columns(paths[0], "spawn on the same ground spot")
    notes += _shared_columns(paths[-1], "land on the same ground spot")
    notes += _blocked_climbs(world, paths[0])
    return notes


def _shared_columns(cells: np.ndarray, what: str) -> list[str]:
    notes = []
    _, inverse, counts = np.unique(cells[:, :2], axis=0, return_inverse=True, return_counts=True)
    for group in np.flatnonzero(counts > 1):
        agents = np.flatnonzero(inverse.reshape(-1) == group)
        names = ", ".join(drone_name(int(a)) for a in agents)
        col = tuple(int(c) for c in cells[agents[0], :2])
        notes.append(f"{names} {what} (column {col}): their start/goal cells are stacked")
    return notes


def _blocked_climbs(world: World, starts: np.ndarray) -> list[str]:
    notes = []
    for n, (i, j, k) in enumerate(starts):
        below = np.flatnonzero(world.obstacles[i, j, :k])
        if below.size:
            notes.append(
                f"{drone_name(n)} climbs through the obstacle ({i}, {j}, {int(below[0])}) to its start cell"
            )
    return notes
