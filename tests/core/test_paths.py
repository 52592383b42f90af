"""The path validator (core.paths): one hand-drawn plan per rejection, 2D and 3D, valid plans, and agreement with the
collision model the environment steps with (core.collision.Occupancy, docs/collision-model.md)."""

import itertools

import numpy as np
import pytest

from primalctl.core.ascii import world_from_ascii
from primalctl.core.collision import COLLISION_SYSTEMS, Occupancy
from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.core.grid import action_deltas
from primalctl.core.paths import REASONS, validate_paths
from primalctl.core.world import World

# actions: 0 stay, 1 +axis0 (down a row), 2 -axis0 (up), 3 +axis1 (right), 4 -axis1 (left), 5 +axis2, 6 -axis2
STAY, DOWN, UP, RIGHT, LEFT, ZUP, ZDOWN = range(7)

SQUARE = """
AB
DC
"""
CUBE_FACE = """
AB
..

DC
..
"""  # A (0,0,0), B (0,1,0), D (0,0,1), C (0,1,1): a square in the plane x = 0


def walk(world: World, *steps: list[int]) -> np.ndarray:
    """Paths (T+1, N, D) from the world's starts, each step one action per agent, taken as planned (unresolved)."""
    deltas = action_deltas(world.dim)
    paths = [world.starts]
    for actions in steps:
        paths.append(paths[-1] + deltas[actions])
    return np.stack(paths)


def judge(drawing: str, *steps: list[int], require_goals: bool = False):
    world = world_from_ascii(drawing)
    return validate_paths(world, walk(world, *steps), require_goals=require_goals)


def rejected(report, reason: str, step: int, agents: tuple[int, ...]) -> None:
    assert not report.valid and report.reason == reason, str(report)
    assert (report.step, report.agents) == (step, agents), str(report)
    assert report.sum_of_costs == report.makespan == -1 and not report.reached


# --- rejections, one each ---------------------------------------------------------------------------------------

def test_two_agents_entering_one_cell_is_a_shared_cell():
    report = judge("A.B", [RIGHT, LEFT])
    rejected(report, "shared_cell", 0, (0, 1))
    assert report.problem == (
        "collision at step 0: agent 0 and agent 1 end it on the same cell (0, 1) (a vertex conflict)"
    )


def test_entering_the_cell_of_an_agent_that_stays_is_a_shared_cell():
    rejected(judge("AB.", [RIGHT, STAY]), "shared_cell", 0, (0, 1))
    rejected(judge("A.\n..\n\nB.\n..", [ZUP, STAY]), "shared_cell", 0, (0, 1))  # 3D, along axis 2


def test_three_agents_on_one_cell_are_named_together():
    report = judge(".A.\nB.C", [STAY] * 3, [DOWN, RIGHT, LEFT])
    rejected(report, "shared_cell", 1, (0, 1, 2))
    assert "agent 0, agent 1 and agent 2 end it on the same cell (1, 1)" in report.problem


def test_agents_that_start_on_one_cell_of_an_unchecked_world_collide_at_the_start():
    world = World(np.zeros((1, 3), bool), np.array([[0, 1], [0, 1]]), np.array([[0, 0], [0, 2]]))
    report = validate_paths(world, world.starts[None], require_goals=False)
    rejected(report, "shared_cell", 0, (0, 1))
    assert report.problem == "collision at the start: agent 0 and agent 1 start on the cell (0, 1)"


def test_agents_that_start_off_the_map_or_on_an_obstacle_of_an_unchecked_world_are_named():
    obstacles = np.array([[False, True]])
    for start, reason, problem in (([0, 1], "wall", "agent 0 starts on the obstacle (0, 1)"),
                                   ([0, 2], "off_map", "agent 0 starts off the map at (0, 2)")):
        world = World(obstacles, np.array([start]), np.array([[0, 0]]))
        report = validate_paths(world, world.starts[None], require_goals=False)
        rejected(report, reason, 0, (0,))
        assert report.problem == problem


def test_a_swap_is_an_edge_conflict():
    report = judge("AB", [RIGHT, LEFT])
    rejected(report, "swap", 0, (0, 1))
    assert report.problem == (
        "collision at step 0: agent 0 and agent 1 swap the cells (0, 0) and (0, 1) (an edge conflict)"
    )
    rejected(judge(".B.\n.A.", [STAY, STAY], [UP, DOWN]), "swap", 1, (0, 1))  # at step 1, along axis 0
    rejected(judge("A.\n..\n\nB.\n..", [ZUP, ZDOWN]), "swap", 0, (0, 1))  # 3D, along axis 2


def test_a_rotation_of_four_is_refused():
    report = judge(SQUARE, [RIGHT, DOWN, LEFT, UP])
    rejected(report, "rotation", 0, (0, 1, 2, 3))
    assert report.problem == (
        "collision at step 0: agent 0, agent 1, agent 2 and agent 3 rotate through (0, 0), (0, 1), (1, 1), (1, 0), "
        "each entering the cell the next one leaves (a rotation, which the collision model refuses)"
    )
    rejected(judge(SQUARE, [DOWN, LEFT, UP, RIGHT]), "rotation", 0, (0, 3, 2, 1))  # the other way round


def test_a_rotation_in_3d_and_a_longer_one_are_refused():
    # A +axis1 into B's cell, B +axis2 into C's, C -axis1 into D's, D -axis2 into A's
    rejected(judge(CUBE_FACE, [RIGHT, ZUP, LEFT, ZDOWN]), "rotation", 0, (0, 1, 2, 3))
    ring = """
    ABC
    FED
    """  # six agents round a 2x3 ring
    rejected(judge(ring, [RIGHT, RIGHT, DOWN, LEFT, LEFT, UP]), "rotation", 0, (0, 1, 2, 3, 4, 5))


def test_a_rotation_is_named_at_its_step_and_a_follower_into_it_shares_a_cell():
    rejected(judge(SQUARE, [STAY] * 4, [RIGHT, DOWN, LEFT, UP]), "rotation", 1, (0, 1, 2, 3))
    # E follows D into D's cell as D leaves it, but C enters that cell too: every cell of a cycle is taken
    rejected(judge("AB\nDC\nE.", [RIGHT, DOWN, LEFT, UP, UP]), "shared_cell", 0, (2, 4))


def test_a_move_into_an_obstacle_is_a_wall():
    report = judge("A#.", [RIGHT])
    rejected(report, "wall", 0, (0,))
    assert report.problem == "agent 0 enters the obstacle (0, 1) at step 0"
    report = judge("A.\n..\n\n#.\n..", [ZUP])  # 3D, along axis 2
    rejected(report, "wall", 0, (0,))
    assert report.problem == "agent 0 enters the obstacle (0, 0, 1) at step 0"


def test_a_move_off_the_map_is_off_the_map():
    report = judge(".A", [STAY], [RIGHT])
    rejected(report, "off_map", 1, (0,))
    assert report.problem == "agent 0 leaves the map at step 1: (0, 2)"
    rejected(judge("A.", [UP]), "off_map", 0, (0,))
    report = judge("A.\n..\n\n..\n..", [ZDOWN])  # 3D, below layer 0
    rejected(report, "off_map", 0, (0,))
    assert report.problem == "agent 0 leaves the map at step 0: (0, 0, -1)"
    rejected(judge("A.\n..\n\n..\n..", [ZUP], [ZUP]), "off_map", 1, (0,))  # above the top layer


def test_a_longer_or_diagonal_move_is_a_jump():
    world = world_from_ascii("A..\n...")
    for to in ([0, 2], [1, 1]):  # two cells along one axis; one cell along each of two
        report = validate_paths(world, np.array([[[0, 0]], [to]]), require_goals=False)
        rejected(report, "jump", 0, (0,))
        assert report.problem == f"agent 0 jumps from (0, 0) to ({to[0]}, {to[1]}) at step 0"
    world = world_from_ascii("A.\n..\n\n..\n..\n\n..\n..")
    for to in ([0, 0, 2], [1, 0, 1], [1, 1, 1]):  # 3D: along axis 2, and across axes
        rejected(validate_paths(world, np.array([[[0, 0, 0]], [to]]), require_goals=False), "jump", 0, (0,))


def test_a_jump_is_named_before_what_it_lands_on():
    # the jump lands on an obstacle two cells away and off the map's far side: named as the jump it is
    world = world_from_ascii("A.#")
    rejected(validate_paths(world, np.array([[[0, 0]], [[0, 2]]]), require_goals=False), "jump", 0, (0,))
    rejected(validate_paths(world, np.array([[[0, 0]], [[0, 5]]]), require_goals=False), "jump", 0, (0,))


def test_a_wrong_start_is_named():
    world = world_from_ascii("A.b\nB.a")
    paths = walk(world, [RIGHT, RIGHT])
    paths[:, 1] = paths[:, 1] - [1, 0]  # agent 1 planned from the row above its start
    report = validate_paths(world, paths, require_goals=False)
    rejected(report, "start", 0, (1,))
    assert report.problem == "agent 1 starts at (0, 0), not at its start (1, 0)"


def test_a_goal_not_held_at_the_end_is_named_unless_goals_are_not_required():
    # A reaches its goal at step 1 and leaves it at step 2
    report = judge("A.a.", [RIGHT], [RIGHT], [RIGHT], require_goals=True)
    rejected(report, "goal", 3, (0,))
    assert report.problem == "agent 0 ends at (0, 3), not on its goal (0, 2)"
    partial = judge("A.a.", [RIGHT], [RIGHT], [RIGHT])
    assert partial.valid and not partial.reached and partial.sum_of_costs == 4  # off its goal at t = 3


def test_paths_of_the_wrong_shape_are_named():
    world = world_from_ascii("AB")
    for paths in (np.zeros((2, 3, 2)), np.zeros((2, 2, 3)), np.zeros((2, 2)), np.zeros((0, 2, 2))):
        report = validate_paths(world, paths)
        rejected(report, "shape", -1, ())
        assert report.problem == f"paths have shape {paths.shape}, expected (T+1, 2, 2)"


def test_the_earliest_problem_is_named_and_at_one_step_in_the_models_order():
    world = world_from_ascii("AB..")
    paths = walk(world, [STAY, STAY], [RIGHT, LEFT], [STAY, STAY])  # a swap at step 1
    paths[3, 0] = [0, 3]  # and a jump at step 2
    rejected(validate_paths(world, paths, require_goals=False), "swap", 1, (0, 1))
    world = world_from_ascii("A.B.")  # A jumps onto B, who stays: a jump before a shared cell
    rejected(validate_paths(world, np.array([[[0, 0], [0, 2]], [[0, 2], [0, 2]]]), require_goals=False),
             "jump", 0, (0,))
    # A and B both enter (0, 1), C enters the obstacle: the wall (rule 1) before the shared cell (rule 2)
    rejected(judge("A.B#C", [RIGHT, LEFT, LEFT]), "wall", 0, (2,))
    assert set(REASONS) == {"shape", "start", "jump", "off_map", "wall", "shared_cell", "swap", "rotation", "goal"}


# --- valid plans ------------------------------------------------------------------------------------------------

def test_a_chain_may_follow_its_head_in_either_index_order():
    for drawing in ("ABCDE.", "EDCBA.", "CAEBD."):  # the simultaneous model: following is order-free
        report = judge(drawing, [RIGHT] * 5)
        assert report.valid, (drawing, str(report))


def test_a_chain_may_turn_a_corner_and_follow_in_3d():
    assert judge("AB\n.C", [RIGHT, DOWN, LEFT]).valid  # three of the square, its fourth cell free
    assert judge("A.\n..\n\nB.\nC.", [ZUP, DOWN, ZDOWN]).valid  # 3D: A into B's cell, B into C's, C down


def test_a_valid_plan_reports_its_costs():
    # A walks down to its goal; B waits a step, then goes round to its goal
    drawing = """
    A.b
    .B.
    a..
    """
    world = world_from_ascii(drawing)
    report = validate_paths(world, walk(world, [DOWN, STAY], [DOWN, RIGHT], [STAY, UP], [STAY, STAY]))
    assert report.valid and report.reached and report.reason == "" and report.step == -1
    assert (report.sum_of_costs, report.makespan) == (2 + 3, 3)
    assert str(report) == "valid: sum of costs 5, makespan 3"


def test_a_plan_of_only_the_starts_and_a_world_without_agents_are_valid():
    world = world_from_ascii("A.")
    assert validate_paths(world, world.starts[None]).valid
    empty = World(np.zeros((2, 2), bool), np.zeros((0, 2), int), np.zeros((0, 2), int))
    assert validate_paths(empty, np.zeros((3, 0, 2), int)).valid


# --- agreement with the collision model -------------------------------------------------------------------------

def agree(world: World, actions: np.ndarray, seen: set, systems: tuple[str, ...] = ("block_both",)) -> None:
    """One joint move from the world's starts: the validator accepts the planned move exactly when the model
    (block_both, the environment's default) refuses none of it, every agent it names in a collision was refused
    there if it moved, and what each of ``systems`` makes of the move validates."""
    grid = world.padded()
    planned = world.starts + action_deltas(world.dim)[actions]
    report = validate_paths(world, np.stack([world.starts, planned]), require_goals=False)
    seen.add(report.reason)
    for system in systems:
        occ = Occupancy(grid, grid.cells(world.starts), system)
        collided = occ.apply_actions(actions).collided.astype(bool)
        if system == "block_both":
            assert report.valid is not collided.any(), (actions.tolist(), str(report))
            movers = [a for a in report.agents if actions[a] != STAY]
            assert collided[movers].all(), (actions.tolist(), str(report))
        after = validate_paths(world, np.stack([world.starts, occ.positions()]), require_goals=False)
        assert after.valid, (system, actions.tolist(), str(after))


@pytest.mark.parametrize("drawing", [SQUARE, "AB.\nDC#"])
def test_every_joint_move_of_a_tiny_world_is_judged_as_the_model_judges_it(drawing):
    world = world_from_ascii(drawing)
    seen: set = set()
    for actions in itertools.product(range(5), repeat=world.num_agents):
        agree(world, np.array(actions), seen)
    assert {"", "off_map", "shared_cell", "swap", "rotation"} <= seen
    assert "wall" in seen or drawing == SQUARE


def test_joint_moves_of_a_tiny_3d_world_are_judged_as_the_model_judges_them():
    world, rng = world_from_ascii(CUBE_FACE), np.random.default_rng(3)
    seen: set = set()
    every = np.array(list(itertools.product(range(7), repeat=4)))  # 2401 joint moves, a sixth of them drawn
    for actions in [np.array([RIGHT, ZUP, LEFT, ZDOWN]), *rng.permutation(every)[:400]]:
        agree(world, actions, seen)
    assert {"", "off_map", "shared_cell", "swap", "rotation"} <= seen


def test_random_joint_moves_in_crowded_worlds_are_judged_as_the_model_judges_them():
    rng = np.random.default_rng(42)
    seen: set = set()
    for trial in range(200):
        dim = 2 + trial % 2
        size = int(rng.integers(3, 6)) if dim == 2 else 3
        world = random_world(rng, dim, size, 0.2, int(rng.integers(2, size**dim // 2 + 1)))
        stay = rng.random()  # some moves nearly all stays, some all moves
        actions = np.where(rng.random(world.num_agents) < stay, STAY, rng.integers(1, 2 * dim + 1, world.num_agents))
        agree(world, actions, seen, COLLISION_SYSTEMS)
    assert {"", "off_map", "wall", "shared_cell", "swap"} <= seen


def test_random_episodes_of_the_environment_validate():
    rng = np.random.default_rng(7)
    for k in range(6):
        dim, system = 2 + k % 2, COLLISION_SYSTEMS[k % 3]
        env = MAPFEnv(dim=dim, size=5 if dim == 2 else 3, density=0.2, num_agents=6, view_size=3, copy_obs=False,
                      collision_system=system)
        env.reset(seed=k)
        positions = [env.positions]
        for _ in range(30):
            _, _, term, trunc, _ = env.step(rng.integers(0, 2 * dim + 1, 6))
            positions.append(env.positions)
            if term or trunc:
                break
        report = validate_paths(env.world, np.stack(positions), require_goals=bool(term))
        assert report.valid and report.reached is bool(term), (k, str(report))
