"""From grid paths to drone flights in AirSim: the transform, the export folder, and lock-step flying."""

from primalctl.airsim.errors import ClientNotInstalled, ExportError, FlightError, SimulatorUnreachable
from primalctl.airsim.export import ExportResult, export_airsim
from primalctl.airsim.plan import DronePlan, FlightPlan, build_plan, plan_from_dict, plan_to_dict
from primalctl.airsim.transform import GridFrame, to_local, to_world

__all__ = [
    "ClientNotInstalled",
    "DronePlan",
    "ExportError",
    "ExportResult",
    "FlightError",
    "FlightPlan",
    "GridFrame",
    "SimulatorUnreachable",
    "build_plan",
    "export_airsim",
    "plan_from_dict",
    "plan_to_dict",
    "to_local",
    "to_world",
]
