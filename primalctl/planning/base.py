"""The two interfaces every policy implements, each capability a member with its default (docs/evaluation.md).

A ``RankingPolicy`` gives every agent's actions in its order of preference (the shield's and the search's input);
a ``BatchPolicy`` gives one action per agent (what the evaluation runner steps with). A policy subclasses the one it
implements (a trained network implements both) and overrides only what it has: a network's observation spec, its
recurrent memory, its need to observe. Callers read the members; none asks whether a policy has them.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from primalctl.core.env import MAPFEnv
from primalctl.core.observation import ObservationSpec


class RankingPolicy(Protocol):
    """Preferences for a whole team per call: (N, A) actions per agent, most preferred first.

    ``observation``: the spec the policy needs its environment to observe with (None: any; a trained network: its
    own). ``observes``: False for a policy that reads only where the agents stand, so that a search skips building
    observations for it. ``memory``/``recall``: the recurrent state a search keeps per configuration (None: none);
    ``remember``: that state advanced without ranking, for a configuration whose state the search did not keep;
    ``memory_bytes``: what one such state holds.
    """

    name: str
    observation: ObservationSpec | None = None
    observes: bool = True

    def reset(self, env: MAPFEnv) -> None:
        """Start a new episode on ``env`` (already reset on its world)."""

    def preferences(self, env: MAPFEnv, obs: dict | None, info: dict | None) -> np.ndarray:
        """(N, A) each agent's actions in its order of preference, given the last step's observation."""
        raise NotImplementedError

    def memory(self) -> Any:
        """The policy's recurrent state now (None: it has none)."""
        return None

    def recall(self, memory: Any) -> None:
        """Continue from a state that ``memory()`` returned (nothing to do without one)."""

    def memory_bytes(self) -> int:
        """Bytes that one ``memory()`` holds (0: none), so that a search knows what keeping it costs."""
        return 0

    def remember(self, env: MAPFEnv) -> None:
        """Advance the recurrent state as ``preferences`` would from where ``env``'s agents stand, without drawing
        from any random stream that ``preferences`` draws from (a search recomputes a configuration's memory that
        it did not keep, ``planning.lacam``). Default: ``preferences``, its ranks discarded."""
        self.preferences(env, None, None)

    def focus(self, agents: np.ndarray) -> None:
        """(N,) bool: the agents whose order the next ``preferences`` or ``remember`` call decides a move with; the
        others may be ranked as the policy last ranked them, their recurrent state kept (a network scores only the
        agents it can help: ``planning.shielded.DistanceGuided``). Default: ignored, everyone is ranked."""


class BatchPolicy(Protocol):
    """Actions for a whole team per call: (N,) int actions.

    ``replace_invalid``: whether the runner replaces the actions the observation's valid-action mask forbids by
    stays and counts them (paper 5.2); False for a policy that plans under the collision model itself (the shield,
    the expert's replay), whose "follow the agent ahead" moves that stricter mask forbids. ``observation``: as for
    ``RankingPolicy``. ``no_plan``: True once the policy has proved that no plan brings every agent home from where
    they stand (a LaCAM search that generated every reachable configuration), so that the runner ends the episode
    there instead of running on to the step limit.
    """

    name: str
    observation: ObservationSpec | None = None
    replace_invalid: bool = True
    no_plan: bool = False

    def reset(self, env: MAPFEnv) -> None:
        """Start a new episode on ``env`` (already reset on its world)."""

    def act(self, env: MAPFEnv, obs: dict, info: dict) -> np.ndarray:
        """(N,) int actions for every agent, given the observation and info of the last step."""
        raise NotImplementedError
