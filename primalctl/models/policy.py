"""Trained networks as team policies for evaluation: batched inference for every agent at once.

``load_policy`` loads a ``train`` checkpoint, or the shipped model for the requested dimension and
pred_step; ``ModelPolicy`` follows the evaluation's BatchPolicy protocol (reset(env), act(env, obs, info)).
Greedy actions by default (over all actions: an invalid choice is the evaluation's to count and replace);
``sample`` draws from the policy instead (at a ``temperature``). PRIMALc runs its prediction phase before every step.
``hold_goal`` R (not in PRIMAL; 0: off) keeps an agent that is on its goal there unless an agent not yet on
its goal stands within R cells of it (docs/evaluation.md).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from primalctl.core.env import MAPFEnv
from primalctl.core.grid import near_any
from primalctl.core.observation import ObservationSpec
from primalctl.errors import ConfigError
from primalctl.models.actor import TeamActor
from primalctl.models.checkpoint import CheckpointError, network_from, read_checkpoint
from primalctl.models.config import TrainConfig
from primalctl.models.network import PrimalNet
from primalctl.models.trainer import pick_device
from primalctl.shipped import shipped_model_path


class ModelPolicy:
    def __init__(self, net: PrimalNet, cfg: TrainConfig, device: torch.device, sample: bool = False,
                 source: str = "", seed: int = 0, bf16: bool = False, temperature: float = 1.0,
                 hold_goal: int = 0) -> None:
        if not temperature > 0:
            raise ConfigError(f"temperature {temperature} must be above 0 (1: the policy's own probabilities)")
        if hold_goal < 0:
            raise ConfigError(f"hold_goal {hold_goal} must be 0 (off) or a radius in cells")
        self.net = net.to(device).eval()
        self.cfg = cfg
        self.spec: ObservationSpec = net.spec
        self.sample = sample
        self.temperature = temperature
        self.hold_goal = hold_goal
        self.source = source
        self.actor = TeamActor(self.net, cfg.pred_step, cfg.prediction, device, seed=seed, bf16=bf16)
        self.state = None
        extra = " + heuristic channels" if self.spec.heuristic else ""
        how = "" if not sample else ", sampled" if temperature == 1.0 else f", sampled at temperature {temperature:g}"
        hold = f", holding goals within {hold_goal}" if hold_goal else ""
        self.name = ("PRIMALc" if cfg.pred_step else "PRIMAL") + extra + f" ({Path(source).name or 'model'}{how}{hold})"

    def env_kwargs(self) -> dict:
        """Keywords for MAPFEnv that match what the network was trained on."""
        return {"view_size": self.spec.view_size, "pred_steps": self.spec.pred_steps, "heuristic": self.spec.heuristic,
                "neighbour_goals": self.spec.neighbour_goals}

    def reset(self, env: MAPFEnv) -> None:
        if env.spec_obs != self.spec:
            raise ConfigError(f"the environment observes {env.spec_obs}, the network expects {self.spec}; "
                              "make the environment with policy.env_kwargs()")
        self.actor.forget(env)
        self.state = self.actor.initial_state(env.config.num_agents)

    @torch.inference_mode()
    def act(self, env: MAPFEnv, obs: dict | None = None, info: dict | None = None) -> np.ndarray:
        step = self.actor.step([env], self.state, sample=self.sample, valid_only=False, temperature=self.temperature)
        self.state = step.out.state
        actions = step.actions
        if self.hold_goal:
            actions = actions.copy()
            actions[self.held(env)] = 0
        return actions

    def held(self, env: MAPFEnv) -> np.ndarray:
        """(N,) bool: agents on their goals with no agent that is not on its goal within ``hold_goal`` cells."""
        on_goal = env.on_goal
        return on_goal & ~near_any(env.world.obstacles.shape, env.positions, ~on_goal, self.hold_goal)


def load_policy(checkpoint: Path | None, *, dim: int, pred_step: int, device: str = "auto",
                sample: bool = False, bf16: bool = False, heuristic: bool = False,
                temperature: float = 1.0, hold_goal: int = 0) -> ModelPolicy:
    """The policy of a checkpoint (checked against dim and pred_step), or the shipped model (``heuristic``:
    the one trained with heuristic channels); ``bf16`` runs the network under bfloat16 autocast (faster on
    CPUs with bf16 support and on GPUs). With a checkpoint, ``heuristic`` insists that it observes them.
    ``temperature`` scales the logits of sampled actions (``sample``); ``hold_goal``: see the module."""
    if checkpoint is None:
        path = shipped_model_path(dim, pred_step, heuristic)
        if not path.is_file():
            shipped = sorted(p.stem for p in path.parent.glob("*.pt")) if path.parent.is_dir() else []
            with_h = " with heuristic channels" if heuristic else ""
            raise CheckpointError(f"primalctl ships no model for {dim}D with pred_step {pred_step}{with_h} (shipped: "
                                  f"{', '.join(shipped) or 'none yet'}); train one and pass --checkpoint "
                                  "RUN/checkpoint.pt")
    else:
        path = Path(checkpoint)
    payload = read_checkpoint(path)
    net, cfg = network_from(payload, dim=dim, pred_step=pred_step, what=str(path))
    if heuristic and not net.spec.heuristic:
        raise CheckpointError(f"{path} was trained without heuristic channels (world.heuristic); "
                              "drop --heuristic, or give a checkpoint trained with them")
    return ModelPolicy(net, cfg, pick_device(device), sample=sample, source=str(path), bf16=bf16,
                       temperature=temperature, hold_goal=hold_goal)
