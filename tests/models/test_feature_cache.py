"""The acting network's feature cache: only agents whose observation changed are encoded, with the outputs of a
full forward pass."""

import numpy as np
import pytest
import torch

from primalctl.core.env import MAPFEnv
from primalctl.core.observation import ObservationSpec
from primalctl.core.world import World
from primalctl.models.actor import TeamActor
from primalctl.models.config import ModelConfig
from primalctl.models.network import build_network
from primalctl.models.prediction import to_tensors


def _spread_world(dim: int) -> World:
    """Three agents far apart on an empty 24^D world, each one step from its goal."""
    side = 24
    starts = np.array([[2] * dim, [12] * dim, [21] * dim])
    goals = starts.copy()
    goals[:, 0] += 1
    return World(np.zeros((side,) * dim, dtype=bool), starts, goals)


def _plain(net, view, goal, state):
    return net(*to_tensors([view], [goal], "cpu"), state)


@pytest.mark.parametrize("dim", [2, 3])
def test_only_agents_whose_view_changed_are_encoded_and_outputs_match_a_full_pass(dim):
    torch.manual_seed(0)
    view = 11 if dim == 2 else 5
    world = _spread_world(dim)
    env = MAPFEnv(world=world, view_size=view, heuristic=dim == 2)
    env.reset(options={"world": world})
    net = build_network(env.spec_obs, ModelConfig("small")).eval()
    actor = TeamActor(net, cache_features=True)
    state = actor.initial_state(3)
    with torch.inference_mode():
        seen, goal, _, out = actor.forward([env], state)
        ref = _plain(net, seen, goal, state)
        assert torch.allclose(out.logits, ref.logits, atol=1e-5)
        assert actor.cache.encoded == 3

        actor.forward([env], out.state)  # nothing moved: nothing to encode
        assert actor.cache.encoded == 3

        moves = np.zeros(3, dtype=np.int64)
        moves[1] = 1  # one agent steps; the others are out of its sight
        env.step(moves)
        seen, goal, _, out2 = actor.forward([env], out.state)
        assert actor.cache.encoded == 4
        ref2 = _plain(net, seen, goal, out.state)
        assert torch.allclose(out2.logits, ref2.logits, atol=1e-5)
        assert torch.allclose(out2.state[0], ref2.state[0], atol=1e-5)


def test_a_new_episode_starts_a_new_cache():
    torch.manual_seed(1)
    world = _spread_world(2)
    env = MAPFEnv(world=world, view_size=11)
    env.reset(options={"world": world})
    net = build_network(ObservationSpec(2, 11, 0), ModelConfig("small")).eval()
    actor = TeamActor(net, cache_features=True)
    with torch.inference_mode():
        actor.forward([env], actor.initial_state(3))
        actor.forget(env)
        assert actor.cache.features is None and actor.cache.asked == 0
