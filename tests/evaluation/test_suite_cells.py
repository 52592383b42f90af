"""PRIMAL's suite grid against the published CSV, step limits, the team-fit rule, world sources."""

import numpy as np
import pytest

from primalctl.errors import WorldError
from primalctl.evaluation.cells import Cell, fit_world, generated_cell, step_limit
from primalctl.evaluation.errors import EvaluationError
from primalctl.evaluation.published import published_success, published_table
from primalctl.evaluation.sources import WorldRequest, build_cells
from primalctl.evaluation.suite import primal_suite


def test_suite_has_primals_cells_and_the_csv_covers_all_but_the_hidden_ones():
    cells = {(c.size, c.density, c.agents) for c in primal_suite()}
    assert len(cells) == 4 * (4 + 6 + 8 + 9 + 9)
    assert max(a for s, _, a in cells if s == 10) == 32 and max(a for s, _, a in cells if s == 40) == 512
    table = set(published_table())
    assert table <= cells
    assert cells - table == {(80, 0.3, 16), (160, 0.3, 4), (160, 0.3, 8)}


def test_suite_cut_down():
    cells = primal_suite(max_size=20, max_agents=8)
    assert {(c.size, c.agents) for c in cells} == {(10, 4), (10, 8), (20, 4), (20, 8)}
    assert len(primal_suite(dim=3)) == 4 * (4 + 6 + 8)


def test_step_limits_by_size():
    assert [step_limit((s, s)) for s in (10, 20, 40, 80, 160)] == [256, 256, 256, 384, 512]
    # beyond PRIMAL's grid it grows with the world, as 512 steps per 318 of the empty world's longest path
    assert [step_limit((s, s)) for s in (161, 320, 500)] == [516, 1028, 1607]
    assert step_limit((500, 40)) == max(512, -(-512 * 538 // 318)) == 867
    assert step_limit((200, 200, 200)) == 962  # 3D: the longest path of a cube is three sides long


def test_a_maps_step_limit_grows_with_its_longest_path():
    """A map keeps PRIMAL's limit when its longest shortest path is no longer than the empty world's, and gets
    proportionally more steps when its corridors wind (the shipped maze: 298 steps against 64 across)."""
    from pathlib import Path

    from primalctl.core.ascii import world_from_ascii
    from primalctl.core.grid import PaddedGrid
    from primalctl.core.world import longest_shortest_path, map_step_limit

    assert longest_shortest_path(PaddedGrid(np.zeros((10, 20), bool), 1)) == 9 + 19
    snake = world_from_ascii("....\n###.\n....\n.###\n....").obstacles  # one corridor of 14 cells
    assert longest_shortest_path(PaddedGrid(snake, 1)) == 13
    walled = np.zeros((5, 30), bool)
    walled[:, 3] = True  # two components: 5x3 (diameter 6) and 5x26 (diameter 29)
    assert longest_shortest_path(PaddedGrid(walled, 1)) == 29
    assert longest_shortest_path(PaddedGrid(np.ones((3, 3), bool), 1)) == 0
    assert map_step_limit(PaddedGrid(np.zeros((40, 40), bool), 1)) == 256 == step_limit((40, 40))
    assert map_step_limit(PaddedGrid(snake, 1)) == -(-256 * 13 // 7)
    maze = build_cells(WorldRequest(map=Path("maze-33x33"), agents=4, episodes=1))[0][0].cell
    warehouse = build_cells(WorldRequest(map=Path("warehouse-48x32"), agents=4, episodes=1))[0][0].cell
    assert (maze.max_steps, warehouse.max_steps) == (1192, 256)
    given = build_cells(WorldRequest(map=Path("maze-33x33"), agents=4, episodes=1, max_steps=300))[0][0].cell
    assert given.max_steps == 300  # --max-steps still overrides it


def test_world_fit_for_a_thousand_agents():
    assert fit_world(2, 1000) == (160, 0.0)
    assert fit_world(3, 1000) == (32, 0.1)
    assert fit_world(2, 4) == (10, 0.0) and fit_world(2, 8) == (20, 0.0)
    assert fit_world(2, 5000)[0] == 354


def test_published_success_only_for_2d_random_cells():
    assert published_success(Cell(2, (40, 40), 0.2, 128, 256)) == 0.49
    assert published_success(Cell(3, (40, 40, 40), 0.2, 128, 256)) is None
    assert published_success(Cell(2, (40, 40), 0.2, 128, 256, "map", "x.map")) is None
    assert published_success(Cell(2, (40, 40), 0.15, 128, 256)) is None


def test_generated_worlds_are_reproducible_and_match_gen_maps_seeding():
    a = generated_cell(2, 10, 0.2, 4, 3, seed=5)
    b = generated_cell(2, 10, 0.2, 4, 3, seed=5)
    for wa, wb in zip(a.worlds, b.worlds, strict=True):
        np.testing.assert_array_equal(wa.obstacles, wb.obstacles)
        np.testing.assert_array_equal(wa.starts, wb.starts)
    assert a.cell.max_steps == 256 and a.cell.size == 10


def test_build_cells_notes_the_world_it_chose():
    cells, note = build_cells(WorldRequest(agents=30, episodes=1))
    assert cells[0].cell.shape == (40, 40) and cells[0].cell.density == 0.0
    assert note.startswith("world chosen for 30 agents: 2D 40x40, density 0.0")
    cells, note = build_cells(WorldRequest(size=12, agents=3, episodes=2))
    assert note is None and cells[0].cell.density == 0.1 and len(cells[0].worlds) == 2


@pytest.mark.parametrize("request_, match", [
    (WorldRequest(), "give --agents"),
    (WorldRequest(suite="primal", agents=4), "sets sizes"),
    (WorldRequest(suite="nope"), "not one of"),
    (WorldRequest(suite="primal", suite_max_size=5), "leave no cell"),
    (WorldRequest(dim=4, agents=2), "--dim 4"),
    (WorldRequest(agents=0), "--agents 0"),
])
def test_bad_requests(request_, match):
    with pytest.raises(EvaluationError, match=match):
        build_cells(request_)


def test_more_agents_than_free_cells():
    with pytest.raises(WorldError, match="do not fit"):
        build_cells(WorldRequest(size=5, density=0.2, agents=30))
