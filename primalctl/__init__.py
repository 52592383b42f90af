"""primalctl: PRIMAL, 3D PRIMAL and PRIMALc for multi-agent pathfinding."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("primalctl")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
