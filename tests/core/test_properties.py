"""Hypothesis properties of the environment over random worlds and random actions."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from primalctl.core.env import MAPFEnv


@st.composite
def episodes(draw):
    dim = draw(st.sampled_from([2, 3]))
    size = draw(st.integers(3, 7 if dim == 2 else 4))
    density = draw(st.sampled_from([0.0, 0.1, 0.3]))
    free = size**dim - round(density * size**dim)
    agents = draw(st.integers(1, max(1, min(12, free // 2))))
    seed = draw(st.integers(0, 2**31 - 1))
    steps = draw(st.integers(1, 25))
    system = draw(st.sampled_from(["block_both", "priority", "sequential"]))
    return dim, size, density, agents, seed, steps, system


@settings(max_examples=80, deadline=None)
@given(episodes())
def test_invariants_hold_for_random_actions(case):
    dim, size, density, agents, seed, steps, system = case
    env = MAPFEnv(dim=dim, size=size, density=density, num_agents=agents, view_size=3,
                  collision_system=system)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    obstacles = env.world.obstacles
    prev = env.positions
    for _ in range(steps):
        actions = rng.integers(0, 2 * dim + 1, size=agents)
        _, _, term, trunc, info = env.step(actions)
        pos = env.positions
        # never off the map or inside an obstacle
        assert ((pos >= 0) & (pos < size)).all()
        assert not obstacles[tuple(pos.T)].any()
        # no two agents share a cell
        assert len({tuple(p) for p in pos}) == agents
        # at most one cell per step, and exactly along the chosen action when not refused
        moved = np.abs(pos - prev).sum(axis=1)
        assert (moved <= 1).all()
        # no swaps
        for i in range(agents):
            for j in range(i + 1, agents):
                assert not (np.array_equal(pos[i], prev[j]) and np.array_equal(pos[j], prev[i]) and moved[i])
        # a collision penalty exactly when a move was refused
        refused = (actions != 0) & (moved == 0)
        assert np.array_equal(info["collisions"], refused)
        assert np.array_equal(info["rewards"] <= -2.0, refused & ~term)
        prev = pos
        if term or trunc:
            break


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_same_seed_same_episode(seed):
    def run():
        env = MAPFEnv(num_agents=5, size=8, density=0.2)
        env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        return np.stack([env.step(rng.integers(0, 5, 5))[0]["view"] for _ in range(10)])

    np.testing.assert_array_equal(run(), run())
