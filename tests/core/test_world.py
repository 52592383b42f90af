"""World validation messages and the generators' guarantees."""

import numpy as np
import pytest

from primalctl.core.generators import (
    make_way_world,
    place_agents,
    primal_params,
    random_obstacles,
    random_world,
)
from primalctl.core.grid import PaddedGrid
from primalctl.core.world import World
from primalctl.errors import ConfigError, WorldError


def world(starts, goals, obstacles=None):
    obs = np.zeros((4, 4), dtype=bool) if obstacles is None else obstacles
    return World(obs, np.array(starts), np.array(goals))


@pytest.mark.parametrize("starts, goals, message", [
    ([[0, 4]], [[0, 0]], "agent 0: start (0, 4) is outside the (4, 4) grid"),
    ([[0, 0]], [[-1, 0]], "agent 0: goal (-1, 0) is outside the (4, 4) grid"),
    ([[1, 1]], [[0, 0]], "agent 0: start (1, 1) is on an obstacle"),
    ([[0, 0], [0, 0]], [[3, 3], [2, 2]], "agents 0 and 1 share the start cell (0, 0)"),
    ([[0, 0], [0, 1]], [[3, 3], [3, 3]], "agents 0 and 1 share the goal cell (3, 3)"),
])
def test_validation_names_agent_and_cell(starts, goals, message):
    obstacles = np.zeros((4, 4), dtype=bool)
    obstacles[1, 1] = True
    with pytest.raises(WorldError) as err:
        world(starts, goals, obstacles).validate()
    assert str(err.value).startswith(message)


def test_unreachable_goal_is_reported():
    obstacles = np.zeros((3, 3), dtype=bool)
    obstacles[:, 1] = True
    with pytest.raises(WorldError, match=r"agent 0: goal \(0, 2\) is not reachable from its start \(0, 0\)"):
        world([[0, 0]], [[0, 2]], obstacles).validate()


def test_shape_mismatch():
    with pytest.raises(WorldError, match=r"starts must have shape \(N, 2\)"):
        World(np.zeros((3, 3), bool), np.zeros((2, 3), int), np.zeros((2, 3), int))


def test_random_obstacles_have_the_exact_density():
    grid = random_obstacles(np.random.default_rng(0), (20, 30), 0.25)
    assert grid.shape == (20, 30) and grid.sum() == 150
    assert random_obstacles(np.random.default_rng(0), (8, 8, 8), 0.1).sum() == 51


def test_generated_goals_lie_in_the_start_region():
    rng = np.random.default_rng(1)
    for _ in range(30):
        w = random_world(rng, 2, 12, 0.4, 10)
        w.validate()
        assert len({tuple(g) for g in w.goals}) == 10


def test_3d_world_generation():
    w = random_world(np.random.default_rng(0), 3, 8, 0.2, 12).validate()
    assert w.shape == (8, 8, 8) and w.starts.shape == (12, 3)


def test_primal_distribution_statistics():
    rng = np.random.default_rng(0)
    draws = [primal_params(rng) for _ in range(4000)]
    sides = np.array([s for s, _ in draws])
    dens = np.array([d for _, d in draws])
    assert set(sides) == {10, 40, 70}
    assert abs((sides == 10).mean() - 0.5) < 0.03 and abs((sides == 70).mean() - 0.25) < 0.03
    assert dens.min() >= 0 and dens.max() <= 0.5
    assert abs(dens.mean() - (0 + 0.33 + 0.5) / 3) < 0.01  # mean of a triangular distribution


def test_too_many_agents():
    with pytest.raises(WorldError, match="10 agents do not fit on 4 free cells"):
        place_agents(np.random.default_rng(0), np.zeros((2, 2), bool), 10)


def test_bad_density():
    with pytest.raises(ConfigError, match="density 1.5 is outside"):
        random_obstacles(np.random.default_rng(0), (4, 4), 1.5)


def test_worlds_with_other_agents_share_the_grid_and_its_components():
    obstacles = np.zeros((4, 4), dtype=bool)
    obstacles[:, 1] = True  # two regions: column 0 and columns 2-3
    base = world([[0, 0], [0, 2]], [[3, 0], [3, 3]], obstacles)
    moved = base.with_agents(np.array([[1, 0], [2, 2]]), np.array([[3, 0], [3, 3]]))
    assert moved.padded() is base.padded()
    assert moved.padded().components() is base.padded().components()  # computed once
    assert not base.padded().components().flags.writeable
    moved.validate()
    with pytest.raises(WorldError, match=r"agent 0: goal \(3, 3\) is not reachable"):  # checked, not trusted
        base.with_agents(np.array([[1, 0], [2, 2]]), np.array([[3, 3], [3, 0]])).validate()
    with pytest.raises(WorldError, match=r"agents 0 and 1 share the start cell \(2, 2\)"):
        base.with_agents(np.array([[2, 2], [2, 2]]), np.array([[3, 2], [3, 3]])).validate()


def test_make_way_worlds_put_agents_at_home_on_the_others_shortest_paths():
    rng = np.random.default_rng(4)
    homes_on_bottleneck = 0
    for _ in range(40):
        w = make_way_world(rng, 2, 10, 0.2, 6, 2).validate()
        assert len({tuple(s) for s in w.starts}) == 6 and len({tuple(g) for g in w.goals}) == 6
        grid = PaddedGrid(w.obstacles, 1)
        maps = [(grid.distance_map(s), grid.distance_map(g)) for s, g in zip(w.starts[:4], w.goals[:4], strict=True)]
        for home in w.starts[4:]:
            assert tuple(home) not in {tuple(c) for c in np.concatenate([w.starts[:4], w.goals[:4]])}
            on = [ds[tuple(home)] + dg[tuple(home)] == ds[tuple(g)]
                  for (ds, dg), g in zip(maps, w.goals[:4], strict=True)]
            assert any(on)  # on a shortest path of a mover
            for (ds, dg), g, flag in zip(maps, w.goals[:4], on, strict=True):
                level = (ds >= 0) & (dg >= 0) & (ds + dg == ds[tuple(g)]) & (ds == ds[tuple(home)])
                homes_on_bottleneck += bool(flag and level.sum() == 1)
        np.testing.assert_array_equal(w.starts[4:], w.goals[4:])
    assert homes_on_bottleneck > 40  # most sit where every shortest path of some mover passes
    for seed in range(20):  # on 2x2, an adjacent mover's path has no cell between: home on a free cell
        tiny = make_way_world(np.random.default_rng(seed), 2, 2, 0.0, 2, 1).validate()
        assert (tiny.starts[1] == tiny.goals[1]).all() and tuple(tiny.starts[1]) not in {
            tuple(tiny.starts[0]), tuple(tiny.goals[0])}
    capped = make_way_world(np.random.default_rng(0), 2, 6, 0.0, 3, 5)  # at least one agent moves
    assert (capped.starts == capped.goals).all(axis=1).sum() == 2
    same = make_way_world(np.random.default_rng(0), 2, 6, 0.1, 3, 0)
    plain = random_world(np.random.default_rng(0), 2, 6, 0.1, 3)
    for a, b in ((same.obstacles, plain.obstacles), (same.starts, plain.starts), (same.goals, plain.goals)):
        np.testing.assert_array_equal(a, b)


def test_with_agents_validates_unless_the_caller_vouches_for_the_cells():
    import numpy as np

    from primalctl.core.world import World
    from primalctl.errors import WorldError

    world = World(np.zeros((3, 3), dtype=bool), np.array([[0, 0], [2, 2]]), np.array([[0, 2], [2, 0]]))
    clash = np.array([[1, 1], [1, 1]])
    with pytest.raises(WorldError, match="share the start cell"):
        world.with_agents(clash, world.goals).validate()
    # DAgger's labeller passes the environment's cells, which are sound by construction: no second check
    trusted = world.with_agents(np.array([[1, 1], [0, 1]]), world.goals, sound=True)
    assert trusted.validate() is trusted and trusted.padded() is world.padded()


def test_world_hash_is_the_worlds_content():
    from primalctl.core.world import world_hash

    obstacles = np.zeros((4, 4), dtype=bool)
    a = World(obstacles, np.array([[0, 0], [1, 1]]), np.array([[3, 3], [2, 2]]))
    same = World(obstacles.copy(), np.array([[0, 0], [1, 1]]), np.array([[3, 3], [2, 2]]))
    swapped = World(obstacles, np.array([[0, 0], [1, 1]]), np.array([[2, 2], [3, 3]]))
    walled = World(obstacles | (np.arange(16).reshape(4, 4) == 5), a.starts, a.goals)
    assert world_hash(a).hexdigest() == world_hash(same).hexdigest()
    assert len({world_hash(w).hexdigest() for w in (a, swapped, walled)}) == 3
    assert world_hash(a, b"seed 1").digest() != world_hash(a, b"seed 2").digest()
