"""Sampled actions: each episode's random stream is seeded from the policy's seed and the world, so an episode's
draws do not depend on the episodes run before it (what makes ``eval --workers N`` equal one process)."""

import numpy as np
import torch

from primalctl.core.env import MAPFEnv
from primalctl.evaluation.cells import generated_cell
from primalctl.evaluation.runner import run_episode
from primalctl.models.config import ModelConfig, TrainConfig
from primalctl.models.network import build_network
from primalctl.models.policy import ModelPolicy
from primalctl.planning.shield import episode_seed


def _uniform_policy(world, seed=0):
    """A network with all logits equal: sampled, every action is a coin toss."""
    env = MAPFEnv(world=world, view_size=5)
    net = build_network(env.spec_obs, ModelConfig("small"))
    with torch.no_grad():
        net.policy.weight.zero_()
        net.policy.bias.zero_()
    return ModelPolicy(net, TrainConfig(), torch.device("cpu"), sample=True, seed=seed)


def _paths(policy, world):
    return run_episode(policy, world, 30, view_size=5, keep_paths=True).paths


def test_an_episode_draws_the_same_whatever_ran_before_it():
    first, second = generated_cell(2, 10, 0.1, 6, 2, seed=3).worlds
    policy = _uniform_policy(first)
    _paths(policy, first)
    after_another = _paths(policy, second)
    alone = _paths(_uniform_policy(first), second)
    np.testing.assert_array_equal(after_another, alone)
    assert (after_another[1:] != after_another[:-1]).any()  # the agents did move: there were draws to compare
    other_seed = _paths(_uniform_policy(first, seed=1), second)
    assert not np.array_equal(other_seed, alone)


def test_the_episode_seed_follows_the_world_and_the_seed():
    first, second = generated_cell(2, 10, 0.1, 6, 2, seed=3).worlds
    env = MAPFEnv(world=first, view_size=5)
    env.reset(options={"world": first})
    again = MAPFEnv(world=first, view_size=5)
    again.reset(options={"world": first})
    other = MAPFEnv(world=second, view_size=5)
    other.reset(options={"world": second})
    assert episode_seed(0, env) == episode_seed(0, again)
    assert episode_seed(0, env) != episode_seed(0, other) and episode_seed(0, env) != episode_seed(1, env)
    assert 0 <= episode_seed(0, env) < 2**63
