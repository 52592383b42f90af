"""`primalctl eval --time-limit S`: seconds of LaCAM search per episode beside --lacam-nodes, in the policy's name
and its journal fingerprint."""

import json

import numpy as np
from typer.testing import CliRunner

from primalctl.cli import app
from primalctl.core.pathsfile import count_episodes, read_episode
from primalctl.evaluation.cells import generated_cell
from primalctl.evaluation.inference import Inference
from primalctl.evaluation.pipeline import EvalSpec, run_fingerprint

runner = CliRunner()
WORLDS = ["--policy", "pibt", "--size", 10, "--density", 0.2, "--agents", 8, "--episodes", 3, "--seed", 3]


def run_eval(out, *extra):
    res = runner.invoke(app, ["eval", *map(str, WORLDS), "--out", str(out), "--save-paths", str(out / "paths.h5"),
                              *map(str, extra)])
    assert res.exit_code == 0, res.output
    return json.loads((out / "results.json").read_text())[0]


def test_a_time_limit_not_reached_gives_the_same_plans_and_shows_in_the_name(tmp_path):
    plain, timed = run_eval(tmp_path / "plain"), run_eval(tmp_path / "timed", "--time-limit", 5)
    assert plain["policy"] == "PIBT (shortest-path preferences), LaCAM + LNS 1000, guide paths +5"
    assert timed["policy"] == "PIBT (shortest-path preferences), LaCAM 5 s + LNS 1000, guide paths +5"
    assert plain["success_rate"] == timed["success_rate"] == 1.0
    paths = [tmp_path / name / "paths.h5" for name in ("plain", "timed")]
    assert count_episodes(paths[0]) == count_episodes(paths[1]) == 3
    for k in range(3):
        np.testing.assert_array_equal(read_episode(paths[0], k).paths, read_episode(paths[1], k).paths)


def test_the_fingerprint_holds_the_budget_as_it_binds():
    cells = [generated_cell(2, 8, 0.1, 3, 1, seed=0)]

    def fingerprint(**options):
        inference = Inference(policy="pibt", **options).resolved()
        return inference.fingerprint()["inference"], run_fingerprint(EvalSpec(inference, inference().name, cells))

    plain, plain_run = fingerprint()
    assert {k: plain[k] for k in ("shield", "lacam_nodes", "time_limit", "lacam_refine")} == {
        "shield": "lacam", "lacam_nodes": 2000, "time_limit": None, "lacam_refine": 1000}
    assert plain["lacam_nodes_steps"] == 256  # the default grows with the step limit: 2000 per 256 steps
    fixed = {k: v for k, v in plain.items() if k != "lacam_nodes_steps"}
    timed, timed_run = fingerprint(time_limit=1.5)
    assert timed == {**fixed, "lacam_nodes": None, "time_limit": 1.5}  # the clock alone bounds the search
    assert timed_run != plain_run
    both, _ = fingerprint(time_limit=1.5, lacam_nodes=300)
    assert both == {**fixed, "lacam_nodes": 300, "time_limit": 1.5}
    given, given_run = fingerprint(lacam_nodes=2000)
    assert given == fixed and given_run != plain_run  # 2000 given stays 2000 at any step limit
