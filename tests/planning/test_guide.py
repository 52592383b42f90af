"""Guide paths by space utilisation optimisation (src/native/guide.hpp, planning.shield.lay_guide) and the
preferences they steer (planning.shield.guided)."""

import numpy as np
import pytest

from primalctl import _native
from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.core.world import World
from primalctl.planning.shield import DistanceRanker, distance_preferences, guided, lay_guide


def reset(world: World) -> MAPFEnv:
    env = MAPFEnv(world=world, view_size=3, copy_obs=False, max_steps=256)
    env.reset(options={"world": world})
    return env


def follow(env: MAPFEnv, keys: np.ndarray, actions: np.ndarray, agent: int) -> list[int]:
    """The cells of one agent's guide path, from its start along the guide's moves until a cell off the guide."""
    table = dict(zip(keys.tolist(), actions.tolist(), strict=True))
    offsets = env.grid.action_offsets()
    cell, path = int(env.occ.cells[agent]), [int(env.occ.cells[agent])]
    while agent * env.grid.volume + cell in table and len(path) <= env.grid.volume:
        cell += int(offsets[table[agent * env.grid.volume + cell]])
        path.append(cell)
    return path


def corridor(rows: int) -> World:
    """Two agents swapping the ends of an open strip `rows` cells high and 7 long, in the middle row."""
    grid = np.zeros((rows, 7), dtype=bool)
    mid = rows // 2
    return World(obstacles=grid, starts=np.array([[mid, 0], [mid, 6]]), goals=np.array([[mid, 6], [mid, 0]]))


@pytest.mark.parametrize("margin", [0, 3])
def test_every_guide_path_leads_from_the_start_to_the_goal_within_the_margin(margin):
    world = random_world(np.random.default_rng([2, 20, 7]), 2, 20, 0.2, 40)
    env = reset(world)
    keys, actions = lay_guide(env, margin, seed=5)
    assert np.all(np.diff(keys) > 0)  # ascending, one move per cell of a path
    dist = env.goal_distances()
    for i in range(40):
        path = follow(env, keys, actions, i)
        assert path[-1] == env.goal_cells[i]
        assert not env.grid.blocked.ravel()[path].any()
        assert len(path) - 1 <= dist[i, path[0]] + margin
        assert len(set(path)) == len(path)  # no cell twice, so no waiting either


def test_a_margin_lets_two_agents_pass_each_other_where_shortest_paths_collide():
    env = reset(corridor(3))
    args = (env.grid.blocked, env.grid.pad, env.occ.cells.copy(), np.asarray(env.goal_cells, dtype=np.int64),
            env.goal_distances())
    assert _native.guide_paths(*args, 0, 1)[3] > 0  # one shortest path each, along the same row
    keys, actions, passes, collisions = _native.guide_paths(*args, 2, 1)
    assert collisions == 0 and passes >= 1
    a, b = follow(env, np.asarray(keys), np.asarray(actions), 0), follow(env, np.asarray(keys), np.asarray(actions), 1)
    assert len(a) - 1 <= 8 and len(b) - 1 <= 8
    steps = min(len(a), len(b))
    assert all(a[t] != b[t] for t in range(steps))  # never on one cell at one step
    assert all((a[t], a[t + 1]) != (b[t + 1], b[t]) for t in range(steps - 1))  # nor crossing one edge


def test_guided_preferences_put_the_guide_move_first_and_keep_the_rest_in_order():
    world = random_world(np.random.default_rng([2, 12, 3]), 2, 12, 0.1, 10)
    env = reset(world)
    prefs = distance_preferences(env, np.random.default_rng(0))
    keys, actions = lay_guide(env, 4, seed=0)
    out = guided(env, prefs, keys, actions)
    table = dict(zip(keys.tolist(), actions.tolist(), strict=True))
    for i in range(10):
        move = table.get(i * env.grid.volume + int(env.occ.cells[i]))
        if move is None:
            np.testing.assert_array_equal(out[i], prefs[i])
        else:
            assert out[i, 0] == move
            np.testing.assert_array_equal(out[i, 1:], [a for a in prefs[i] if a != move])
    empty = np.zeros(0, np.int64), np.zeros(0, np.int8)
    np.testing.assert_array_equal(guided(env, prefs, *empty), prefs)  # no guide paths: the preferences as given


def test_the_ranker_lays_its_guide_once_per_start_and_refuses_a_negative_margin():
    world = random_world(np.random.default_rng([2, 12, 4]), 2, 12, 0.1, 10)
    env = reset(world)
    ranker = DistanceRanker(0, guide_margin=3)
    ranker.reset(env)
    assert len(ranker.guide[0]) == 0  # laid at the first ranking, inside the first step's time
    first = ranker.guide_for(env)
    assert len(first[0]) > 0
    ranker.reset(env)  # a search's restart: the same start, the same paths, not laid again
    assert ranker.guide_for(env)[0] is first[0]
    plain = DistanceRanker(0)
    plain.reset(env)
    assert len(plain.guide_for(env)[0]) == 0
    with pytest.raises(ValueError, match="margin"):
        DistanceRanker(0, guide_margin=-2)
