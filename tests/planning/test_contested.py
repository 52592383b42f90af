"""The network only where it can change a decision (eval --score contested): which agents' first choice a ranker's
order decides (planning.shield.open_first_choice), the agents DistanceGuided asks a ranker to score, and the
network scoring those alone (models.policy.ModelPolicy.focus) with every other agent's scores and state kept."""

import numpy as np
import pytest
import torch

from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.core.world import World
from primalctl.models.config import ModelConfig, TrainConfig
from primalctl.models.network import build_network
from primalctl.models.policy import ModelPolicy
from primalctl.planning.base import RankingPolicy
from primalctl.planning.lacam import LacamSearch, SearchBudget
from primalctl.planning.shield import PibtShield, distance_preferences, lay_guide, open_first_choice
from primalctl.planning.shielded import DistanceGuided


def reset(world: World, view: int = 3) -> MAPFEnv:
    env = MAPFEnv(world=world, view_size=view, copy_obs=False, max_steps=256)
    env.reset(options={"world": world})
    return env


def test_an_open_first_choice_is_a_tie_of_nearest_moves_off_the_guide_path():
    grid = np.zeros((9, 9), dtype=bool)
    grid[4, 1:8] = True  # a wall: agent 1 below it has one nearest move, to the right along the row
    starts = np.array([[0, 0], [5, 0], [8, 8], [2, 6]])
    goals = np.array([[2, 2], [5, 3], [8, 8], [0, 8]])
    env = reset(World(grid, starts, goals))
    none = np.zeros(0, np.int64)
    # agent 0: down or right, both nearer; 1: only right; 2: at its goal (staying is nearest); 3: up or right
    np.testing.assert_array_equal(open_first_choice(env, none), [True, False, False, True])
    keys, _ = lay_guide(env, 0, seed=0)  # every agent stands on the first cell of its guide path
    np.testing.assert_array_equal(open_first_choice(env, keys), [False, False, False, False])


class Recorder(RankingPolicy):
    """Shortest-path preferences that keep the masks a DistanceGuided passes."""

    name = "recorder"

    def __init__(self, observes: bool = True) -> None:
        self.observes = observes
        self.focused: list[np.ndarray] = []

    def focus(self, agents: np.ndarray) -> None:
        self.focused.append(agents.copy())

    def preferences(self, env, obs, info):
        return distance_preferences(env, np.random.default_rng(0))


def test_the_contested_agents_are_those_with_company_in_view_or_an_open_first_choice():
    grid = np.zeros((12, 12), dtype=bool)
    # 0 and 1 within each other's 3x3 view; 2 alone with two nearest moves; 3 alone with one
    starts = np.array([[1, 1], [2, 2], [8, 1], [10, 10]])
    goals = np.array([[1, 6], [6, 2], [11, 4], [10, 6]])
    env = reset(World(grid, starts, goals))
    recorder = Recorder()
    ranker = DistanceGuided(recorder, contested=True)
    ranker.reset(env)
    ranker.preferences(env, None, None)
    ranker.remember(env)  # a search's recomputed memory asks for the same agents
    assert len(recorder.focused) == 2
    for mask in recorder.focused:
        np.testing.assert_array_equal(mask, [True, True, True, False])
    quiet = Recorder()
    plain = DistanceGuided(quiet)  # the default: no focus, every agent scored
    plain.reset(env)
    plain.preferences(env, None, None)
    blind = Recorder(observes=False)  # a ranker that does not observe has no view to read
    unobserved = DistanceGuided(blind, contested=True)
    unobserved.reset(env)
    unobserved.preferences(env, None, None)
    assert quiet.focused == [] and blind.focused == []


def _model(env: MAPFEnv, sample: bool = False) -> ModelPolicy:
    torch.manual_seed(4)
    net = build_network(env.spec_obs, ModelConfig("small"))
    policy = ModelPolicy(net, TrainConfig(), torch.device("cpu"), sample=sample, seed=2)
    policy.reset(env)
    return policy


def test_a_focused_network_scores_its_agents_as_a_full_pass_does_and_keeps_the_others():
    world = random_world(np.random.default_rng([7, 16]), 2, 16, 0.1, 8)
    env = reset(world, view=5)
    full, focused = _model(env), _model(env)
    full.preferences(env, None, None)
    focused.preferences(env, None, None)
    h0, logits0 = focused.state[0].clone(), focused.logits.clone()
    view0, goal0 = env.observer.view.copy(), env.observer.goal.copy()
    env.step(np.ones(8, dtype=np.int64))  # everyone tries a move: most views change
    moved = (env.observer.view != view0).reshape(8, -1).any(1) | (env.observer.goal != goal0).any(1)
    rows = np.zeros(8, dtype=bool)
    rows[[1, 4, 5]] = True
    focused.focus(rows)
    full.preferences(env, None, None)
    encoded = focused.actor.cache.encoded
    focused.preferences(env, None, None)
    assert focused.actor.cache.encoded - encoded == moved[rows].sum()  # the others were not encoded
    torch.testing.assert_close(focused.logits[rows], full.logits[rows], atol=1e-5, rtol=1e-5)
    torch.testing.assert_close(focused.state[0][:, rows], full.state[0][:, rows], atol=1e-5, rtol=1e-5)
    assert torch.equal(focused.logits[~rows], logits0[~rows])  # the others' last scores and state, untouched
    assert torch.equal(focused.state[0][:, ~rows], h0[:, ~rows])
    encoded = focused.actor.cache.encoded
    focused.preferences(env, None, None)  # a focus is one call's: the next scores everyone
    assert not torch.equal(focused.state[0][:, ~rows], h0[:, ~rows])
    assert moved[~rows].sum() > 0  # the others' new views, encoded now
    assert focused.actor.cache.encoded - encoded == moved[~rows].sum()


def test_before_its_first_scoring_an_agent_has_equal_scores():
    world = random_world(np.random.default_rng([7, 17]), 2, 16, 0.1, 6)
    env = reset(world, view=5)
    policy = _model(env)
    nobody = np.zeros(6, dtype=bool)
    policy.focus(nobody)
    ranks = policy.preferences(env, None, None)
    assert torch.equal(policy.logits, torch.zeros_like(policy.logits))
    np.testing.assert_array_equal(ranks, np.tile(np.arange(5), (6, 1)))  # greedy: equal scores in action order
    assert policy.actor.cache.encoded == 0


@pytest.mark.parametrize("seed", range(4))
def test_a_contested_search_keeps_every_plan_valid_and_memories_consistent(seed):
    world = random_world(np.random.default_rng([seed, 12]), 2, 12, 0.2, 10)
    env = reset(world, view=5)
    torch.manual_seed(seed)
    net = build_network(env.spec_obs, ModelConfig("small"))
    ranker = DistanceGuided(ModelPolicy(net, TrainConfig(), torch.device("cpu"), sample=True, seed=seed),
                            guide_margin=2, contested=True)
    shield = PibtShield(seed)
    ranker.reset(env)
    shield.reset(env)
    found = LacamSearch(env, ranker, shield, 256).run(SearchBudget(nodes=2000))
    assert found.solved
    cells = found.cells
    assert (cells[-1] == env.goal_cells).all() and (cells[0] == env.occ.cells).all()
    blocked = env.grid.blocked.ravel()
    offsets = set(env.grid.action_offsets().tolist())
    for before, after in zip(cells[:-1], cells[1:], strict=True):
        assert len(set(after.tolist())) == len(after)  # no two agents on one cell
        assert not blocked[after].any()
        assert all(int(d) in offsets for d in after - before)  # one move or a wait each
        swapped = {(int(a), int(b)) for a, b in zip(before, after, strict=True) if a != b}
        assert not any((b, a) in swapped for a, b in swapped)  # no two agents swap cells
