"""LaCAM with a recurrent network whose memories outgrow the budget (planning.lacam.MEMORY_BUDGET): only every k-th
configuration along a path keeps its memory, the others' are recomputed from there when the search comes back to
them, and the search returns the plan it returns when it keeps every memory."""

import numpy as np
import pytest
import torch
from lacam_worlds import room_and_a_swap  # tests/planning/lacam_worlds.py

from primalctl.core.env import MAPFEnv
from primalctl.models.config import ModelConfig, TrainConfig
from primalctl.models.network import build_network
from primalctl.models.policy import ModelPolicy
from primalctl.planning import lacam as lacam_module
from primalctl.planning.lacam import LacamSearch, SearchBudget
from primalctl.planning.shield import PibtShield
from primalctl.planning.shielded import DistanceGuided


def _search(world, budget_bytes: int | None, monkeypatch) -> tuple[LacamSearch, object, torch.Tensor]:
    """A search by an untrained PRIMALc (one prediction map, drawn by Boltzmann sampling, sampled ranks: every
    step draws from the episode's random stream) under the shield; ``budget_bytes`` None keeps every memory."""
    if budget_bytes is not None:
        monkeypatch.setattr(lacam_module, "MEMORY_BUDGET", budget_bytes)
    env = MAPFEnv(world=world, view_size=5, pred_steps=1)
    env.reset(options={"world": world})
    torch.manual_seed(3)
    net = build_network(env.spec_obs, ModelConfig("small"))
    ranker = DistanceGuided(ModelPolicy(net, TrainConfig(pred_step=1), torch.device("cpu"), sample=True, seed=5))
    shield = PibtShield(0)
    ranker.reset(env)
    shield.reset(env)
    search = LacamSearch(env, ranker, shield, 18)
    found = search.run(SearchBudget(nodes=300))
    return search, found, ranker.ranker.actor.generator.get_state()


@pytest.mark.parametrize("stride", [2, 5])
def test_memories_recomputed_give_the_plan_of_memories_kept(stride, monkeypatch):
    # never solvable: the search runs into its depth limit and backs up to configurations whose memory it let go
    world = room_and_a_swap()
    kept, full, stream = _search(world, None, monkeypatch)
    assert kept.stride == 1 and kept.recomputed == 0
    # the LSTM's (h, c) and the 5 scores of a 2D agent (ModelPolicy.memory), float32
    state_bytes = (2 * ModelConfig("small").resolved().lstm + 5) * world.num_agents * 4
    checkpointed, plan, stream_after = _search(world, 18 * state_bytes // stride + 1, monkeypatch)
    assert checkpointed.stride == stride
    assert checkpointed.recomputed > 0  # it did come back to configurations without their memory
    assert plan.nodes == full.nodes and plan.solved == full.solved
    np.testing.assert_array_equal(plan.cells, full.cells)
    # recomputing drew nothing: the episode's random stream is where the search that kept every memory left it
    assert torch.equal(stream_after, stream)
