import csv
import json

import numpy as np
import pytest

from primalctl.airsim import ExportError, export_airsim, plan_from_dict
from primalctl.airsim.dryrun import describe_plan
from primalctl.airsim.transform import GridFrame
from primalctl.errors import PrimalError
from tests.airsim.scenes import head_on_2d, lanes_2d, lanes_3d


def test_settings_json_has_every_vehicle_spawned_on_the_ground_below_its_start(tmp_path):
    world, paths = lanes_3d()
    export_airsim(world, paths, tmp_path / "out")
    settings = json.loads((tmp_path / "out" / "settings.json").read_text())
    assert settings["SettingsVersion"] == 1.2
    assert settings["SimMode"] == "Multirotor"
    assert list(settings["Vehicles"]) == ["Drone1", "Drone2", "Drone3"]
    for n, (_name, vehicle) in enumerate(settings["Vehicles"].items()):
        i, j, _ = paths[0, n]
        assert vehicle["VehicleType"] == "SimpleFlight"
        assert (vehicle["X"], vehicle["Y"], vehicle["Z"]) == (2.0 * i + 1.0, 2.0 * j + 1.0, 0.0)


def test_settings_version_2_for_cosys_airsim_and_bad_version_refused(tmp_path):
    world, paths = lanes_2d()
    export_airsim(world, paths, tmp_path / "out", settings_version=2.0)
    assert json.loads((tmp_path / "out" / "settings.json").read_text())["SettingsVersion"] == 2.0
    with pytest.raises(ExportError, match="use 1.2"):
        export_airsim(world, paths, tmp_path / "other", settings_version=1.0)
    assert not (tmp_path / "other").exists()


def test_waypoints_match_the_paths_step_for_step(tmp_path):
    world, paths = lanes_3d()
    export_airsim(world, paths, tmp_path / "out", velocity=0.5, source="paths.h5", episode=4)
    doc = json.loads((tmp_path / "out" / "waypoints.json").read_text())
    assert doc["cell_size"] == 2.0 and doc["step_duration"] == 4.0 and doc["episode"] == 4
    assert doc["source"] == "paths.h5" and doc["dims"] == [4, 4, 3]
    assert np.allclose(doc["transform"], [[2, 0, 0, 1], [0, 2, 0, 1], [0, 0, -2, -1], [0, 0, 0, 1]])
    for n, drone in enumerate(doc["drones"]):
        assert [w["cell"] for w in drone["waypoints"]] == paths[:, n].tolist()
        for t, w in enumerate(drone["waypoints"]):
            i, j, k = paths[t, n]
            assert w["world"] == [2.0 * i + 1, 2.0 * j + 1, -(2.0 * k + 1)]
            assert np.allclose(np.array(w["local"]), np.array(w["world"]) - np.array(drone["spawn"]))
            assert w["time"] == 4.0 * t
    rows = list(csv.DictReader((tmp_path / "out" / "waypoints.csv").open()))
    assert len(rows) == paths.shape[0] * paths.shape[1]
    row = next(r for r in rows if r["drone"] == "Drone3" and r["step"] == "2")
    assert (row["cell_i"], row["cell_j"], row["cell_k"]) == ("2", "0", "2")
    assert (float(row["local_x"]), float(row["local_y"]), float(row["local_z"])) == (0.0, 0.0, -5.0)
    plan = plan_from_dict(doc)
    assert np.array_equal(plan.drones[2].cells, paths[:, 2])


def test_2d_paths_fly_at_the_altitude(tmp_path):
    world, paths = lanes_2d()
    result = export_airsim(world, paths, tmp_path / "out", frame=GridFrame(2, altitude=6.0, origin=(0.0, 0.0, 0.0)))
    assert all(
        np.allclose(d.world[:, 2], -6.0) and np.allclose(d.local[:, 2], -6.0) for d in result.plan.drones
    )
    assert "Drone2 -> (0, 2, -6)" in describe_plan(result.plan)[5]


def test_a_path_with_a_collision_is_refused_and_nothing_is_written(tmp_path):
    world, paths = head_on_2d()
    with pytest.raises(ExportError) as err:
        export_airsim(world, paths, tmp_path / "out")
    assert isinstance(err.value, PrimalError)
    assert str(err.value).startswith("refusing to export: collision at step 0: agent 0")
    assert "\n" not in str(err.value)
    assert list(tmp_path.iterdir()) == []


def test_an_illegal_jump_is_refused(tmp_path):
    world, paths = lanes_2d()
    paths = paths.copy()
    paths[2, 0] = (0, 3)  # jumps two cells
    with pytest.raises(ExportError, match="agent 0 jumps from"):
        export_airsim(world, paths, tmp_path / "out")


def test_export_replaces_its_own_folder_but_not_foreign_files(tmp_path):
    world, paths = lanes_2d()
    out = tmp_path / "out"
    export_airsim(world, paths, out)
    export_airsim(world, paths, out, velocity=2.0)
    assert json.loads((out / "waypoints.json").read_text())["velocity"] == 2.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no temp folders left
    (out / "notes.txt").write_text("mine")
    with pytest.raises(ExportError, match="holds other files"):
        export_airsim(world, paths, out)
    assert (out / "notes.txt").read_text() == "mine"


def test_stacked_starts_are_warned_about(tmp_path):
    paths = np.array([[(0, 0, 0), (0, 0, 1)], [(0, 1, 0), (0, 1, 1)]], dtype=np.int64)
    from primalctl.core.world import World

    world = World(np.zeros((1, 2, 2), dtype=bool), paths[0], paths[-1])
    result = export_airsim(world, paths, tmp_path / "out")
    assert any("Drone1, Drone2 spawn on the same ground spot" in w for w in result.warnings)
    assert "## Warnings" in (tmp_path / "out" / "README.md").read_text()


def test_a_frame_of_another_dimension_is_refused(tmp_path):
    world, paths = lanes_2d()
    with pytest.raises(ExportError, match="the grid frame is for 3D, the world is 2D"):
        export_airsim(world, paths, tmp_path / "out", frame=GridFrame(3))
    assert not (tmp_path / "out").exists()
