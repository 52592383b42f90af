"""A PettingZoo ``ParallelEnv`` view of the MAPF environment: one PettingZoo agent per PRIMAL agent.

Requires the optional dependency ``pettingzoo`` (``pip install "primalctl[pettingzoo]"``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from primalctl.core.env import MAPFEnv


class MAPFParallelEnv(ParallelEnv):
    """Agents ``agent_0`` .. ``agent_{N-1}``; observations are each agent's view and goal vector."""

    metadata = {"name": "primalctl_mapf_v0", "render_modes": ["ansi", "rgb_array"], "is_parallelizable": True}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        self._env = MAPFEnv(render_mode=render_mode, copy_obs=True, **kwargs)
        self.render_mode = render_mode
        n = self._env.config.num_agents
        self.possible_agents = [f"agent_{i}" for i in range(n)]
        self.agents: list[str] = []
        full = self._env.observation_space
        view, goal = full["view"], full["goal"]
        self._obs_space = spaces.Dict({
            "view": spaces.Box(0, 1, view.shape[1:], dtype=np.uint8),
            "goal": spaces.Box(goal.low[0], goal.high[0], dtype=np.float32),
        })
        self._act_space = spaces.Discrete(self._env.spec_obs.num_actions)

    def observation_space(self, agent: str) -> spaces.Space:
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Space:
        return self._act_space

    def _split(self, obs: dict) -> dict[str, dict[str, np.ndarray]]:
        return {a: {"view": obs["view"][i], "goal": obs["goal"][i]} for i, a in enumerate(self.possible_agents)}

    def _infos(self, info: dict) -> dict[str, dict[str, Any]]:
        return {a: {"valid_actions": info["valid_actions"][i], "on_goal": bool(info["on_goal"][i])}
                for i, a in enumerate(self.possible_agents)}

    def reset(self, seed: int | None = None, options: dict | None = None):
        obs, info = self._env.reset(seed=seed, options=options)
        self.agents = self.possible_agents[:]
        return self._split(obs), self._infos(info)

    def step(self, actions: dict[str, int]):
        joint = np.array([int(actions.get(a, 0)) for a in self.possible_agents], dtype=np.int64)
        obs, _, terminated, truncated, info = self._env.step(joint)
        names = self.possible_agents
        rewards = {a: float(info["rewards"][i]) for i, a in enumerate(names)}
        terms = {a: terminated for a in names}
        truncs = {a: truncated for a in names}
        observations, infos = self._split(obs), self._infos(info)
        if terminated or truncated:
            self.agents = []
        return observations, rewards, terms, truncs, infos

    def render(self):
        return self._env.render()

    def close(self) -> None:
        self._env.close()
