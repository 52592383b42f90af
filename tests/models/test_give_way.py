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
LEFT = 4


def _rollout(text, give_way, steps, sample=False, want=STAY, **rules):
    """Every agent's network wants action ``want`` (stay by default); returns the actions chosen at each step."""
    env = MAPFEnv(world=world_from_ascii(text), view_size=5, copy_obs=False)
    obs, info = env.reset()
    policy = ModelPolicy(forced_net(env, want), TrainConfig(), torch.device("cpu"), give_way=give_way, sample=sample,
                         **rules)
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


def test_reach_makes_an_agent_at_home_further_along_the_path_give_way():
    # B (0,0) wants b (0,4); A stands at home two moves ahead on B's only way: not beside B
    near, _, _ = _rollout("B.A.b", give_way=3, steps=5)
    assert (near == STAY).all()  # reach 1 (neighbours only): A never moves
    far, policy, _ = _rollout("B.A.b", give_way=3, steps=3, give_way_reach=2)
    np.testing.assert_array_equal(far[:, 1], [STAY, STAY, STAY])  # B: what the network says
    assert list(far[:2, 0]) == [STAY, STAY] and far[2, 0] != STAY  # A: steps off once B has waited 3 steps
    assert "up to 2 moves ahead" in policy.name
    # b lies behind B: A is not on B's way, however far the reach
    behind, _, _ = _rollout("bB.A.", give_way=3, steps=5, give_way_reach=3)
    assert (behind == STAY).all()


def test_an_agent_that_gave_way_stays_off_its_cell_for_s_steps():
    # every network wants LEFT: B (0,0) pushes at the edge and never gets anywhere; A, at home at (0,1), can only
    # give way to the right, and then wants straight back
    back, _, _ = _rollout("BA.b", give_way=3, steps=5, want=LEFT)
    np.testing.assert_array_equal(back[:, 0], [LEFT, LEFT, RIGHT, LEFT, RIGHT])  # steps back at once, again
    off, policy, _ = _rollout("BA.b", give_way=3, steps=8, want=LEFT, give_way_stay_off=3)
    np.testing.assert_array_equal(off[:, 0], [LEFT, LEFT, RIGHT, STAY, STAY, STAY, LEFT, RIGHT])
    assert "staying off 3 steps" in policy.name


def test_negative_steps_are_refused():
    env = MAPFEnv(world=world_from_ascii("A."), view_size=5, copy_obs=False)
    with pytest.raises(ConfigError, match="give_way -1"):
        ModelPolicy(forced_net(env, RIGHT), TrainConfig(), torch.device("cpu"), give_way=-1)
    with pytest.raises(ConfigError, match="give_way_reach 0"):
        ModelPolicy(forced_net(env, RIGHT), TrainConfig(), torch.device("cpu"), give_way=5, give_way_reach=0)
    with pytest.raises(ConfigError, match="give_way_stay_off -2"):
        ModelPolicy(forced_net(env, RIGHT), TrainConfig(), torch.device("cpu"), give_way=5, give_way_stay_off=-2)
