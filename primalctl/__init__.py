"""primalctl: PRIMAL, 3D PRIMAL and PRIMALc for multi-agent pathfinding."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("primalctl")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"

from primalctl.core.registration import ENV_ID, register_envs  # noqa: E402 (after the version)

register_envs()  # gymnasium.make("primalctl/MAPF-v0") works after `import primalctl`

__all__ = ["ENV_ID", "__version__"]
