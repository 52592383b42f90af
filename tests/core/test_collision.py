"""Hand-drawn worlds for every case of the collision model (docs/collision-model.md), 2D and 3D."""

import numpy as np
import pytest

from primalctl.core.ascii import world_from_ascii
from primalctl.core.collision import Occupancy

# actions: 0 stay, 1 +axis0 (down a row), 2 -axis0 (up), 3 +axis1 (right), 4 -axis1 (left), 5 +axis2, 6 -axis2
STAY, DOWN, UP, RIGHT, LEFT, ZUP, ZDOWN = range(7)


def step(drawing: str, actions: list[int], collision_system: str = "block_both"):
    world = world_from_ascii(drawing)
    grid = world.padded()
    occ = Occupancy(grid, grid.cells(world.starts), collision_system)
    res = occ.apply_actions(np.array(actions))
    return world.starts, occ.positions(), res.collided.astype(bool).tolist(), res.moved.astype(bool).tolist(), occ


def test_move_into_wall_is_refused():
    starts, after, collided, moved, _ = step("A#.", [RIGHT])
    assert collided == [True] and moved == [False]
    np.testing.assert_array_equal(after, starts)


def test_move_off_the_map_is_refused():
    _, after, collided, _, _ = step("A..", [LEFT])
    assert collided == [True]
    assert after.tolist() == [[0, 0]]


def test_two_agents_entering_the_same_cell_are_both_refused():
    _, after, collided, _, _ = step("A.B", [RIGHT, LEFT])
    assert collided == [True, True]
    assert after.tolist() == [[0, 0], [0, 2]]


def test_moving_onto_a_standing_agent_is_refused_and_the_standing_agent_is_not():
    _, after, collided, _, _ = step("AB.", [RIGHT, STAY])
    assert collided == [True, False]
    assert after.tolist() == [[0, 0], [0, 1]]


def test_swap_is_refused():
    _, after, collided, _, _ = step("AB", [RIGHT, LEFT])
    assert collided == [True, True]
    assert after.tolist() == [[0, 0], [0, 1]]


def test_following_into_a_vacated_cell_is_allowed():
    _, after, collided, moved, _ = step("AB.", [RIGHT, RIGHT])
    assert collided == [False, False] and moved == [True, True]
    assert after.tolist() == [[0, 1], [0, 2]]


def test_chain_of_followers_is_blocked_back_from_the_head():
    # C's move into the wall is refused, so B cannot enter C's cell, so A cannot enter B's.
    _, after, collided, moved, _ = step("ABC#", [RIGHT, RIGHT, RIGHT])
    assert collided == [True, True, True] and moved == [False, False, False]
    assert after.tolist() == [[0, 0], [0, 1], [0, 2]]


def test_long_chain_follows_its_head():
    _, after, collided, _, _ = step("ABCDE.", [RIGHT] * 5)
    assert collided == [False] * 5
    assert after[:, 1].tolist() == [1, 2, 3, 4, 5]


def test_chain_blocked_by_contested_cell():
    # A at (0,2) and B at (1,3) both want the free cell (0,3): both refused; C at (2,3) follows B into
    # (1,3), but B stays, so C is refused too.
    drawing = """
    ..A..
    ...B.
    ...C.
    """
    _, after, collided, _, _ = step(drawing, [RIGHT, UP, UP])
    assert collided == [True, True, True]


def test_chain_around_a_corner_moves():
    # Unit moves on a grid cannot close a cycle of three (the grid is bipartite); the smallest rotation
    # has four agents. A right into B, B down into C, C left into the free (1,0): a chain, all move.
    drawing = """
    AB
    .C
    """
    _, after, collided, _, _ = step(drawing, [RIGHT, DOWN, LEFT])
    assert collided == [False, False, False]
    assert after.tolist() == [[0, 1], [1, 1], [1, 0]]


def test_four_agent_rotation_is_refused_entirely():
    drawing = """
    AB
    DC
    """
    # A right, B down, C left, D up: every agent enters the cell of the next: a rotation cycle.
    starts, after, collided, moved, _ = step(drawing, [RIGHT, DOWN, LEFT, UP])
    assert collided == [True] * 4 and moved == [False] * 4
    np.testing.assert_array_equal(after, starts)


def test_rotation_blocks_its_follower():
    drawing = """
    AB.
    DCE
    """
    # A,B,C,D rotate (refused); E moves left into C's cell: C stays, so E is refused too.
    _, _, collided, _, _ = step(drawing, [RIGHT, DOWN, LEFT, UP, LEFT])
    assert collided == [True] * 5


def test_four_cycle_in_3d_is_refused():
    drawing = """
    AB
    ..

    DC
    ..
    """
    # layer 0: A (0,0,0), B (0,1,0); layer 1: D (0,0,1), C (0,1,1).
    # A +axis1 -> B's cell, B +axis2 -> C's cell, C -axis1 -> D's cell, D -axis2 -> A's cell: 4-cycle in 3D.
    starts, after, collided, _, _ = step(drawing, [RIGHT, ZUP, LEFT, ZDOWN])
    assert collided == [True] * 4
    np.testing.assert_array_equal(after, starts)


def test_3d_chain_with_free_head_moves():
    drawing = """
    A.
    ..

    B.
    C.
    """
    # A (0,0,0) moves +axis2 into B (0,0,1); B moves +axis0 into C (1,0,1); C moves -axis2 to (1,0,0).
    _, after, collided, _, _ = step(drawing, [ZUP, DOWN, ZDOWN])
    assert collided == [False] * 3
    assert after.tolist() == [[0, 0, 1], [1, 0, 1], [1, 0, 0]]


def test_3d_wall_and_swap():
    drawing = """
    AB

    #.
    """
    _, _, collided, _, _ = step(drawing, [ZUP, STAY])
    assert collided == [True, False]
    _, _, collided, _, _ = step(drawing, [RIGHT, LEFT])
    assert collided == [True, True]


def test_occupancy_map_follows_the_agents():
    _, after, _, _, occ = step("AB.", [RIGHT, RIGHT])
    flat = occ.occ.ravel()
    assert flat[occ.cells].tolist() == [1, 2]
    assert int((flat != 0).sum()) == 2


def test_out_of_range_action_is_an_error():
    world = world_from_ascii("A.")
    occ = Occupancy(world.padded(), world.padded().cells(world.starts))
    with pytest.raises(ValueError, match="action 5 of agent 0 is outside 0..4"):
        occ.apply_actions(np.array([5]))


def test_three_cycle_rule_of_the_model():
    # With unit moves a 3-cycle cannot happen on a grid (it is bipartite), but the model's cycle rule is
    # general: drive it with target cells directly (a diagonal closes the triangle).
    world = world_from_ascii("""
    AB
    .C
    """)
    grid = world.padded()
    occ = Occupancy(grid, grid.cells(world.starts))
    targets = grid.cells(np.array([[0, 1], [1, 1], [0, 0]]))  # A->B, B->C, C->A
    res = occ.apply_targets(targets)
    assert res.collided.tolist() == [1, 1, 1]
    np.testing.assert_array_equal(occ.positions(), world.starts)


def test_three_cycle_with_a_tail_blocks_the_tail():
    world = world_from_ascii("""
    AB.
    .CD
    """)
    grid = world.padded()
    occ = Occupancy(grid, grid.cells(world.starts))
    # A->B, B->C, C->A (cycle), D->C's cell (tail): all four stay.
    targets = grid.cells(np.array([[0, 1], [1, 1], [0, 0], [1, 1]]))
    res = occ.apply_targets(targets)
    assert res.collided.tolist() == [1, 1, 1, 1]


# -- the "priority" collision system: the lowest-index mover takes a cell that only movers claim ----------

def test_priority_gives_a_contested_cell_to_the_first_agent():
    _, after, collided, moved, _ = step("A.B", [RIGHT, LEFT], "priority")
    assert collided == [False, True] and moved == [True, False]
    assert after.tolist() == [[0, 1], [0, 2]]
    _, after, collided, _, _ = step("B.A", [LEFT, RIGHT], "priority")  # by index (A), not by position
    assert collided == [False, True] and after.tolist() == [[0, 1], [0, 0]]


def test_priority_still_refuses_a_cell_someone_stays_on_and_swaps_and_rotations():
    _, _, collided, _, _ = step("AB.", [RIGHT, STAY], "priority")
    assert collided == [True, False]
    _, _, collided, _, _ = step("AB", [RIGHT, LEFT], "priority")
    assert collided == [True, True]
    _, _, collided, _, _ = step("AB\nDC", [RIGHT, DOWN, LEFT, UP], "priority")
    assert collided == [True] * 4


def test_priority_winner_lets_its_followers_through_and_the_losers_chain_is_blocked():
    # A (0,2) and B (1,3) both want (0,3): A wins; C follows B, who lost, so C is refused too.
    drawing = """
    ..A..
    ...B.
    ...C.
    """
    _, after, collided, _, _ = step(drawing, [RIGHT, UP, UP], "priority")
    assert collided == [False, True, True]
    assert after.tolist() == [[0, 3], [1, 3], [2, 3]]
    # three claimants of one cell: only the first moves
    drawing = """
    .B.
    A.C
    """
    _, after, collided, _, _ = step(drawing, [RIGHT, DOWN, LEFT], "priority")
    assert collided == [False, True, True] and after.tolist() == [[1, 1], [0, 1], [1, 2]]


# PRIMAL's test protocol: one agent at a time in index order (A is agent 0), each against the cells as the
# agents before it left them.
def test_sequential_a_later_agent_follows_a_lower_index_into_the_cell_it_left():
    _, after, collided, moved, _ = step("BA.", [RIGHT, RIGHT], "sequential")
    assert collided == [False, False] and moved == [True, True]
    assert after.tolist() == [[0, 2], [0, 1]]


def test_sequential_an_earlier_agent_is_blocked_by_a_higher_index_that_has_not_moved_yet():
    _, after, collided, moved, _ = step("AB.", [RIGHT, RIGHT], "sequential")
    assert collided == [True, False] and moved == [False, True]
    assert after.tolist() == [[0, 0], [0, 2]]
    _, after, collided, _, _ = step("AB.", [RIGHT, RIGHT])  # all at once, A follows B
    assert collided == [False, False] and after.tolist() == [[0, 1], [0, 2]]


def test_sequential_a_contested_cell_goes_to_the_first_in_index_order():
    _, after, collided, _, _ = step("A.B", [RIGHT, LEFT], "sequential")
    assert collided == [False, True] and after.tolist() == [[0, 1], [0, 2]]
    _, after, collided, _, _ = step("B.A", [LEFT, RIGHT], "sequential")  # A, agent 0, on the right
    assert collided == [False, True] and after.tolist() == [[0, 1], [0, 0]]


def test_sequential_never_swaps_or_rotates_and_walls_still_refuse():
    _, after, collided, _, _ = step("AB", [RIGHT, LEFT], "sequential")
    assert collided == [True, True] and after.tolist() == [[0, 0], [0, 1]]
    drawing = """
    AB
    DC
    """
    _, after, collided, _, _ = step(drawing, [RIGHT, DOWN, LEFT, UP], "sequential")
    assert collided == [True, True, True, True]
    _, after, collided, _, occ = step("A#B.", [RIGHT, RIGHT], "sequential")
    assert collided == [True, False] and after.tolist() == [[0, 0], [0, 3]]
    assert occ.occ.ravel()[occ.cells].tolist() == [1, 2]  # the map of who stands where kept in step


def test_sequential_chain_moves_head_first_in_index_order():
    # C is the head (agent 2), so A and B find their targets held: only C moves; reversed, the whole chain moves
    _, after, collided, _, _ = step("ABC.", [RIGHT, RIGHT, RIGHT], "sequential")
    assert collided == [True, True, False] and after.tolist() == [[0, 0], [0, 1], [0, 3]]
    _, after, collided, _, _ = step("CBA.", [RIGHT, RIGHT, RIGHT], "sequential")
    assert collided == [False, False, False] and after.tolist() == [[0, 3], [0, 2], [0, 1]]


def test_unknown_collision_system_is_an_error():
    world = world_from_ascii("A.")
    with pytest.raises(ValueError, match="collision_system: 'first' is not one of block_both, priority, sequential"):
        Occupancy(world.padded(), world.padded().cells(world.starts), "first")
