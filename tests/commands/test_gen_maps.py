"""`primalctl gen-maps` through typer's CliRunner: exit codes, messages, files written (or not)."""

import hashlib

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from primalctl.cli import app
from primalctl.core.dataset import Dataset
from primalctl.core.formats import write_map

runner = CliRunner()


def gen(*args):
    return runner.invoke(app, ["gen-maps", *map(str, args)])


def world_bytes(path):
    digest = hashlib.sha256()
    with h5py.File(path, "r") as f:
        for k in sorted(f["worlds"]):
            for name in ("obstacles", "starts", "goals"):
                digest.update(f["worlds"][k][name][()].tobytes())
    return digest.hexdigest()


def test_generates_2d_worlds(tmp_path):
    out = tmp_path / "worlds.h5"
    res = gen("--dim", 2, "--size", 32, "--density", 0.2, "--agents", 16, "--count", 10, "--seed", 7, "--out", out)
    assert res.exit_code == 0, res.output
    assert "worlds written" in res.output
    with Dataset(out) as ds:
        assert len(ds) == 10
        rec = ds.record(3)
        assert rec.world.shape == (32, 32) and rec.world.num_agents == 16
        assert rec.attrs["seed"] == [7, 3]
        assert ds.runs()[0]["config"]["density"] == 0.2
        rec.world.validate()


def test_same_seed_gives_identical_world_data(tmp_path):
    a, b, c = tmp_path / "a.h5", tmp_path / "b.h5", tmp_path / "c.h5"
    for out, seed in ((a, 7), (b, 7), (c, 8)):
        assert gen("--dim", 3, "--size", 10, "--agents", 5, "--count", 3, "--seed", seed, "--out", out).exit_code == 0
    assert world_bytes(a) == world_bytes(b) != world_bytes(c)


def test_appends_to_an_existing_dataset(tmp_path):
    out = tmp_path / "w.h5"
    assert gen("--count", 2, "--out", out).exit_code == 0
    res = gen("--dim", 3, "--size", 8, "--agents", 4, "--count", 3, "--out", out)
    assert res.exit_code == 0
    with Dataset(out) as ds:
        assert len(ds) == 5 and ds.world(4).dim == 3 and len(ds.runs()) == 2


def test_primal_distribution(tmp_path):
    out = tmp_path / "p.h5"
    assert gen("--distribution", "primal", "--agents", 4, "--count", 6, "--out", out).exit_code == 0
    with Dataset(out) as ds:
        assert {ds.world(i).shape[0] for i in range(len(ds))} <= {10, 40, 70}


def test_map_and_scen(tmp_path):
    obstacles = np.zeros((4, 6), dtype=bool)
    obstacles[1, 2] = True
    write_map(tmp_path / "m.map", obstacles)
    (tmp_path / "m.scen").write_text("version 1\n0\tm.map\t6\t4\t0\t0\t5\t3\t8\n0\tm.map\t6\t4\t1\t0\t4\t3\t6\n")
    out = tmp_path / "s.h5"
    res = gen("--map", tmp_path / "m.map", "--scen", tmp_path / "m.scen", "--agents", 2, "--out", out)
    assert res.exit_code == 0, res.output
    with Dataset(out) as ds:
        w = ds.world(0)
        assert w.starts.tolist() == [[0, 0], [0, 1]] and w.goals.tolist() == [[3, 5], [3, 4]]


def test_shipped_map_by_name(tmp_path):
    out = tmp_path / "wh.h5"
    assert gen("--map", "warehouse-48x32", "--agents", 12, "--count", 2, "--out", out).exit_code == 0
    with Dataset(out) as ds:
        assert ds.world(1).name == "warehouse-48x32"


@pytest.mark.parametrize("args, message", [
    (["--density", "1.5"], "density 1.5 is outside [0, 1)"),
    (["--map", "nothere.map"], "nothere.map does not exist"),
    (["--size", "4", "--agents", "40"], "40 agents do not fit on 13 free cells"),
    (["--dim", "4"], "dim: 4 is not supported"),
    (["--distribution", "fancy"], "'fancy' is not one of 'uniform', 'primal'"),
])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, args, message):
    out = tmp_path / "bad.h5"
    res = gen(*args, "--out", out)
    assert res.exit_code == 2
    assert message in res.output
    assert "Traceback" not in res.output
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_malformed_map_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\nheight 2\nwidth 3\nmap\n...\n..\n")
    res = gen("--map", bad, "--out", tmp_path / "o.h5")
    assert res.exit_code == 2 and "line 6: row has 2 cells, expected 3" in res.output
    assert not (tmp_path / "o.h5").exists()


def test_scen_with_an_agent_on_an_obstacle(tmp_path):
    obstacles = np.zeros((3, 3), dtype=bool)
    obstacles[0, 1] = True
    write_map(tmp_path / "m.map", obstacles)
    (tmp_path / "m.scen").write_text("version 1\n0\tm.map\t3\t3\t1\t0\t2\t2\t3\n")
    res = gen("--map", tmp_path / "m.map", "--scen", tmp_path / "m.scen", "--agents", 1, "--out", tmp_path / "o.h5")
    assert res.exit_code == 2 and "obstacle" in res.output
    assert not (tmp_path / "o.h5").exists()


def test_appending_to_a_foreign_hdf5_file_is_refused(tmp_path):
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = 1
    before = foreign.read_bytes()
    res = gen("--out", foreign)
    assert res.exit_code == 2 and "is not a primalctl dataset" in res.output
    assert foreign.read_bytes() == before


def test_help_explains_itself():
    res = runner.invoke(app, ["gen-maps", "--help"])
    assert res.exit_code == 0 and "--distribution" in res.output and "connected region" in res.output
    top = runner.invoke(app, ["--help"])
    assert "gen-maps" in top.output and "bench" in top.output
