"""Acting with the network for whole teams at once: PRIMALc prediction phase, then one real forward.

One forward pass per prediction step plus one for the real step, over every agent of every environment
given (no Python loop over agents), on any torch device.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from primalctl.core.env import MAPFEnv
from primalctl.core.observation import Observer
from primalctl.models.network import NetOutput, PrimalNet
from primalctl.models.prediction import predict_cells, select_actions, to_tensors

State = tuple[torch.Tensor, torch.Tensor]


@dataclass
class Step:
    """What the actor saw and chose for the teams of one step (arrays concatenated over environments)."""

    view: np.ndarray  # uint8 (B, C, V..): the full observation, prediction maps included
    goal: np.ndarray  # float32 (B, D+1)
    valid: np.ndarray  # bool (B, A)
    actions: np.ndarray  # int64 (B,)
    out: NetOutput  # network outputs (detached) and the new recurrent state


class FeatureCache:
    """The features (``PrimalNet.features``, everything before the LSTM) of each agent's last observation, so that
    a forward pass encodes only the agents whose view or goal vector changed since the last one. Exact, since the
    features are a function of those two alone (up to float rounding between batch sizes), and most of the work at
    scale: with 1000 agents on 160x160 the views of about 40% of the agents are unchanged in an average step, most
    of them home and out of sight of every moving agent (docs/benchmarks.md)."""

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        self.view: np.ndarray | None = None
        self.goal: np.ndarray | None = None
        self.features: torch.Tensor | None = None
        self._borrowed = False  # view and goal are the caller's arrays (copied before writing rows into them)
        self.encoded = 0  # agents encoded, and agents asked for, since the last clear()
        self.asked = 0

    def __call__(self, net: PrimalNet, view: np.ndarray, goal: np.ndarray, device: torch.device,
                 rows: np.ndarray | None = None) -> torch.Tensor:
        """(B, hidden) features of one team's observations (view uint8 (B, C, V..), goal (B, D+1)); ``rows``
        (agent indices): the features of those agents alone, the others' cached ones left as they were."""
        n = len(view)
        fresh = self.features is None or self.view.shape != view.shape
        ask = np.arange(n) if rows is None or fresh else rows  # nothing cached yet: encode everyone
        if fresh:
            changed = ask
        elif rows is None:  # the whole team: compare in place, no copies of the views
            changed = np.flatnonzero((view.reshape(n, -1) != self.view.reshape(n, -1)).any(1)
                                     | (goal != self.goal).any(1))
        else:
            k = len(ask)
            changed = ask[(view[ask].reshape(k, -1) != self.view[ask].reshape(k, -1)).any(1)
                          | (goal[ask] != self.goal[ask]).any(1)]
        self.asked += len(ask)
        self.encoded += len(changed)
        if len(changed) == n:
            self.features = net.features(*to_tensors([view], [goal], device))
        elif len(changed):
            new = net.features(*to_tensors([view[changed]], [goal[changed]], device))
            index = torch.from_numpy(changed).to(device)
            self.features = self.features.index_copy(0, index, new.to(self.features.dtype))
        if len(ask) == n:
            self.view, self.goal, self._borrowed = view, goal, True
        elif len(changed):
            if self._borrowed:
                self.view, self.goal, self._borrowed = self.view.copy(), self.goal.copy(), False
            self.view[changed], self.goal[changed] = view[changed], goal[changed]
        if rows is None:
            return self.features
        return self.features.index_select(0, torch.from_numpy(rows).to(device))


class TeamActor:
    def __init__(self, net: PrimalNet, prediction: str = "boltzmann",
                 device: torch.device | str = "cpu", seed: int = 0, cache_features: bool = False) -> None:
        self.net = net
        # one team acting step after step (evaluation): encode only the agents whose observation changed
        self.cache = FeatureCache() if cache_features else None
        self.pred_step = net.spec.pred_steps  # the network's own observation spec says how many prediction maps
        self.greedy_prediction = prediction == "greedy"
        self.device = torch.device(device)
        self.generator = torch.Generator(device=self.device)
        self.generator.manual_seed(seed)
        self._mirrors: dict[int, Observer] = {}  # per environment: the buffers of its prediction observations

    def _mirror(self, env: MAPFEnv) -> Observer:
        key = id(env.observer)
        mirror = self._mirrors.get(key)
        if mirror is None or mirror.spec != env.spec_obs or mirror.view.shape[0] != env.config.num_agents:
            mirror = self._mirrors[key] = Observer(env.spec_obs, env.config.num_agents)
        return mirror

    def forget(self, env: MAPFEnv) -> None:
        self._mirrors.pop(id(env.observer), None)
        if self.cache is not None:
            self.cache.clear()

    def initial_state(self, agents: int) -> State:
        return self.net.initial_state(agents, self.device)

    @torch.no_grad()
    def observe(self, envs: list[MAPFEnv], state: State) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Run the prediction phase (if any) and return the full observations and valid masks."""
        if self.pred_step:
            mirrors = [self._mirror(env) for env in envs]
            future = predict_cells(self.net, envs, mirrors, state, self.pred_step, self.greedy_prediction,
                                   self.generator, self.device)
            for env, cells in zip(envs, future, strict=True):
                env.set_prediction_cells(cells)
        view = np.concatenate([env.observer.view for env in envs])
        goal = np.concatenate([env.observer.goal for env in envs])
        valid = np.concatenate([env.observer.valid for env in envs]).astype(bool)
        return view, goal, valid

    @torch.no_grad()
    def forward(self, envs: list[MAPFEnv], state: State) -> tuple[np.ndarray, np.ndarray, np.ndarray, NetOutput]:
        """Observe (prediction phase included) and run the network once: views, goals, valid masks, outputs."""
        view, goal, valid = self.observe(envs, state)
        if self.cache is not None and len(envs) == 1:
            out = self.net.step_features(self.cache(self.net, view, goal, self.device), state)
        else:
            out = self.net(*to_tensors([view], [goal], self.device), state)
        return view, goal, valid, out

    @torch.no_grad()
    def forward_rows(self, env: MAPFEnv, state: State, rows: np.ndarray) -> tuple[NetOutput, State]:
        """``forward`` for the agents ``rows`` (indices) of one team without prediction maps: their outputs, and
        the team's recurrent state with theirs advanced and every other agent's as it was."""
        if self.pred_step:
            raise ValueError("forward_rows: PRIMALc's prediction phase needs every agent's state; use forward")
        view, goal, _ = self.observe([env], state)
        if self.cache is not None:
            feats = self.cache(self.net, view, goal, self.device, rows)
        else:
            feats = self.net.features(*to_tensors([view[rows]], [goal[rows]], self.device))
        index = torch.from_numpy(rows).to(self.device)
        h, c = state
        out = self.net.step_features(feats, (h.index_select(1, index), c.index_select(1, index)))
        return out, (h.index_copy(1, index, out.state[0]), c.index_copy(1, index, out.state[1]))

    @torch.no_grad()
    def step(self, envs: list[MAPFEnv], state: State, *, sample: bool, valid_only: bool,
             temperature: float = 1.0) -> Step:
        """Observe and choose actions: sampled (at ``temperature``) or greedy, among valid actions or over all."""
        view, goal, valid, out = self.forward(envs, state)
        logits = out.logits.float()
        mask = torch.from_numpy(valid).to(self.device) if valid_only else torch.ones_like(logits, dtype=torch.bool)
        actions = select_actions(logits, mask, greedy=not sample, generator=self.generator, temperature=temperature)
        return Step(view, goal, valid, actions.cpu().numpy(), out)
