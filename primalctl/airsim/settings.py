"""settings.json for AirSim (SettingsVersion 1.2) and Cosys-AirSim (2.0): one SimpleFlight per drone.

Vehicle X/Y/Z are NED metres relative to the PlayerStart; every drone spawns on the ground below its start
cell. Only keys documented by both simulators are written (SettingsVersion, SimMode, ClockSpeed, Vehicles
with VehicleType, X, Y, Z, Yaw).
"""

from __future__ import annotations

from primalctl.airsim.errors import ExportError
from primalctl.airsim.plan import FlightPlan

SETTINGS_VERSIONS = (1.2, 2.0)


def settings_dict(plan: FlightPlan, version: float = 1.2) -> dict:
    if float(version) not in SETTINGS_VERSIONS:
        raise ExportError(
            f"settings version {version} is not supported; use 1.2 (AirSim) or 2.0 (Cosys-AirSim)"
        )
    vehicles = {
        d.name: {
            "VehicleType": "SimpleFlight",
            "X": _metres(d.spawn[0]),
            "Y": _metres(d.spawn[1]),
            "Z": _metres(d.spawn[2]),
            "Yaw": 0.0,
        }
        for d in plan.drones
    }
    return {
        "SettingsVersion": float(version),
        "SimMode": "Multirotor",
        "ClockSpeed": 1.0,
        "Vehicles": vehicles,
    }


def _metres(value: float) -> float:
    """Plain float, without -0.0 and float noise (settings files are read by people too)."""
    return round(float(value), 6) + 0.0
