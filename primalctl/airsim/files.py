"""The text of the export folder: waypoints.csv rows and the folder's README."""

from __future__ import annotations

import csv
import io

from primalctl.airsim.plan import FlightPlan

_AXES = ("i", "j", "k")


def waypoints_csv(plan: FlightPlan) -> str:
    """One row per drone per timestep: cell, world NED, vehicle-local NED and scheduled time."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    cells = [f"cell_{a}" for a in _AXES[: plan.frame.dim]]
    writer.writerow(
        [
            "drone",
            "agent",
            "step",
            "time_s",
            *cells,
            "world_x",
            "world_y",
            "world_z",
            "local_x",
            "local_y",
            "local_z",
        ]
    )
    times = plan.times()
    for n, d in enumerate(plan.drones):
        for t in range(plan.num_steps):
            writer.writerow(
                [
                    d.name,
                    n,
                    t,
                    _num(times[t]),
                    *(int(c) for c in d.cells[t]),
                    *(_num(v) for v in d.world[t]),
                    *(_num(v) for v in d.local[t]),
                ]
            )
    return buf.getvalue()


def _num(value: float) -> str:
    return repr(round(float(value), 6) + 0.0)


def readme(plan: FlightPlan, settings_version: float, warnings: list[str]) -> str:
    n, steps = len(plan.drones), plan.num_steps - 1
    lines = [
        "# AirSim flight exported by primalctl",
        "",
        f"{n} drones (Drone1..Drone{n}), {steps} steps of {plan.step_duration:g} s "
        f"({plan.frame.cell_size:g} m cells at {plan.velocity:g} m/s), {plan.frame.dim}D grid {plan.dims}.",
        f"Source: {plan.source or '(in memory)'}"
        + (f", episode {plan.episode}" if plan.episode is not None else ""),
        "",
        "Files: `settings.json` (simulator settings, one SimpleFlight drone per agent, spawned on the ground",
        "below its start cell), `waypoints.json` / `waypoints.csv` (per drone and timestep: cell, world NED,",
        "vehicle-local NED = world - spawn, scheduled time). Coordinates: see docs/coordinates.md.",
        "",
        "## Fly it",
        "",
        f"1. Copy `settings.json` (SettingsVersion {settings_version:g}) to",
        "   `~/Documents/AirSim/settings.json` (Windows: `Documents\\AirSim\\settings.json`); Cosys-AirSim",
        "   reads the same place and SettingsVersion 2.0 (export with `--settings-version 2.0`). Or start",
        "   the simulator with `-settings=/absolute/path/to/settings.json`.",
        "2. Start the simulator (an Unreal environment with the AirSim or Cosys-AirSim plugin, e.g.",
        "   Blocks) and wait until the drones are on the ground.",
        "3. Fly: `primalctl export-airsim ... --fly --host 127.0.0.1 --port 41451` (needs",
        '   `pip install "primalctl[airsim]"`); add `--dry-run` to print the plan without connecting.',
    ]
    if warnings:
        lines += ["", "## Warnings", ""] + [f"- {w}" for w in warnings]
    return "\n".join(lines) + "\n"
