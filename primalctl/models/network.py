"""PRIMAL's actor-critic network (paper section 5.4, Fig. 4), in 2D or 3D, built from an ObservationSpec.

encoder (conv stack over the 4 + K view channels) + goal vector (dense) -> two dense layers with a residual
-> (layer norm, ``small`` preset) -> LSTM -> heads: policy logits (5 or 7 actions), value, blocking logit.
Valid-action predictions are the sigmoid of the policy logits (paper eq. 10). Every 2D kernel becomes its
3D counterpart in 3D.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from primalctl.core.observation import ObservationSpec
from primalctl.models.config import ModelConfig


@dataclass
class NetOutput:
    logits: torch.Tensor  # (B, A)
    value: torch.Tensor  # (B,)
    blocking: torch.Tensor  # (B,) logit
    state: tuple[torch.Tensor, torch.Tensor]


class Encoder(nn.Module):
    """3 convs, max-pool, 3 convs, max-pool, a final conv covering what is left -> `features` values."""

    def __init__(self, spec: ObservationSpec, cfg: ModelConfig) -> None:
        super().__init__()
        conv = nn.Conv2d if spec.dim == 2 else nn.Conv3d
        pool = nn.MaxPool2d if spec.dim == 2 else nn.MaxPool3d
        layers: list[nn.Module] = []
        self.centre = bool(cfg.size("centre_channel"))
        channels, side = spec.channels + int(self.centre), spec.view_size
        if self.centre:
            marker = torch.zeros((1, 1) + (spec.view_size,) * spec.dim)
            marker[(0, 0) + (spec.view_size // 2,) * spec.dim] = 1.0
            self.register_buffer("marker", marker, persistent=False)
        for width in (cfg.size("conv1"), cfg.size("conv2")):
            for _ in range(3):
                layers += [conv(channels, width, 3, padding=1), nn.ReLU()]
                channels = width
            if side >= 2:
                layers.append(pool(2))
                side //= 2
        layers += [conv(channels, cfg.size("features"), side), nn.ReLU(), nn.Flatten()]
        self.net = nn.Sequential(*layers)
        self.memory_format = torch.contiguous_format  # ``PrimalNet.for_inference`` switches it to channels last

    def forward(self, view: torch.Tensor) -> torch.Tensor:
        if self.centre:
            view = torch.cat([view, self.marker.to(view.dtype).expand(view.shape[0], *self.marker.shape[1:])], 1)
        return self.net(view.contiguous(memory_format=self.memory_format))


class PrimalNet(nn.Module):
    def __init__(self, spec: ObservationSpec, cfg: ModelConfig) -> None:
        super().__init__()
        self.spec = spec
        self.cfg = cfg.resolved()
        self.value_detached = False  # the value head reads the LSTM output without passing gradients into it
        hidden, lstm = self.cfg.size("hidden"), self.cfg.size("lstm")
        self.encoder = Encoder(spec, self.cfg)
        self.goal = nn.Sequential(nn.Linear(spec.goal_size, self.cfg.size("goal_features")), nn.ReLU())
        scale = torch.ones(spec.goal_size)
        scale[-1] = 1.0 / spec.view_size
        self.register_buffer("goal_scale", scale, persistent=False)
        joint = self.cfg.size("features") + self.cfg.size("goal_features")
        self.fc_in = nn.Linear(joint, hidden)
        self.fc1 = nn.Linear(hidden, hidden)
        self.fc2 = nn.Linear(hidden, hidden)
        self.norm = nn.LayerNorm(hidden) if self.cfg.size("layer_norm") else nn.Identity()
        self.lstm = nn.LSTM(hidden, lstm)
        self.policy = nn.Linear(lstm, spec.num_actions)
        self.value = nn.Linear(lstm, 1)
        self.block = nn.Linear(lstm, 1)

    def for_inference(self, bf16: bool = False) -> PrimalNet:
        """Evaluation mode with the convolutions in channels-last layout, which oneDNN runs faster on CPUs for
        these small channel counts (1024 agents, 2D: 125 against 203 ms per forward on one thread; logits
        differ from the default layout by float rounding, about 1e-5), and its activations computed in place;
        ``bf16``: its weights, inputs, recurrent state and outputs in bfloat16 (cast once here, not at every
        forward as autocast would). In place; returns the network (for inference only: no gradients through it)."""
        self.channels_last()
        for module in self.encoder.modules():  # in place: no new tensor per activation (1000 agents, 2D, two
            if isinstance(module, nn.ReLU):    # threads: the encoder's 238 against 137 ms; the same values)
                module.inplace = True
        if bf16:
            self.to(torch.bfloat16)
        return self.eval()

    @property
    def dtype(self) -> torch.dtype:
        """The weights' floating type (float32; bfloat16 after ``for_inference(bf16=True)``): inputs are cast to it."""
        return self.fc_in.weight.dtype

    def channels_last(self) -> PrimalNet:
        """The convolutions' weights and inputs in channels-last layout (oneDNN's faster one for these channel
        counts, in training too: a 3D 11^3 batch's forward and backward on one thread 4.1 against 5.5 ms per
        sample, 7^3 1.2 against 1.4). The same function; in place; returns the network."""
        layout = torch.channels_last if self.spec.dim == 2 else torch.channels_last_3d
        self.encoder.to(memory_format=layout)
        self.encoder.memory_format = layout
        return self

    def initial_state(self, batch: int, device: torch.device | str = "cpu") -> tuple[torch.Tensor, torch.Tensor]:
        size, dtype = self.cfg.size("lstm"), self.dtype
        return (torch.zeros(1, batch, size, device=device, dtype=dtype),
                torch.zeros(1, batch, size, device=device, dtype=dtype))

    def features(self, view: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        """Per-sample features before the LSTM: view (B, C, V..) float, goal (B, D+1).

        The goal distance enters in units of the view side, so that it is on the scale of the other inputs.
        """
        dtype = self.dtype
        goal = goal.to(dtype) * self.goal_scale
        x = torch.cat([self.encoder(view.to(dtype)), self.goal(goal)], dim=1)
        x = torch.relu(self.fc_in(x))
        return self.norm(torch.relu(self.fc2(torch.relu(self.fc1(x))) + x))

    def forward(self, view: torch.Tensor, goal: torch.Tensor,
                state: tuple[torch.Tensor, torch.Tensor]) -> NetOutput:
        """One step for a batch of agents."""
        return self.step_features(self.features(view, goal), state)

    def step_features(self, features: torch.Tensor, state: tuple[torch.Tensor, torch.Tensor]) -> NetOutput:
        """One step from ``features(view, goal)`` already computed (B, hidden): the LSTM and the heads."""
        out, state = self.lstm(features.unsqueeze(0), state)
        return self._heads(out.squeeze(0), state)

    def forward_sequence(self, view: torch.Tensor, goal: torch.Tensor, state: tuple[torch.Tensor, torch.Tensor],
                         mask: torch.Tensor | None = None) -> NetOutput:
        """T steps for B agents: view (T, B, C, V..), goal (T, B, D+1); outputs flattened to (T*B, ...).

        ``mask`` (T, B): only the real steps go through the encoder (padding after a sequence's end is
        skipped; the LSTM sees zeros there, which only affects outputs the losses ignore).
        """
        t, b = view.shape[:2]
        flat_view, flat_goal = view.flatten(0, 1), goal.flatten(0, 1)
        if mask is None:
            feats = self.features(flat_view, flat_goal)
        else:
            idx = mask.flatten().nonzero().squeeze(1)
            packed = self.features(flat_view[idx], flat_goal[idx])
            feats = packed.new_zeros(t * b, packed.shape[1]).index_copy(0, idx, packed)
        out, state = self.lstm(feats.view(t, b, -1), state)
        return self._heads(out.flatten(0, 1), state)

    def _heads(self, h: torch.Tensor, state: tuple[torch.Tensor, torch.Tensor]) -> NetOutput:
        value = self.value(h.detach() if self.value_detached else h).squeeze(-1)
        return NetOutput(self.policy(h), value, self.block(h).squeeze(-1), state)


def build_network(spec: ObservationSpec, cfg: ModelConfig) -> PrimalNet:
    return PrimalNet(spec, cfg)


def count_parameters(net: nn.Module) -> int:
    return sum(p.numel() for p in net.parameters())
