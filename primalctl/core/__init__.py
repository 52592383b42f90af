"""Worlds, map formats, the collision model, the MAPF environment, datasets and path checks."""

from primalctl.core.registration import ENV_ID, register_envs

register_envs()

__all__ = ["ENV_ID", "register_envs"]
