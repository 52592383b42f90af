"""``detour``: a stuck agent gets a shortest path around the agents on their goals in its way (eval option)."""

import numpy as np
import pytest
import torch

import primalctl.models.policy as policy_module
from primalctl.core.ascii import world_from_ascii
from primalctl.core.env import MAPFEnv
from primalctl.errors import ConfigError
from primalctl.evaluation.runner import run_episode
from primalctl.models.config import TrainConfig
from primalctl.models.policy import ModelPolicy, load_policy
from tests.models.nets import RIGHT, forced_net

STAY, DOWN = 0, 1
# B (0,0) wants b (0,4); A stands at home on its way; around A (below the wall) is 8 moves instead of 4
AROUND = """\
B.A.b
.###.
....."""


def _env(text):
    env = MAPFEnv(world=world_from_ascii(text), view_size=5, heuristic=True, copy_obs=False)
    obs, info = env.reset()
    return env, obs, info


def _policy(env, want=STAY, **rules):
    policy = ModelPolicy(forced_net(env, want), TrainConfig(), torch.device("cpu"), **rules)
    policy.reset(env)
    return policy


def _steps(env, policy, obs, info, steps):
    for _ in range(steps):
        actions = policy.act(env, obs, info)
        obs, _, _, _, info = env.step(actions)
    return obs, info


def _b_distance(env):
    return int(env.goal_distances()[1, env.occ.cells[1]])


def _b_heuristic(env, action):
    """B's heuristic channel for ``action`` at the centre of its view: the move lies on its shortest path."""
    return int(env.observer.view[1, env.spec_obs.heuristic_channel + action - 1, 2, 2])


def test_an_agent_stuck_k_steps_is_shown_the_way_around_the_agent_at_home():
    env, obs, info = _env(AROUND)
    policy = _policy(env, detour=3)
    assert _b_distance(env) == 4 and _b_heuristic(env, RIGHT) and not _b_heuristic(env, DOWN)
    obs, info = _steps(env, policy, obs, info, 2)
    assert _b_distance(env) == 4  # two steps stuck: still the world's field
    obs, info = _steps(env, policy, obs, info, 1)
    assert _b_distance(env) == 8 and env.goal_distances()[1, env.occ.cells[0]] == -1  # A's cell is a wall
    assert _b_heuristic(env, DOWN) and not _b_heuristic(env, RIGHT)  # what the network sees before this step
    assert "detouring after 3 steps stuck" in policy.name


def test_agents_at_home_off_its_shortest_path_are_no_walls():
    env, obs, info = _env("""\
B...b
.###.
..A..""")
    _steps(env, _policy(env, detour=2), obs, info, 4)
    assert env.goal_distances()[1, env.occ.cells[0]] > 0  # A, seen but not in B's way, stays a free cell for B


def test_a_detour_without_progress_for_2k_steps_ends_and_is_tried_again():
    env, obs, info = _env(AROUND)
    policy = _policy(env, detour=3)  # the network stays: B never moves
    obs, info = _steps(env, policy, obs, info, 3 + 5)
    assert _b_distance(env) == 8  # five steps on the detour without progress
    obs, info = _steps(env, policy, obs, info, 1)
    assert _b_distance(env) == 4 and _b_heuristic(env, RIGHT)  # six (2K): back to the world's field
    obs, info = _steps(env, policy, obs, info, 3)
    assert _b_distance(env) == 8  # stuck K steps again: around A again


def test_no_detour_when_off_when_there_is_no_way_around_or_it_is_too_long(monkeypatch):
    env, obs, info = _env(AROUND)
    _steps(env, _policy(env), obs, info, 6)
    assert _b_distance(env) == 4  # off
    env, obs, info = _env("B.A.b")
    _steps(env, _policy(env, detour=2), obs, info, 6)
    assert _b_distance(env) == 4  # no way around A: the world's field stays
    monkeypatch.setattr(policy_module, "DETOUR_EXTRA", 3)
    env, obs, info = _env(AROUND)
    _steps(env, _policy(env, detour=2), obs, info, 6)
    assert _b_distance(env) == 4  # 4 more moves than the shortest path: longer than allowed


def test_without_a_way_around_the_agent_at_home_still_gives_way():
    env, obs, info = _env("BA.b")
    policy = _policy(env, detour=3, give_way=3)
    chosen = []
    for _ in range(3):
        chosen.append(policy.act(env, obs, info)[0])
        obs, _, _, _, info = env.step(np.array([chosen[-1], STAY]))
    assert chosen == [STAY, STAY, RIGHT]


def test_detour_needs_heuristic_channels_and_a_non_negative_count():
    env = MAPFEnv(world=world_from_ascii("A."), view_size=5, copy_obs=False)
    with pytest.raises(ConfigError, match="heuristic channels"):
        ModelPolicy(forced_net(env, RIGHT), TrainConfig(), torch.device("cpu"), detour=5)
    env, _, _ = _env("A.")
    with pytest.raises(ConfigError, match="detour -1"):
        ModelPolicy(forced_net(env, RIGHT), TrainConfig(), torch.device("cpu"), detour=-1)


# A corridor from a failed episode of the 40x40, 20% cell (seed 12345, episode 20): A is at home at the corridor's
# mouth, B must pass it to b; the shipped network pushes at A for ever, and leaves by the long way round with detours
CORRIDOR = """\
#...#.....#..
...........#.
..##...#.....
.....##......
.#...#...#..#
.#....##.....
........#...#
..#.....#....
#..#.#.#.....
.#......#....
..#..#.B.##..
.#.....#A.b.."""


def test_the_shipped_network_takes_the_way_round_with_detours():
    world = world_from_ascii(CORRIDOR)
    runs = {}
    for detour in (0, 5):
        policy = load_policy(None, dim=2, pred_step=2, heuristic=True, device="cpu", hold_goal=3, give_way=5,
                             detour=detour)
        runs[detour] = run_episode(policy, world, 128, pred_steps=2)
    assert not runs[0].success
    assert runs[5].success and runs[5].makespan >= 30  # at least the 30 moves of the way round
