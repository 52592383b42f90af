"""A killed `primalctl eval` resumes: finished cells are loaded from OUT/.partial, the rest run, and the results
equal an uninterrupted run's; anything that changes a cell's results makes it run again."""

import json

import pytest
from typer.testing import CliRunner

from primalctl.cli import app
from primalctl.core.paths import validate_paths
from primalctl.core.pathsfile import count_episodes, read_episode
from primalctl.evaluation import report

runner = CliRunner()
SUITE = ["--suite", "primal", "--suite-max-size", "10", "--suite-max-agents", "8", "--episodes", "2"]
KEYS = ("size", "density", "agents", "episodes", "success_rate", "mean_episode_length", "mean_sum_of_costs",
        "mean_on_goal_fraction", "baseline_success_rate", "baseline_mean_sum_of_costs")


def run_eval(out, *extra):
    return runner.invoke(app, ["eval", "--policy", "shortest-path", *SUITE, "--out", str(out), *map(str, extra)])


def cells(out):
    return [{k: c.get(k) for k in KEYS} for c in json.loads((out / "results.json").read_text())]


def kill_after(monkeypatch, finished):
    """Interrupt the run (as Ctrl-C would) once ``finished`` cells are done and saved."""
    real, seen = report.cell_line, []

    def line(i, total, result, loaded=False):
        seen.append(loaded)
        if len(seen) == finished:
            raise KeyboardInterrupt
        return real(i, total, result, loaded)

    monkeypatch.setattr(report, "cell_line", line)
    return seen


@pytest.mark.parametrize("extra", [(), ("--baseline", "odrm", "--baseline-time-limit", "2")])
def test_killed_suite_resumes_with_the_same_results(tmp_path, monkeypatch, extra):
    ok_out, out = tmp_path / "whole", tmp_path / "killed"
    res = run_eval(ok_out, *extra)
    assert res.exit_code == 0, res.output
    assert not (ok_out / ".partial").exists()
    with monkeypatch.context() as m:
        kill_after(m, 3)
        res = run_eval(out, *extra)
    assert res.exit_code == 130 and "interrupted" in res.output
    assert not (out / "results.json").exists()  # no half-written results
    assert len(list((out / ".partial").glob("*.npz"))) == 3
    seen = kill_after(monkeypatch, 0)  # never interrupts: records which cells were loaded
    res = run_eval(out, *extra)
    assert res.exit_code == 0, res.output
    assert "resuming: 3 of 8 cells" in res.output
    assert seen == [True] * 3 + [False] * 5
    assert cells(out) == cells(ok_out)
    assert not (out / ".partial").exists()


@pytest.mark.parametrize("changed", [["--seed", "7"],  # other worlds
                                     ["--collision-system", "priority"]])  # other outcomes on the same worlds
def test_a_changed_setting_runs_the_cells_again(tmp_path, monkeypatch, changed):
    out = tmp_path / "e"
    with monkeypatch.context() as m:
        kill_after(m, 2)
        assert run_eval(out).exit_code == 130
    seen = kill_after(monkeypatch, 0)
    res = run_eval(out, *changed)  # nothing to resume
    assert res.exit_code == 0, res.output
    assert "resuming" not in res.output and seen == [False] * 8


def test_resumed_cells_keep_their_saved_paths(tmp_path, monkeypatch):
    out, paths = tmp_path / "e", tmp_path / "paths.h5"
    with monkeypatch.context() as m:
        kill_after(m, 4)
        assert run_eval(out, "--save-paths", paths).exit_code == 130
    assert not paths.exists()
    seen = kill_after(monkeypatch, 0)
    res = run_eval(out, "--save-paths", paths)
    assert res.exit_code == 0, res.output
    assert seen[:4] == [True] * 4
    assert count_episodes(paths) == 16
    for i in range(16):
        ep = read_episode(paths, i)
        check = validate_paths(ep.world, ep.paths, require_goals=ep.attrs["success"])
        assert check.valid, check.problem


def test_a_damaged_cell_file_is_run_again(tmp_path, monkeypatch):
    whole, out = tmp_path / "whole", tmp_path / "e"
    assert run_eval(whole).exit_code == 0
    with monkeypatch.context() as m:
        kill_after(m, 3)
        assert run_eval(out).exit_code == 130
    saved = sorted((out / ".partial").glob("*.npz"))
    saved[0].write_bytes(b"")  # as a crash of the disk might leave it
    saved[1].write_bytes(saved[1].read_bytes()[:100])  # truncated
    seen = kill_after(monkeypatch, 0)
    res = run_eval(out)
    assert res.exit_code == 0, res.output
    assert "resuming: 1 of 8 cells" in res.output and seen.count(True) == 1
    assert cells(out) == cells(whole)


def test_a_cut_down_rerun_keeps_the_other_cells(tmp_path, monkeypatch):
    out = tmp_path / "e"
    with monkeypatch.context() as m:
        kill_after(m, 6)  # cells 1-6: side 10 at densities 0, 0.1, 0.2 with 4 and 8 agents
        assert run_eval(out).exit_code == 130
    res = runner.invoke(app, ["eval", "--policy", "shortest-path", "--suite", "primal", "--suite-max-size", "10",
                              "--suite-max-agents", "4", "--episodes", "2", "--out", str(out)])  # 4 agents only
    assert res.exit_code == 0, res.output
    assert "resuming: 3 of 4 cells" in res.output
    assert len(list((out / ".partial").glob("*.npz"))) == 3  # the 8-agent cells wait for the full grid
    seen = kill_after(monkeypatch, 0)
    assert run_eval(out).exit_code == 0
    assert seen.count(True) == 3 and not (out / ".partial").exists()
