"""The small exception family of primalctl.

Library code raises these; only ``primalctl.commands`` catches them, prints the one-line message and
exits non-zero. Every message names the bad value and, where there is one, the fix.
"""

from __future__ import annotations


class PrimalError(Exception):
    """Base class of every error primalctl raises on purpose."""


class ConfigError(PrimalError, ValueError):
    """A configuration value (YAML key, option, keyword argument) is invalid."""


class WorldError(PrimalError, ValueError):
    """A world is inconsistent: agents out of bounds, on obstacles, duplicated, or goals unreachable."""


class MapFormatError(PrimalError, ValueError):
    """A map or scenario file cannot be read."""


class DatasetError(PrimalError):
    """An HDF5 dataset is missing, of another schema, or lacks what the command needs."""


class NoSolutionError(PrimalError):
    """The expert proved that an instance has no solution."""


class PlannerTimeout(PrimalError):
    """The expert ran out of time (or memory) before finding a solution."""
