"""A flight plan: validated grid paths turned into per-drone world and vehicle-local NED waypoints.

Drone n (1-based names Drone1..DroneN) is agent n-1; it spawns on the ground below its start cell, and at
timestep t it is scheduled at t * step_duration seconds (step duration = cell size / velocity).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from primalctl.airsim.errors import ExportError
from primalctl.airsim.transform import GridFrame, to_local


@dataclass(frozen=True)
class DronePlan:
    """One drone: its name, spawn (world NED), and per timestep its cell, world and local NED points."""

    name: str
    spawn: np.ndarray  # (3,)
    cells: np.ndarray  # (T+1, dim) int64
    world: np.ndarray  # (T+1, 3)
    local: np.ndarray  # (T+1, 3)

    def moves_at(self, step: int) -> bool:
        """Whether the drone changes cell between step-1 and step (step 0 is the climb to the start)."""
        return step == 0 or not np.array_equal(self.cells[step], self.cells[step - 1])


@dataclass(frozen=True)
class FlightPlan:
    frame: GridFrame
    velocity: float
    drones: tuple[DronePlan, ...]
    dims: tuple[int, ...]
    source: str = ""
    episode: int | None = None

    @property
    def step_duration(self) -> float:
        return self.frame.cell_size / self.velocity

    @property
    def num_steps(self) -> int:
        """Number of timesteps including t = 0 (T + 1)."""
        return int(self.drones[0].cells.shape[0]) if self.drones else 0

    def times(self) -> np.ndarray:
        return np.arange(self.num_steps) * self.step_duration


def drone_name(agent: int) -> str:
    return f"Drone{agent + 1}"


def build_plan(
    paths: np.ndarray,
    frame: GridFrame,
    *,
    velocity: float,
    dims: tuple[int, ...],
    source: str = "",
    episode: int | None = None,
) -> FlightPlan:
    """Waypoints for paths (T+1, N, dim) that the caller has already validated."""
    if not velocity > 0:
        raise ExportError(f"velocity must be positive m/s, got {velocity}")
    paths = np.asarray(paths, dtype=np.int64)
    world = frame.to_ned(paths)  # (T+1, N, 3)
    spawns = frame.ground(paths[0])  # (N, 3)
    drones = tuple(
        DronePlan(drone_name(n), spawns[n], paths[:, n], world[:, n], to_local(world[:, n], spawns[n]))
        for n in range(paths.shape[1])
    )
    return FlightPlan(frame, float(velocity), drones, tuple(int(d) for d in dims), source, episode)


def plan_to_dict(plan: FlightPlan) -> dict:
    """The JSON document of waypoints.json: metadata and, per drone, one record per timestep."""
    times = plan.times()
    return {
        "format": "primalctl-airsim-waypoints",
        "version": 1,
        "frame": "AirSim world NED metres (x north, y east, z down), origin at the PlayerStart",
        "local_frame": "vehicle-local NED = world NED - spawn (what moveToPositionAsync takes)",
        "cell_anchor": "centre",
        "dims": list(plan.dims),
        "dim": plan.frame.dim,
        "cell_size": plan.frame.cell_size,
        "origin": list(plan.frame.origin),
        "altitude": plan.frame.altitude if plan.frame.dim == 2 else None,
        "transform": plan.frame.matrix.tolist(),
        "velocity": plan.velocity,
        "step_duration": plan.step_duration,
        "num_steps": plan.num_steps,
        "source": plan.source,
        "episode": plan.episode,
        "drones": [
            {
                "name": d.name,
                "agent": n,
                "spawn": d.spawn.tolist(),
                "waypoints": [
                    {
                        "step": t,
                        "time": float(times[t]),
                        "cell": d.cells[t].tolist(),
                        "world": d.world[t].tolist(),
                        "local": d.local[t].tolist(),
                    }
                    for t in range(plan.num_steps)
                ],
            }
            for n, d in enumerate(plan.drones)
        ],
    }


def plan_from_dict(doc: dict) -> FlightPlan:
    """Read back a waypoints.json document (to fly an exported folder later)."""
    if doc.get("format") != "primalctl-airsim-waypoints":
        raise ExportError("not a primalctl waypoints.json (format key missing); export the paths again")
    frame = GridFrame(
        int(doc["dim"]), float(doc["cell_size"]), tuple(doc["origin"]), doc.get("altitude") or 2.0
    )
    drones = []
    for d in doc["drones"]:
        wps = d["waypoints"]
        drones.append(
            DronePlan(
                d["name"],
                np.asarray(d["spawn"], dtype=np.float64),
                np.asarray([w["cell"] for w in wps], dtype=np.int64),
                np.asarray([w["world"] for w in wps], dtype=np.float64),
                np.asarray([w["local"] for w in wps], dtype=np.float64),
            )
        )
    return FlightPlan(
        frame, float(doc["velocity"]), tuple(drones), tuple(doc["dims"]), doc["source"], doc["episode"]
    )
