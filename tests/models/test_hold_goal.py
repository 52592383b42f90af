"""``hold_goal``: agents on their goals stay put unless an agent still travelling is near (eval option)."""

import numpy as np
import pytest
import torch

from primalctl.core.ascii import world_from_ascii
from primalctl.core.env import MAPFEnv
from primalctl.core.grid import manhattan_offsets, near_any
from primalctl.errors import ConfigError
from primalctl.models.config import TrainConfig
from primalctl.models.policy import ModelPolicy
from tests.models.nets import RIGHT, forced_net


def test_manhattan_offsets_are_the_ball_without_its_centre():
    assert len(manhattan_offsets(2, 1)) == 4 and len(manhattan_offsets(2, 3)) == 24
    assert len(manhattan_offsets(3, 1)) == 6 and len(manhattan_offsets(3, 2)) == 24
    assert not (manhattan_offsets(2, 3) == 0).all(axis=1).any()


def test_near_any_counts_others_within_the_radius_only():
    pos = np.array([[0, 0], [0, 3], [5, 5], [2, 2]])
    travelling = np.array([False, True, False, False])
    np.testing.assert_array_equal(near_any((6, 6), pos, travelling, 3), [True, False, False, True])
    np.testing.assert_array_equal(near_any((6, 6), pos, travelling, 2), [False, False, False, False])
    # an agent is never near itself, and nobody travelling means nobody near
    np.testing.assert_array_equal(near_any((6, 6), pos, np.ones(4, bool), 1), [False, False, False, False])
    assert not near_any((6, 6), pos, np.zeros(4, bool), 5).any()
    # 3D: one step up is one cell away
    np.testing.assert_array_equal(near_any((2, 2, 3), np.array([[0, 0, 0], [0, 0, 1]]), np.array([False, True]), 1),
                                  [True, False])


@pytest.mark.parametrize("hold, b_far, expect", [
    (0, False, RIGHT),   # off: the network decides
    (3, False, 0),       # A is home and B (travelling) is 5 cells away: A stays
    (3, True, RIGHT),    # ... B within 3 cells: A acts
])
def test_agent_on_its_goal_holds_unless_a_traveller_is_near(hold, b_far, expect):
    world = world_from_ascii("A.B...b." if b_far else "A.....Bb")
    env = MAPFEnv(world=world, view_size=5, copy_obs=False)
    obs, info = env.reset()
    policy = ModelPolicy(forced_net(env, RIGHT), TrainConfig(), torch.device("cpu"), hold_goal=hold)
    policy.reset(env)
    actions = policy.act(env, obs, info)
    assert actions[0] == expect
    assert actions[1] == RIGHT  # B is not on its goal: never held
    assert ("holding goals within 3" in policy.name) == bool(hold)


def test_negative_radius_is_refused():
    world = world_from_ascii("A.")
    env = MAPFEnv(world=world, view_size=5, copy_obs=False)
    with pytest.raises(ConfigError, match="hold_goal -1"):
        ModelPolicy(forced_net(env, RIGHT), TrainConfig(), torch.device("cpu"), hold_goal=-1)
