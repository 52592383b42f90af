"""``give_way``: an agent on its goal steps off for a stuck neighbour that would be closer there (eval option)."""

import numpy as np
import pytest
import torch

from primalctl.core.ascii import world_from_ascii
from primalctl.core.env import MAPFEnv
from primalctl.errors import ConfigError
from primalctl.models.config import TrainConfig
from primalctl.models.policy import ModelPolicy
from tests.models.nets import RIGHT, forced_net

STAY = 0


def _rollout(text, give_way, steps, sample=False):
    """Every agent's network wants to stay; returns the actions chosen at each step (nothing moves before)."""
    env = MAPFEnv(world=world_from_ascii(text), view_size=5, copy_obs=False)
    obs, info = env.reset()
    policy = ModelPolicy(forced_net(env, STAY), TrainConfig(), torch.device("cpu"), give_way=give_way, sample=sample)
    policy.reset(env)
    chosen = []
    for _ in range(steps):
        actions = policy.act(env, obs, info)
        chosen.append(actions.copy())
        obs, _, _, _, info = env.step(actions)
    return np.array(chosen), policy, env


def test_agent_at_home_steps_aside_once_its_neighbour_is_stuck_for_k_steps():
    # A (0,1) is on its goal; B (0,0) wants b (0,3) and would be closer in A's cell; A's only move is right
    chosen, policy, _ = _rollout("BA.b", give_way=3, steps=3)
    np.testing.assert_array_equal(chosen[:, 1], [STAY, STAY, STAY])  # B: what the network says
    np.testing.assert_array_equal(chosen[:, 0], [STAY, STAY, RIGHT])  # A: stays until B is 3 steps stuck
    assert "giving way to agents stuck 3 steps" in policy.name


def test_no_giving_way_when_off_or_when_the_cell_would_not_help():
    off, _, _ = _rollout("BA.b", give_way=0, steps=6)
    assert (off == STAY).all()
    # b lies behind B: A's cell is farther from it, so A stays however long B waits
    behind, _, _ = _rollout("bBA.", give_way=2, steps=6)
    assert (behind == STAY).all()


def test_reset_forgets_how_long_agents_waited():
    _, policy, env = _rollout("BA.b", give_way=3, steps=2)
    obs, info = env.reset()
    policy.reset(env)
    assert policy.act(env, obs, info)[0] == STAY  # a fresh count: one step waited, not three


def test_an_agent_with_no_free_cell_beside_it_stays():
    # B wants the far end; A, at home between B and C (also at home), has no free cell to step to, and C is
    # not beside B (sampled: a choice among no moves at all would be an error, not a stay)
    chosen, _, _ = _rollout("BACb", give_way=1, steps=3, sample=True)
    assert (chosen == STAY).all()


def test_negative_steps_are_refused():
    env = MAPFEnv(world=world_from_ascii("A."), view_size=5, copy_obs=False)
    with pytest.raises(ConfigError, match="give_way -1"):
        ModelPolicy(forced_net(env, RIGHT), TrainConfig(), torch.device("cpu"), give_way=-1)
