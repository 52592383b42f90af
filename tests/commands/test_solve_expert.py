"""`primalctl solve-expert` and `dataset merge`: results, resume after SIGKILL, shards, bad input."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from primalctl.cli import app
from primalctl.core.dataset import Dataset
from primalctl.core.paths import validate_paths
from primalctl.core.solution_text import parse_solution_text

runner = CliRunner()


def make_worlds(path, count=12, size=16, agents=6, seed=1):
    res = runner.invoke(app, ["gen-maps", "--size", str(size), "--density", "0.2", "--agents", str(agents),
                              "--count", str(count), "--seed", str(seed), "--out", str(path)])
    assert res.exit_code == 0, res.output


def check_all_solved(path, count, allowed=("solved",)):
    with Dataset(path) as ds:
        assert ds.solution_indices() == set(range(count))
        for i in range(count):
            rec = ds.solution(i)
            assert rec.status in allowed
            if rec.status != "solved":
                continue
            report = validate_paths(ds.world(i), rec.paths)
            assert report.valid, report.problem
            assert report.sum_of_costs == rec.attrs["sum_of_costs"]


def test_solves_every_world_and_skips_them_on_rerun(tmp_path):
    path = tmp_path / "w.h5"
    make_worlds(path)
    res = runner.invoke(app, ["solve-expert", str(path), "--inflation", "2.0", "--time-limit", "10", "--workers", "2"])
    assert res.exit_code == 0, res.output
    assert "solved" in res.output
    check_all_solved(path, 12)
    with Dataset(path) as ds:
        assert ds.solution(0).attrs["inflation"] == 2.0 and ds.solution(0).attrs["planner_version"]
    res = runner.invoke(app, ["solve-expert", str(path)])
    assert res.exit_code == 0 and "already had a result" in res.output
    assert not (tmp_path / "w.h5.journal").exists()


def test_resume_after_sigkill_loses_nothing_and_solves_nothing_twice(tmp_path):
    path = tmp_path / "w.h5"
    make_worlds(path, count=150, size=24, agents=14, seed=5)
    args = ["solve-expert", str(path), "--workers", "1", "--time-limit", "0.3"]
    cmd = [sys.executable, "-c", "from primalctl.cli import main; main()", *args]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    journal = tmp_path / "w.h5.journal"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list(journal.glob("*.npz"))) < 5:
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    first = sorted(int(p.stem) for p in journal.glob("[0-9]*.npz"))
    assert first, "the killed run journalled nothing"
    with Dataset(path) as ds:  # the dataset is readable after the kill
        assert len(ds) == 150
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    check_all_solved(path, 150, allowed=("solved", "timeout"))
    with Dataset(path) as ds:
        owners = {i: ds.solution(i).attrs["solved_by"] for i in range(150)}
    killed_pid = f":{proc.pid}"
    assert all(owners[i].endswith(killed_pid) for i in first)  # kept, not solved again
    assert any(not o.endswith(killed_pid) for o in owners.values())  # the rerun did the rest


def test_shards_and_merge(tmp_path):
    path = tmp_path / "w.h5"
    make_worlds(path, count=7)
    for k in range(3):
        res = runner.invoke(app, ["solve-expert", str(path), "--shard", f"{k}/3", "--workers", "1"])
        assert res.exit_code == 0, res.output
    shards = [tmp_path / f"w.shard-{k}-of-3.h5" for k in range(3)]
    with Dataset(shards[1]) as s:
        assert s.solution_indices() == {1, 4}
    out = tmp_path / "merged.h5"
    res = runner.invoke(app, ["dataset", "merge", str(path), *map(str, shards), "--out", str(out)])
    assert res.exit_code == 0, res.output
    check_all_solved(out, 7)


def test_text_solutions(tmp_path):
    path = tmp_path / "w.h5"
    make_worlds(path, count=2)
    res = runner.invoke(app, ["solve-expert", str(path), "--text", str(tmp_path / "txt")])
    assert res.exit_code == 0, res.output
    text = (tmp_path / "txt" / "0000001.txt").read_text()
    assert "solution=" in text and "\n0:(" in text
    with Dataset(path) as ds:
        paths = parse_solution_text(text, dim=2)
        assert (paths == ds.solution(1).paths).all()


def test_movingai_instance(tmp_path):
    shared = Path(os.environ.get("PRIMALCTL_SHARED", Path(__file__).resolve().parents[2].parent / "shared"))
    m = shared / "maps" / "movingai" / "random-32-32-10.map"
    if not m.exists():
        pytest.skip(f"MovingAI samples not found under {shared}")
    scen = m.with_name("random-32-32-10-random-1.scen")
    res = runner.invoke(app, ["solve-expert", "--map", str(m), "--scen", str(scen), "--agents", "10",
                              "--text", str(tmp_path / "s.txt")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "s.txt").read_text().startswith("agents=10\n")


def test_lacam_fallback_plans_the_crowds_odrm_cannot_and_records_which(tmp_path):
    path = tmp_path / "crowd.h5"
    res = runner.invoke(app, ["gen-maps", "--size", "12", "--density", "0.3", "--agents", "24", "--count", "3",
                              "--seed", "4", "--out", str(path)])
    assert res.exit_code == 0, res.output
    plain = tmp_path / "plain.h5"
    plain.write_bytes(path.read_bytes())
    slow = ["--inflation", "1", "--time-limit", "0.001", "--workers", "1"]
    res = runner.invoke(app, ["solve-expert", str(plain), *slow])
    assert res.exit_code == 0, res.output
    with Dataset(plain) as ds:
        statuses = [ds.solution(i).attrs["odrm_status"] for i in range(3)]
        assert "timeout" in statuses  # 24 agents on 101 free cells in a millisecond
        assert all(ds.solution(i).attrs["planner"] == "odrm" for i in range(3))
    res = runner.invoke(app, ["solve-expert", str(path), *slow, "--fallback", "lacam", "--fallback-rounds", "50"])
    assert res.exit_code == 0, res.output
    assert "planned by LaCAM" in res.output
    check_all_solved(path, 3)  # valid under the collision model, costs as recorded
    with Dataset(path) as ds:
        for i in range(3):
            attrs = ds.solution(i).attrs
            assert (attrs["planner"] == "lacam") == (attrs["odrm_status"] == "timeout")
            assert attrs["planner_version"].startswith("lacam") == (attrs["planner"] == "lacam")
        assert any(ds.solution(i).attrs["planner"] == "lacam" for i in range(3))
    res = runner.invoke(app, ["solve-expert", str(plain), "--retry-failed", "--fallback", "lacam",
                              "--fallback-rounds", "0", *slow])  # the timeouts of a run without it, planned now
    assert res.exit_code == 0, res.output
    check_all_solved(plain, 3)


@pytest.mark.parametrize("setup, args, message", [
    ("worlds", ["--fallback", "cbs"], "fallback 'cbs' is not one of none, lacam"),
    ("worlds", ["--fallback", "lacam", "--fallback-nodes", "0"], "fallback nodes 0 must be at least 1"),
    ("text", [], "cannot be opened as HDF5"),
    ("empty", [], "holds no worlds"),
    ("worlds", ["--inflation", "0.5"], "inflation 0.5 must be at least 1.0"),
    ("worlds", ["--shard", "3/2"], "needs 0 <= K < N"),
    ("worlds", ["--shard", "x"], "must look like K/N"),
    ("none", [], "does not exist"),
])
def test_bad_input(tmp_path, setup, args, message):
    path = tmp_path / "in.h5"
    if setup == "text":
        path.write_text("not hdf5")
    elif setup == "empty":
        import h5py
        with h5py.File(path, "w") as f:
            f.attrs["schema"] = "primalctl.dataset"
            f.attrs["schema_version"] = 1
    elif setup == "worlds":
        make_worlds(path, count=1)
    res = runner.invoke(app, ["solve-expert", str(path), *args])
    assert res.exit_code == 2, res.output
    assert message in res.output and "Traceback" not in res.output
