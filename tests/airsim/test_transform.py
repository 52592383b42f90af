import numpy as np
import pytest

from primalctl.airsim import ExportError, GridFrame, to_local, to_world


def test_3d_known_cells_map_to_cell_centres_with_up_as_negative_down():
    frame = GridFrame(3, cell_size=2.0)
    assert frame.to_ned([0, 0, 0]) == pytest.approx([1.0, 1.0, -1.0])
    assert frame.to_ned([3, 1, 2]) == pytest.approx([7.0, 3.0, -5.0])
    # one cell up (+k) is cell_size metres more negative z
    assert frame.to_ned([3, 1, 3])[2] - frame.to_ned([3, 1, 2])[2] == pytest.approx(-2.0)


def test_2d_known_cells_fly_at_the_altitude_with_origin_offset():
    frame = GridFrame(2, cell_size=2.0, origin=(10.0, -4.0, 0.0), altitude=5.0)
    assert frame.to_ned([3, 1]) == pytest.approx([17.0, -1.0, -5.0])
    assert frame.to_ned(np.array([[0, 0], [1, 2]])) == pytest.approx(
        np.array([[11.0, -3.0, -5.0], [13.0, 1.0, -5.0]])
    )


def test_matrix_is_the_documented_one():
    m = GridFrame(3, cell_size=2.0, origin=(10.0, -4.0, -1.0)).matrix
    expected = [[2, 0, 0, 11], [0, 2, 0, -3], [0, 0, -2, -2], [0, 0, 0, 1]]
    assert m == pytest.approx(np.array(expected, dtype=float))


def test_round_trip_cells_to_ned_and_back():
    rng = np.random.default_rng(0)
    for dim in (2, 3):
        frame = GridFrame(dim, cell_size=1.5, origin=(3.0, -2.0, -0.5), altitude=4.0)
        cells = rng.integers(0, 20, size=(50, dim))
        ned = frame.to_ned(cells)
        assert np.array_equal(frame.to_cell(ned), cells)
        assert frame.from_ned(ned) == pytest.approx(cells.astype(float))
        assert frame.to_cell(ned + 0.3) == pytest.approx(cells)  # nearest centre


def test_spawn_is_ground_below_the_start_and_local_is_world_minus_spawn():
    frame = GridFrame(3)
    spawn = frame.ground([3, 1, 2])
    assert spawn == pytest.approx([7.0, 3.0, 0.0])
    local = to_local(frame.to_ned([3, 2, 2]), spawn)
    assert local == pytest.approx([0.0, 2.0, -5.0])  # one cell east, 5 m up, from its own spawn
    assert to_world(local, spawn) == pytest.approx(frame.to_ned([3, 2, 2]))


def test_paper_rotation_product_gives_the_documented_correction():
    """Eq. 11: A_x(-pi/2) A_z(-pi/2) T(0,-l,-l) (docs/coordinates.md lists the printed typos)."""

    def rot_x(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])

    def rot_z(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])

    length = 2.0
    shift = np.eye(4)
    shift[:3, 3] = [0, -length, -length]
    product = rot_x(-np.pi / 2) @ rot_z(-np.pi / 2) @ shift
    corrected = [[0, 1, 0, -length], [0, 0, 1, -length], [1, 0, 0, 0], [0, 0, 0, 1]]
    assert np.allclose(product, corrected)


def test_bad_frames_are_refused_with_the_fix():
    with pytest.raises(ExportError, match="cell size must be positive"):
        GridFrame(3, cell_size=0.0)
    with pytest.raises(ExportError, match="altitude"):
        GridFrame(2, altitude=-1.0)
