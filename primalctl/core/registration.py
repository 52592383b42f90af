"""Registers ``primalctl/MAPF-v0`` with gymnasium (also run through the gymnasium.envs entry point)."""

from __future__ import annotations

ENV_ID = "primalctl/MAPF-v0"


def register_envs() -> None:
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="primalctl.core.env:MAPFEnv", disable_env_checker=False)
