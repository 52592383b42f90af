"""The PRIMALc prediction phase on hand-made worlds."""

import numpy as np
import torch

from primalctl.core.ascii import world_from_ascii
from primalctl.core.env import MAPFEnv
from primalctl.models.actor import TeamActor
from tests.models.nets import RIGHT, forced_net


def test_prediction_maps_hold_the_neighbours_predicted_cells_in_view_only():
    world = world_from_ascii("""
    A....#.
    .......
    B......
    .......
    .......
    .......
    ......C
    """)
    env = MAPFEnv(world=world, view_size=5, pred_steps=2, copy_obs=False)
    env.reset()
    actor = TeamActor(forced_net(env, RIGHT), prediction="greedy")
    view, _, _ = actor.observe([env], actor.initial_state(3))
    # everyone predicts two moves right (C is blocked by the border and stays)
    a = view[0]  # A at (0,0): view rows -2..2, cols -2..2
    assert a[4].sum() == 1 and a[4][4, 3] == 1  # B at (2,1) after one step
    assert a[5].sum() == 1 and a[5][4, 4] == 1  # B at (2,2) after two steps
    b = view[1]
    assert b[4][0, 3] == 1 and b[5][0, 4] == 1 and b[4].sum() == 1  # A at (0,1), (0,2); C out of view
    c = view[2]
    assert c[4].sum() == 0 and c[5].sum() == 0  # nobody within C's view


def test_prediction_treats_others_as_standing_still_and_does_not_touch_the_real_state():
    world = world_from_ascii("AB...")
    env = MAPFEnv(world=world, view_size=5, pred_steps=2, copy_obs=False)
    env.reset()
    actor = TeamActor(forced_net(env, RIGHT), prediction="greedy")
    state = actor.initial_state(2)
    before = (state[0].clone(), state[1].clone())
    view, _, _ = actor.observe([env], state)
    # A cannot enter B's (static) cell: it predicts staying; B moves right twice.
    assert view[1][4][2, 1] == 1 and view[1][5][2, 1] == 1  # B sees A predicted at (0,0) both steps
    assert view[1][4].sum() == 1 and view[1][5].sum() == 1
    assert view[0][4][2, 4] == 1 and view[0][4].sum() == 1  # A sees B predicted at (0,2) ...
    assert view[0][5].sum() == 0  # ... and then at (0,3), outside A's view
    assert torch.equal(state[0], before[0]) and torch.equal(state[1], before[1])
    np.testing.assert_array_equal(env.positions, [[0, 0], [0, 1]])


def test_batched_over_several_environments():
    envs = []
    for text in ("A..\n...\nB..", "..A\n.B."):
        e = MAPFEnv(world=world_from_ascii(text), view_size=3, pred_steps=1, copy_obs=False)
        e.reset()
        envs.append(e)
    actor = TeamActor(forced_net(envs[0], RIGHT), prediction="greedy")
    view, goal, valid = actor.observe(envs, actor.initial_state(4))
    assert view.shape == (4, 5, 3, 3) and goal.shape == (4, 3) and valid.shape == (4, 5)


def test_imitation_collection_releases_its_mirrors():
    from primalctl.config import load_config
    from primalctl.models.config import TrainConfig
    from primalctl.models.rollout import Collector
    from primalctl.models.worlds import WorldSource

    cfg = load_config(TrainConfig, {"pred_step": 1, "workers": 2, "il_prob": 1.0, "world": {
        "distribution": "uniform", "size": 6, "density": 0.0, "agents": 2, "view_size": 5}})
    env = MAPFEnv(world=world_from_ascii("A.a"), view_size=5, pred_steps=1)
    actor = TeamActor(forced_net(env, RIGHT))
    collector = Collector(cfg, actor, WorldSource(cfg), np.random.default_rng(0))
    segs, stats = collector.collect_imitation(5)
    assert len(stats) == 5 and all(s.imitation for s in segs)
    assert actor._mirrors == {}


def test_mirror_heuristic_channels_are_seen_from_the_predicted_cell():
    from primalctl.core.observation import Observer
    from primalctl.core.world import World
    from primalctl.models.prediction import mirror_observe

    world = world_from_ascii("""
    A..#..
    ...#.a
    ......
    B....b
    """)
    env = MAPFEnv(world=world, view_size=5, pred_steps=2, heuristic=True)
    env.reset()
    spec = env.spec_obs
    assert spec.channels == 4 + 2 + 4 and spec.heuristic_channel == 6
    moved = env.occ.cells.copy()
    moved[0] += env.grid.strides[1]  # A one step right, in its mirror
    view, _, _ = mirror_observe(env, Observer(env.spec_obs, env.config.num_agents), moved)
    there = World(world.obstacles, np.array([[0, 1], [3, 0]]), world.goals)
    probe = MAPFEnv(world=there, view_size=5, pred_steps=2, heuristic=True)
    expected = probe.reset()[0]["view"]
    np.testing.assert_array_equal(view[0, 6:], expected[0, 6:])  # heuristic channels from (0, 1)
    np.testing.assert_array_equal(view[0, 4], view[0, 1])  # prediction channels: neighbours standing still
    np.testing.assert_array_equal(view[1, 6:], expected[1, 6:])  # B did not move
    assert view[0, 6:].any()


def test_mirror_neighbour_goals_are_seen_from_the_predicted_cell():
    from primalctl.core.observation import Observer
    from primalctl.core.world import World
    from primalctl.models.prediction import mirror_observe

    world = world_from_ascii("""
    A.....
    ..B...
    ......
    b....a
    """)
    env = MAPFEnv(world=world, view_size=3, pred_steps=1, neighbour_goals=True)
    env.reset()
    moved = env.occ.cells.copy()
    moved[0] += env.grid.strides[0] + env.grid.strides[1]  # A to (1, 1), in its mirror: B comes into view
    view, _, _ = mirror_observe(env, Observer(env.spec_obs, env.config.num_agents), moved)
    there = World(world.obstacles, np.array([[1, 1], [1, 2]]), world.goals)
    expected = MAPFEnv(world=there, view_size=3, pred_steps=1, neighbour_goals=True).reset()[0]["view"]
    np.testing.assert_array_equal(view[0, 2], expected[0, 2])
    assert view[0, 2][2, 0] == 1 and view[0, 2].sum() == 1  # B's goal (3, 0), clamped to offset (1, -1)


def test_sampling_temperature_scales_the_logits():
    from primalctl.models.prediction import select_actions

    logits = torch.tensor([[1.0, 0.0, -1.0]]).repeat(20000, 1)
    valid = torch.ones_like(logits, dtype=torch.bool)
    valid[:, 2] = False  # never drawn, whatever the temperature
    draws = {}
    for t in (0.5, 1.0, 2.0):
        drawn = select_actions(logits, valid, greedy=False, generator=torch.Generator().manual_seed(3), temperature=t)
        assert not (drawn == 2).any()
        draws[t] = (drawn == 0).float().mean().item()
    for t, share in draws.items():  # P(0) = 1 / (1 + exp(-1 / t)): 0.881, 0.731, 0.622
        assert abs(share - 1 / (1 + np.exp(-1 / t))) < 0.015, (t, share)
    plain = select_actions(logits, valid, greedy=False, generator=torch.Generator().manual_seed(3))
    again = select_actions(logits, valid, greedy=False, generator=torch.Generator().manual_seed(3), temperature=1.0)
    assert torch.equal(plain, again)  # temperature 1 is the policy's own distribution, draw for draw
    assert (select_actions(logits, valid, greedy=True, generator=None, temperature=0.1) == 0).all()


def test_training_rewards_reach_the_rl_environments():
    from primalctl.config import load_config
    from primalctl.models.config import TrainConfig
    from primalctl.models.rollout import Collector
    from primalctl.models.worlds import WorldSource

    cfg = load_config(TrainConfig, {"workers": 1, "rewards": {"blocking": -1.0, "collision": -3.0}, "world": {
        "distribution": "uniform", "size": 6, "density": 0.0, "agents": 2, "view_size": 5}})
    env = MAPFEnv(world=world_from_ascii("A.a"), view_size=5)
    collector = Collector(cfg, TeamActor(forced_net(env, RIGHT)), WorldSource(cfg),
                          np.random.default_rng(0))
    made = collector.env_for(world_from_ascii("A.a\nB.b"))
    assert made.config.rewards.blocking == -1.0 and made.config.rewards.collision == -3.0
    assert made.config.rewards.move == -0.3  # the rest stay Table 1's
