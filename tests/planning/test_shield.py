"""The collision shield (planning.shield, src/native/shield.cpp): valid joint moves, PIBT's classic cases, errors."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primalctl.core.ascii import world_from_ascii
from primalctl.core.env import MAPFEnv
from primalctl.core.world import World
from primalctl.planning.shield import PibtShield, distance_preferences, shield_actions

STAY, DOWN, UP, RIGHT, LEFT = range(5)


def env_of(drawing: str, **kwargs) -> MAPFEnv:
    world = world_from_ascii(drawing)
    env = MAPFEnv(world=world, view_size=3, copy_obs=False, **kwargs)
    env.reset(options={"world": world})
    return env


def independent_check(before: np.ndarray, after: np.ndarray, obstacles: np.ndarray) -> None:
    """Vertex, swap and rotation conflicts, checked from positions alone (not through the collision model)."""
    n = len(before)
    assert (np.abs(after - before).sum(axis=1) <= 1).all(), "a move longer than one cell"
    assert not obstacles[tuple(after.T)].any(), "a move into an obstacle"
    where = {tuple(p): i for i, p in enumerate(after)}
    assert len(where) == n, "two agents share a cell"
    now = {tuple(p): i for i, p in enumerate(before)}
    for i in range(n):  # follow "i enters the cell of j" links: any closed walk of movers is a swap or a rotation
        seen, j = set(), i
        while True:
            if np.array_equal(after[j], before[j]):
                break
            k = now.get(tuple(after[j]))
            if k is None:
                break
            if k == i:
                pytest.fail(f"agents {sorted(seen | {j})} swap or rotate")
            if k in seen:
                break
            seen.add(j)
            j = k


@st.composite
def scenes(draw):
    dim = draw(st.sampled_from([2, 3]))
    size = draw(st.integers(3, 8 if dim == 2 else 4))
    density = draw(st.sampled_from([0.0, 0.1, 0.3]))
    free = size**dim - round(density * size**dim)
    agents = draw(st.integers(1, max(1, min(24, free - 1))))
    return dim, size, density, agents, draw(st.integers(0, 2**31 - 1)), draw(st.integers(1, 20))


@settings(max_examples=120, deadline=None)
@given(scenes())
def test_every_shielded_step_is_valid_under_the_collision_model(case):
    """Random preferences (of any length) and random priorities, crowded worlds, 2D and 3D: the environment
    refuses no move of the shield, and the positions pass an independent vertex/swap/rotation check."""
    dim, size, density, agents, seed, steps = case
    env = MAPFEnv(dim=dim, size=size, density=density, num_agents=agents, view_size=3, copy_obs=False)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    actions_n = 2 * dim + 1
    for _ in range(steps):
        prefs = np.stack([rng.permutation(actions_n) for _ in range(agents)])
        cut = rng.integers(1, actions_n + 1, size=agents)
        prefs[np.arange(actions_n)[None, :] >= cut[:, None]] = -1
        before = env.positions
        actions = shield_actions(env, prefs, rng.permutation(agents))
        _, _, term, trunc, info = env.step(actions)
        assert not info["collisions"].any(), "the collision model refused a shielded move"
        moved = np.abs(env.positions - before).sum(axis=1) == 1
        assert np.array_equal(moved, actions != 0)
        independent_check(before, env.positions, env.world.obstacles)
        if term or trunc:
            break


def test_following_is_allowed_and_a_cycle_of_four_is_refused():
    env = env_of("AB.")
    prefs = np.array([[RIGHT, STAY], [RIGHT, STAY]])
    assert shield_actions(env, prefs, np.array([0, 1])).tolist() == [RIGHT, RIGHT]
    env = env_of("AB\nDC")  # A right, B down, C left, D up would rotate; PIBT as published allows it
    prefs = np.array([[RIGHT, STAY], [DOWN, STAY], [LEFT, STAY], [UP, STAY]])
    for order in ([0, 1, 2, 3], [2, 0, 3, 1], [3, 2, 1, 0]):
        actions = shield_actions(env, prefs, np.array(order))
        assert (actions == 0).any(), f"a rotation with priority order {order}"
        before = env.positions
        env2 = env_of("AB\nDC")
        _, _, _, _, info = env2.step(actions)
        assert not info["collisions"].any()
        independent_check(before, env2.positions, env2.world.obstacles)


def test_a_swap_is_never_planned():
    env = env_of("AB")
    prefs = np.array([[RIGHT, STAY], [LEFT, STAY]])
    assert shield_actions(env, prefs, np.array([0, 1])).tolist() == [STAY, STAY]


def test_priority_inheritance_pushes_an_agent_off_its_cell():
    """B is home and prefers to stay; A, of higher priority, needs B's cell: B is pushed on, A follows."""
    env = env_of("AB.")
    prefs = np.array([[RIGHT, STAY, LEFT], [STAY, RIGHT, LEFT]])
    assert shield_actions(env, prefs, np.array([0, 1])).tolist() == [RIGHT, RIGHT]
    # with B first, B keeps its cell and A must wait
    assert shield_actions(env, prefs, np.array([1, 0])).tolist() == [STAY, STAY]


def test_backtracking_tries_the_next_cell_when_a_push_fails():
    """A wants B's cell, but B is walled in: A takes its second choice."""
    env = env_of("###\nAB#\n.##")
    prefs = np.array([[RIGHT, DOWN, STAY], [STAY, LEFT, -1]])
    assert shield_actions(env, prefs, np.array([0, 1])).tolist() == [DOWN, STAY]


def test_the_swap_backs_away_and_pulls_the_agent_out_of_a_dead_end():
    """A must get to B's dead end and B past A: pushing B on would jam it, so A backs towards the branch behind
    it and pulls B along into its cell (PIBT's swap); without the swap A waits."""
    world = World(world_from_ascii("..##\n..AB").obstacles, np.array([[1, 2], [1, 3]]), np.array([[1, 3], [1, 0]]))
    env = MAPFEnv(world=world, view_size=3, copy_obs=False)
    env.reset(options={"world": world})
    prefs = distance_preferences(env, np.random.default_rng(0))
    assert shield_actions(env, prefs, np.array([0, 1])).tolist() == [LEFT, LEFT]
    assert shield_actions(env, prefs, np.array([0, 1]), swap=False).tolist() == [STAY, STAY]


def test_the_swap_pulls_even_when_walls_rank_last():
    """B stands at home in the mouth of a pocket, A's goal at its end, with walls around A: A backs away to the
    last cell it can enter and pulls B out (a wall, first in the reversed list, once stopped the pull)."""
    world = World(world_from_ascii("#.##\n#BA.\n##..").obstacles, np.array([[1, 2], [1, 1]]),
                  np.array([[0, 1], [1, 1]]))
    env = MAPFEnv(world=world, view_size=3, copy_obs=False)
    env.reset(options={"world": world})
    prefs = distance_preferences(env, np.random.default_rng(0))
    actions = shield_actions(env, prefs, np.array([0, 1])).tolist()
    assert actions[1] == RIGHT and actions[0] in (RIGHT, DOWN)


def test_the_clear_case_backs_away_and_lets_a_follower_go_first():
    """A stands at the mouth of a dead end, its goal the first cell in; B, beside A, has its goal at the far end.
    Were A to step in, B would follow it and then have to get past it in the dead end (Push and Swap's "clear"
    case of PIBT's swap): so A backs away and pulls B into its cell, and B goes in first. Without the swap A steps
    in and B follows."""
    world = World(world_from_ascii(".B##\n.A..\n..##").obstacles, np.array([[1, 1], [0, 1]]),
                  np.array([[1, 2], [1, 3]]))
    env = MAPFEnv(world=world, view_size=3, copy_obs=False)
    env.reset(options={"world": world})
    prefs = np.array([[RIGHT, STAY, UP, DOWN, LEFT], [DOWN, STAY, LEFT, UP, RIGHT]])
    assert shield_actions(env, prefs, np.array([0, 1])).tolist() == [LEFT, DOWN]
    assert shield_actions(env, prefs, np.array([0, 1]), swap=False).tolist() == [RIGHT, DOWN]
    assert run(env, shielded=True, steps=4)  # B in, A behind it: home in three steps


def run(env: MAPFEnv, shielded: bool, steps: int = 60) -> bool:
    """Shortest-path preferences; shielded: PIBT; else the naive shield (each agent's first choice, refused
    moves become stays by the collision model)."""
    shield = PibtShield(0)
    shield.reset(env)
    rng = np.random.default_rng(0)
    for _ in range(steps):
        prefs = distance_preferences(env, rng)
        actions = shield(env, prefs) if shielded else prefs[:, 0]
        _, _, term, _, info = env.step(actions)
        if shielded:
            assert not info["collisions"].any()
        if term:
            return True
    return False


def world_with_goals(drawing: str, goals: list[list[int]]) -> World:
    world = world_from_ascii(drawing)
    return World(world.obstacles, world.starts, np.array(goals))


def test_a_corridor_with_a_side_pocket_is_passed_where_the_naive_shield_deadlocks():
    """A and B exchange the ends of a corridor; one must wait in the side pocket while the other passes."""
    world = World(world_from_ascii("#######\n####.##\nA.....B\n#######").obstacles,
                  np.array([[2, 0], [2, 6]]), np.array([[2, 6], [2, 0]]))
    for shielded, expected in ((False, False), (True, True)):
        env = MAPFEnv(world=world, view_size=3, copy_obs=False)
        env.reset(options={"world": world})
        assert run(env, shielded) is expected


def test_a_crowd_around_a_goal_gets_home():
    """Four agents stand on their goals around the goal of a fifth, which starts below them: the fifth
    pushes one aside, which then comes back."""
    world = world_with_goals(".....\n..A..\n.D.B.\n..C..\n..E..",
                             [[1, 2], [2, 3], [3, 2], [2, 1], [2, 2]])
    for shielded, expected in ((False, False), (True, True)):
        env = MAPFEnv(world=world, view_size=3, copy_obs=False)
        env.reset(options={"world": world})
        assert run(env, shielded) is expected


def test_bad_preferences_and_orders_are_refused_with_a_message():
    env = env_of("AB.")
    with pytest.raises(ValueError, match="preferences have shape"):
        shield_actions(env, np.zeros((3, 5), dtype=np.int64), np.array([0, 1]))
    with pytest.raises(ValueError, match="outside -1..4"):
        shield_actions(env, np.full((2, 5), 7), np.array([0, 1]))
    with pytest.raises(ValueError, match="not a permutation"):
        shield_actions(env, np.zeros((2, 5), dtype=np.int64), np.array([0, 0]))


def test_priorities_follow_pibt():
    """Agents off their goals gain one per step and come first; an agent home falls back to its start value."""
    env = env_of("A.a\nB.b\nC..")  # C starts on its own goal
    shield = PibtShield(3)
    shield.reset(env)
    base = shield.priority.copy()
    assert len(set(base.tolist())) == 3 and ((0 <= base) & (base < 1)).all()
    shield(env, np.zeros((3, 5), dtype=np.int64))
    assert np.allclose(shield.priority, base + np.array([1, 1, 0]))
    again = PibtShield(3)
    again.reset(env)
    assert np.array_equal(again.priority, base)  # drawn from the episode's seed
