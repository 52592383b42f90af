"""Errors of the AirSim export and flight; every message is one line that names the fix."""

from __future__ import annotations

from primalctl.errors import PrimalError


class ExportError(PrimalError, ValueError):
    """Paths or export options cannot be turned into AirSim files (collision, illegal move, bad folder)."""


class FlightError(PrimalError):
    """Flying a plan in a running simulator failed (a drone did not arrive, the connection was lost)."""


class SimulatorUnreachable(FlightError):
    """No simulator answered at the given host and port within the connect timeout."""


class ClientNotInstalled(FlightError):
    """The optional AirSim client (cosysairsim) is not installed."""
