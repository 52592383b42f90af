"""Hand-set networks for the model tests."""

import torch

from primalctl.models.config import ModelConfig
from primalctl.models.network import build_network

RIGHT = 3


def forced_net(env, action):
    """A network that always prefers ``action`` (zero weights, a large bias on it)."""
    net = build_network(env.spec_obs, ModelConfig("small"))
    with torch.no_grad():
        net.policy.weight.zero_()
        net.policy.bias.fill_(-10.0)
        net.policy.bias[action] = 10.0
    return net
